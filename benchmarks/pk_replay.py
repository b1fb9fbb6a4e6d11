"""The p-k of a flutter step replayed in one process on its stored frequency-domain models: the CPU of the p-k's
numerics alone (stability/pk.py, certified_roots.py, tracking.py), without the build, the linearizations or V-g.

`capture` runs a scenario as `flexsim run --no-figures` does and stores the first p-k's inputs whose family is a
speed polynomial (its SpeedPolynomialFamily, speeds, start roots, modes, reference semichord, and the exact
models its crossings were evaluated on) with pickle; `replay` runs pk.pk_method on them twice and reports the
process CPU of the second run (the first imports what the p-k imports lazily), the flutter points and, with an
output file, the roots (npz: P, K, F). Set MALLOC_MMAP_THRESHOLD_ / MALLOC_TRIM_THRESHOLD_ for a replay (README:
a fresh process otherwise spends seconds of system time on page faults of numpy's temporaries).

Run:  python benchmarks/pk_replay.py capture SCENARIO.toml FILE.pkl
      python benchmarks/pk_replay.py replay FILE.pkl [ROOTS.npz]
The last line of `replay` is one JSON object {"cpu_s", "first_cpu_s", "flutter"}.
"""

import os

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import json
import pickle
import sys
import tempfile
import time


def capture(scenario: str, path: str) -> None:
    from flexsim.cli import main
    from flexsim.stability import pk as pk_module

    original = pk_module.pk_method
    stored = []

    def recording(fd_of, speeds, starts, modes, b_ref, rtol=1e-5, exact_of=None):
        exact = {}

        def exact_rec(V):
            exact[V] = (exact_of or fd_of)(V)
            return exact[V]

        res = original(fd_of, speeds, starts, modes, b_ref, rtol, exact_of=exact_rec)
        if not stored and hasattr(fd_of, "__self__"):  # a speed polynomial's frequency_domain
            stored.append(dict(poly=fd_of.__self__, speeds=speeds, starts=starts, modes=modes, b_ref=b_ref,
                               rtol=rtol, exact=exact))
        return res

    pk_module.pk_method = recording
    with tempfile.TemporaryDirectory() as out:
        main(["run", scenario, "--out", out, "--quiet", "--no-figures"])
    if not stored:
        raise SystemExit("no p-k on a speed polynomial in this scenario")
    with open(path, "wb") as f:
        pickle.dump(stored[0], f)


def replay(path: str, roots: str | None) -> dict:
    import numpy as np
    import scipy.optimize  # noqa: F401  (imported by the tracker at its first assignment)

    from flexsim.stability import pk as pk_module

    with open(path, "rb") as f:
        d = pickle.load(f)

    def exact_of(V):
        return d["exact"][V] if V in d["exact"] else d["poly"].frequency_domain(V)

    def once():
        return pk_module.pk_method(d["poly"].frequency_domain, d["speeds"], d["starts"], d["modes"], d["b_ref"],
                                   d["rtol"], exact_of=exact_of)

    t0 = time.process_time()
    once()
    t1 = time.process_time()
    res = once()
    t2 = time.process_time()
    if roots:
        np.savez(roots, P=np.array([m.p for m in res.modes]), K=np.array([m.k for m in res.modes]),
                 F=np.array([(f[0], f[1]) for f in res.flutter]))
    return {"cpu_s": round(t2 - t1, 3), "first_cpu_s": round(t1 - t0, 3),
            "flutter": [[float(f[0]), float(f[1])] for f in res.flutter]}


if __name__ == "__main__":
    if len(sys.argv) >= 4 and sys.argv[1] == "capture":
        capture(sys.argv[2], sys.argv[3])
    elif len(sys.argv) >= 3 and sys.argv[1] == "replay":
        print(json.dumps(replay(sys.argv[2], sys.argv[3] if len(sys.argv) > 3 else None)))
    else:
        raise SystemExit(__doc__)
