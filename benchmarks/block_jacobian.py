"""The residual's jacobians of exact-beam models from the local blocks of the cut form (model/block_jacobian.py)
against ca.jacobian of the whole residual (functions.lin): build time, instructions, evaluation and the largest
relative difference, at several element counts, each size in a fresh process (the clamped HALE wing,
aircraft/hale_wing.toml, quasi-steady strips, 20 km air; or --flying-wing: aircraft/flying_wing.toml with both
wings exact beams of n elements, Jones lag states, sea level).

Per row: model_build_s (CPU s of build_model), blocks_build_s and blocks_instructions (lin_blocks),
blocks_eval_ms (CPU ms per evaluation of E, J, Bu, Bw: the blocks' virtual machine and the numerical chain rule,
median of 5), and with lin (not with --no-lin): lin_build_s, lin_instructions, lin_eval_ms (its dense
evaluation, median of 3), rel_diff (max |a - b| / max |a| of E, J, Bu, Bw), peak_rss_mb.

Run: python benchmarks/block_jacobian.py [n ...] [--no-lin] [--flying-wing]   (default 10 20 50 100)
Last line: one JSON object {"rows": [...]}.
"""

import os

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import json
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
FLYING_WING = "--flying-wing" in sys.argv


def _median_cpu_ms(f, args, k=5):
    f(*args)
    ts = []
    for _ in range(k):
        t0 = time.process_time()
        f(*args)
        ts.append(time.process_time() - t0)
    return 1e3 * float(np.median(ts))


def one(n: int, with_lin: bool) -> dict:
    import flexsim
    from flexsim.model.block_jacobian import called_instructions
    from flexsim.model.evaluate import DenseFunction

    if FLYING_WING:
        over = {f"component.{w}.{k}": v for w in ("wing_right", "wing_left")
                for k, v in (("beam", "exact"), ("n_elements", n))}
        spec, aero, air = flexsim.load_aircraft(ROOT / "aircraft" / "flying_wing.toml", over), "jones", 1.225
    else:
        spec = flexsim.load_aircraft(ROOT / "aircraft" / "hale_wing.toml", {"component.wing.n_elements": n})
        aero, air = "qs", 0.0889
    t0 = time.process_time()
    m = flexsim.build_model(spec, aero)
    s = m.symbols
    row = {"n_elements": n, "n_x": int(s.x.numel()), "n_cuts": int(s.blocks.z.numel()),
           "model_build_s": time.process_time() - t0}
    t0 = time.process_time()
    blocks = m.functions.lin_blocks()
    row["blocks_build_s"] = time.process_time() - t0
    row["blocks_instructions"] = called_instructions(blocks)
    f = m.functions.lin_from_blocks()
    rng = np.random.default_rng(1)
    g = m.layout.groups
    x = np.zeros(s.x.numel())
    x[g["q"]] = 0.02 * rng.standard_normal(g["q"].size)
    x[g["qd"]] = 0.1 * rng.standard_normal(g["qd"].size)
    x[g["V"]] = [25.0, 0.0, 1.0]
    args = (0.1 * rng.standard_normal(s.xdot.numel()), x, np.zeros(s.u.numel()), np.zeros(s.w.numel()),
            m.parameters([air, 0.0, 9.81, 1.0]))
    row["blocks_eval_ms"] = _median_cpu_ms(f, args)
    row["rss_before_lin_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    if with_lin:
        t0 = time.process_time()
        lin = DenseFunction(m.functions.lin())
        row["lin_build_s"] = time.process_time() - t0
        row["lin_instructions"] = m.functions.lin().n_instructions()
        row["lin_eval_ms"] = _median_cpu_ms(lin, args, 3)
        row["rel_diff"] = {}
        for nm, p, q in zip(("E", "J", "Bu", "Bw"), lin(*args), f(*args)):
            if p.size:
                row["rel_diff"][nm] = float(np.abs(p - q).max() / max(np.abs(p).max(), 1e-300))
    row["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    row["load"] = os.getloadavg()[0]
    return row


def main():
    argv = sys.argv[1:]
    if argv and argv[0] == "--one":
        print(json.dumps(one(int(argv[1]), argv[2] == "1")))
        return
    with_lin = "--no-lin" not in argv
    sizes = [int(a) for a in argv if not a.startswith("--")] or [10, 20, 50, 100]
    rows = []
    for n in sizes:
        flags = [a for a in argv if a == "--flying-wing"]
        out = subprocess.run([sys.executable, __file__, "--one", str(n), "1" if with_lin else "0", *flags],
                             capture_output=True, text=True)
        lines = [ln for ln in out.stdout.splitlines() if ln.startswith("{")]
        rows.append(json.loads(lines[-1]) if out.returncode == 0 and lines else
                    {"n_elements": n, "error": (out.stderr.strip().splitlines() or ["no output"])[-1][:300]})
        print(rows[-1], flush=True)
    print(json.dumps({"rows": rows}))


if __name__ == "__main__":
    main()
