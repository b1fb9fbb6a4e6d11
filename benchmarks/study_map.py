"""Wall time of a scenario's parameter studies (default: the flutter-speed map over the flying wing's engine
stations, scenarios/flying_wing_engines.toml, Mardanpour 2013 Fig. 17 form; every [[study]] of the file, in
order) run three ways: in this process, in local worker processes, and on a Dask cluster started as a user starts
one (`dask scheduler` and one `dask worker` per worker, processes of their own in another folder, each worker
with its default threads); the scenario is given by a path relative to this process's folder, which the cluster
does not share. Checks that the three give the same points (bit for bit, wall times aside) and prints the times,
the speed-ups and the Dask time over the local pool's. Last line: one JSON object.

Run: python benchmarks/study_map.py [scenario.toml] [workers] [--no-serial]
"""

import os

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import json
import sys
import tempfile
import time
from pathlib import Path

from flexsim.scenario.loading import prepare
from flexsim.scenario.runner import run_point, study_steps
from flexsim.study import run_points, without_times

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
from dask_cluster import dask_cluster  # noqa: E402  (the tests' cluster, started as a user starts one)


def main():
    argv = [a for a in sys.argv[1:] if not a.startswith("--")]
    path = Path(argv[0]) if argv else ROOT / "scenarios" / "flying_wing_engines.toml"
    workers = int(argv[1]) if len(argv) > 1 else (os.cpu_count() or 1)
    path = Path(os.path.relpath(path.resolve()))  # relative, as a user gives it
    prep = prepare(path)
    out = tempfile.mkdtemp()
    args = [(str(path), k, p, out, study_steps(prep.scenario, k), prep.files) for k, _, points in prep.studies
            for p in points]
    # one study's shared arguments are the same objects (sent once to the cluster): a list per study
    by_study = [[a for a in args if a[1] == k] for k, _, _ in prep.studies]

    def run_all(**kw):
        return [r.to_json() for group in by_study for r in run_points(run_point, group, **kw)]

    times, results = {}, {}
    if "--no-serial" not in sys.argv:
        t = time.perf_counter()
        results["serial"] = run_all(workers=1)
        times["serial"] = time.perf_counter() - t
    t = time.perf_counter()
    results["local"] = run_all(workers=workers)
    times["local"] = time.perf_counter() - t
    with tempfile.TemporaryDirectory() as folder, dask_cluster(Path(folder), workers, nanny=True) as address:
        t = time.perf_counter()
        results["dask"] = run_all(scheduler=address)
        times["dask"] = time.perf_counter() - t
    same = len({json.dumps(without_times(r)) for r in results.values()}) == 1
    n_ok = sum(not r["failures"] for r in results["local"])
    print(f"{path}: {len(args)} points of {len(prep.studies)} studies ({n_ok} ok), {workers} workers, "
          f"load {os.getloadavg()[0]:.1f}")
    for k, v in times.items():
        print(f"  {k:7s} {v:7.1f} s" + (f"   speed-up over serial {times['serial'] / v:4.2f}" if "serial" in times
                                       else ""))
    print(f"  dask / local {times['dask'] / times['local']:.2f}; identical results: {same}")
    print(json.dumps({"points": len(args), "workers": workers, **{f"{k}_s": round(v, 2) for k, v in times.items()},
                      "dask_over_local": round(times["dask"] / times["local"], 3), "identical": same}))
    if not same:
        sys.exit(1)


if __name__ == "__main__":
    main()
