"""Wall time of a 10 s vertical-gust run of the business jet (UA, US/Jones) with 1 kHz output: real-time
factors (simulated seconds per wall second) of the nonlinear and the linear model, and the share of the wall
time spent writing the recording. Both real-time factors are those of a new gust on a model whose functions
and matrices exist (a scenario's gust family: every run after the first): the nonlinear run with the
right-hand side compiled (the library is cached in $FLEXSIM_CACHE or ~/.cache/flexsim; the first run, which may
compile it, is printed too) and the same run in CasADi's virtual machine for comparison; the linear run on
the discretization the run context keeps (the first run, which makes it, is printed too). The recording share
is the median recording's time over the median timed run's plus it (REPEAT of each; the recordings after the
first of the process, which loads the recording code and is printed too); recording_share_cpu the same with the
process's CPU time (every thread's: rerun encodes and writes in threads of its own), which a loaded machine
inflates less unevenly than wall time (a recording's threads wait for a core more often than a run does).
The process keeps freed memory as `flexsim run` does (flexsim/allocator.py): without it, rerun's buffers of a
recording (~18 MB) were faulted in afresh at every recording, a fifth of its CPU time; rerun's own allocator
keeps them too (MIMALLOC_PURGE_DELAY, which allocator.py sets before rerun is imported).
Last line: one JSON object (realtime_factor_nonlinear, realtime_factor_linear, recording_share, ...).

Run: python benchmarks/gust_run.py [t_end]
"""

import os

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")
os.environ.setdefault("RERUN_ANALYTICS", "0")

import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from flexsim import allocator

allocator.keep_freed_memory()  # as `flexsim run` does first (flexsim/cli.py), and before rerun's allocator loads

import rerun  # noqa: F401  (imported here: its import time is not the recording's)

from flexsim import atmosphere
from flexsim.aero.gusts import OneMinusCosine, design_gust_velocity
from flexsim.context import RunContext
from flexsim.equilibrium import FlightCondition, TrimSolver
from flexsim.model.build import build_model
from flexsim.model.linearize import linearize
from flexsim.output.rerun_log import write_recording
from flexsim.simulate.linear_run import LinearSimulator, strip_wind_along_trim
from flexsim.simulate.nonlinear import NonlinearSimulator
from flexsim.spec import load_aircraft

ROOT = Path(__file__).resolve().parents[1]
REPEAT = 3  # timed nonlinear runs and recordings: their medians (one of each varied by half under load)


def main():
    t_end = float(sys.argv[1]) if len(sys.argv) > 1 else 10.0
    dt = 1e-3
    spec = load_aircraft(ROOT / "aircraft" / "business_jet.toml")
    h_alt, mach = 4572.0, 0.6
    a, rho = float(atmosphere.speed_of_sound(h_alt)), float(atmosphere.density(h_alt))
    V = mach * a
    model = build_model(spec, "jones")
    tr = TrimSolver(model, "flexible").solve(FlightCondition("level", V, rho, spec.compressibility.factor(mach),
                                                             altitude=h_alt))
    gust = [OneMinusCosine(design_gust_velocity(60.0, h_alt, 0.8), 60.0, 20.0)]  # warms up the model's functions
    gust2 = [OneMinusCosine(design_gust_velocity(30.0, h_alt, 0.8), 30.0, 20.0)]  # the timed run
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        ctx = RunContext()  # what a scenario keeps between the runs of a gust family
        lin = linearize(model, tr, "UA")
        A = lin.state_matrix()
        sim = NonlinearSimulator(model, tr.p, tr.u, gust, compiled=True, functions=ctx.simulation(model))
        h = sim.run_etd(tr.x, A, t_end, dt, step=0.02, lin=lin)  # builds (or loads) the compiled library
        wall_first = time.perf_counter() - t0
        runs, runs_cpu = [], []
        for _ in range(REPEAT):
            t3, c3 = time.perf_counter(), time.process_time()
            sim = NonlinearSimulator(model, tr.p, tr.u, gust2, compiled=True, functions=ctx.simulation(model))
            h = sim.run_etd(tr.x, A, t_end, dt, step=0.02, lin=lin)
            runs.append(time.perf_counter() - t3)
            runs_cpu.append(time.process_time() - c3)
        run_nl, run_cpu = float(np.median(runs)), float(np.median(runs_cpu))
        t4 = time.perf_counter()
        vm = NonlinearSimulator(model, tr.p, tr.u, gust2, functions=ctx.simulation(model))
        h_vm = vm.run_etd(tr.x, A, t_end, dt, step=0.02, lin=lin)
        run_vm = time.perf_counter() - t4
        geometry = ctx.geometry(model)  # made once per model, as the model's functions
        t6 = time.perf_counter()
        write_recording(Path(tmp) / "first.rrd", h_vm, geometry, "benchmark")  # the first recording of the process
        rec_first = time.perf_counter() - t6
        recs, recs_cpu = [], []
        for k in range(REPEAT):
            t1, c1 = time.perf_counter(), time.process_time()
            write_recording(Path(tmp) / f"gust{k}.rrd", h, geometry, "benchmark")  # a gust family's next recordings
            recs.append(time.perf_counter() - t1)
            recs_cpu.append(time.process_time() - c1)
        rec, rec_cpu = float(np.median(recs)), float(np.median(recs_cpu))
        print(f"timed nonlinear runs {', '.join(f'{x:.3f}' for x in runs)} s; recordings "
              f"{', '.join(f'{x:.3f}' for x in recs)} s (medians used; load {os.getloadavg()[0]:.1f}); CPU (the "
              f"process's, every thread): runs {', '.join(f'{x:.3f}' for x in runs_cpu)} s, recordings "
              f"{', '.join(f'{x:.3f}' for x in recs_cpu)} s")
        print(f"nonlinear (ETD2, 20 ms steps, {h.extra['rhs']} right-hand side): {model.n_x} states, {t_end:g} s at "
              f"{1 / dt:g} Hz output: first run with the model's functions built (and the library compiled "
              f"unless cached) {wall_first:.2f} s; a new gust {run_nl:.2f} s (steps {h.integrate_seconds:.2f} s); "
              f"virtual machine {run_vm:.2f} s (steps {h_vm.integrate_seconds:.2f} s); recording {rec:.2f} s; "
              f"complete {h.complete}")
        dy = np.abs(h.y - h_vm.y).max(axis=0) / (np.abs(h_vm.y - h_vm.y[0]).max(axis=0) + 1e-300)
        print(f"compiled vs virtual machine: max difference {np.nanmax(dy[np.isfinite(dy)]):.1e} of an output's "
              f"excursion")
        zero = lambda t: np.zeros((len(model.controls), t.size))  # noqa: E731
        t2 = time.perf_counter()
        ls = LinearSimulator(lin, dt, ctx.linear_discretization(lin, dt))  # the discretization, kept by the context
        ls.run(t_end, zero, strip_wind_along_trim(model, lin.point, gust))
        wall_l_first = time.perf_counter() - t2
        t5 = time.perf_counter()
        ls = LinearSimulator(lin, dt, ctx.linear_discretization(lin, dt))  # a new gust on the same discretization
        hl = ls.run(t_end, zero, strip_wind_along_trim(model, lin.point, gust2))
        wall_l = time.perf_counter() - t5
        print(f"linear: a new gust {wall_l:.3f} s (march {hl.integrate_seconds:.3f} s); the first run with the "
              f"discretization {wall_l_first:.3f} s; peak load factor nonlinear {h.output('load_factor').max():.4f}, "
              f"linear {hl.output('load_factor').max():.4f}")
    out = {"realtime_factor_nonlinear": t_end / run_nl, "realtime_factor_linear": t_end / wall_l,
           "recording_share": rec / (run_nl + rec), "recording_share_cpu": rec_cpu / (run_cpu + rec_cpu),
           "recording_cpu_s": rec_cpu, "nonlinear_run_cpu_s": run_cpu, "load": os.getloadavg()[0], "realtime_factor_nonlinear_vm": t_end / run_vm,
           "realtime_factor_nonlinear_first_run": t_end / wall_first,
           "realtime_factor_linear_first_run": t_end / wall_l_first,
           "nonlinear_run_s": run_nl, "nonlinear_vm_s": run_vm, "first_run_s": wall_first, "linear_wall_s": wall_l,
           "linear_first_run_s": wall_l_first, "recording_s": rec, "recording_first_s": rec_first}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
