"""CPU of one model's build and first analysis: a shipped scenario cut to one step (its header and that step; no
references, studies or trends), run as a whole `flexsim run --no-figures` process with the function store off
(every CasADi function built, none loaded), k times each; the process's user + system CPU, its median and the peak
memory. What the derivatives of a model cost shows here: the residual's jacobians (functions.lin_states /
lin_winds), the trim's (IPOPT's nlpsol), the kinetic and output functions.

Cases (name: scenario, step label):
  flying_wing   scenarios/flying_wing_engines.toml "case a" (one engine-map point: Jones strips, 9 trims, p method)
  goland_modal  scenarios/goland_wing.toml "Goland wing, finite-state Jones" (two models, US and QS, 100 speeds)
  nguyen        scenarios/nguyen_transport.toml "modes" (one trim at M 0.8, two linearizations)
  tuzcu         scenarios/tuzcu_business_jet.toml "QR, sea level, M 0.5-0.85" (8 rigid trims)

Run:  python benchmarks/model_build.py [case ...] [--k 3] [--tree PATH]   (--tree: the flexsim tree to time, for
      an A/B of two trees; default this one)
Last line: one JSON object {case: {"cpu_s": [...], "median_cpu_s", "peak_rss_mb", "exit"}}.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CASES = {
    "flying_wing": ("flying_wing_engines.toml", "case a"),
    "goland_modal": ("goland_wing.toml", "Goland wing, finite-state Jones"),
    "nguyen": ("nguyen_transport.toml", "modes"),
    "tuzcu": ("tuzcu_business_jet.toml", "QR, sea level, M 0.5-0.85"),
}


def one_step(scenario: Path, label: str, tree: Path) -> str:
    """The scenario's text before its first table array, its aircraft path made absolute, and the [[step]] whose
    label is ``label``."""
    blocks, head = [], []
    for line in scenario.read_text().splitlines():
        if line.startswith("[["):
            blocks.append([line])
        elif blocks:
            blocks[-1].append(line)
        else:
            head.append(line)
    header = "\n".join(head).replace('"../aircraft/', f'"{tree / "aircraft"}/')
    steps = [b for b in blocks if b[0].strip() == "[[step]]" and f'label = "{label}"' in b]
    if len(steps) != 1:
        raise SystemExit(f"{scenario}: no single step labelled {label!r}")
    return header + "\n" + "\n".join(steps[0]) + "\n"


def run(case: str, tree: Path, k: int) -> dict:
    name, label = CASES[case]
    text = one_step(tree / "scenarios" / name, label, tree)
    env = {**os.environ, "PYTHONPATH": str(tree), "FLEXSIM_FUNCTION_STORE": "0", "FLEXSIM_COMPILE": "0",
           "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "RERUN_ANALYTICS": "0",
           "MPLBACKEND": "Agg"}
    cpu, peak, code = [], 0.0, 0
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"{case}.toml"
        path.write_text(text)
        for i in range(k):
            p = subprocess.Popen([sys.executable, "-m", "flexsim.cli", "run", str(path), "--out", f"{tmp}/out{i}",
                                  "--quiet", "--no-figures"], env=env, cwd=tmp, stdout=subprocess.DEVNULL,
                                 stderr=subprocess.PIPE, text=True)
            err = p.stderr.read()
            _, status, use = os.wait4(p.pid, 0)  # this process's own CPU and peak memory
            p.returncode = os.waitstatus_to_exitcode(status)
            cpu.append(round(use.ru_utime + use.ru_stime, 2))
            peak = max(peak, use.ru_maxrss / 1024)  # kB on Linux
            code = code or p.returncode
            print(case, i, cpu[-1], err.strip().splitlines()[-1:] if p.returncode else "", flush=True)
    cpu_sorted = sorted(cpu)
    return {"cpu_s": cpu, "median_cpu_s": cpu_sorted[len(cpu) // 2], "peak_rss_mb": round(peak, 1), "exit": code}


def main(argv: list[str]) -> None:
    k, tree, cases = 3, ROOT, []
    it = iter(argv)
    for a in it:
        if a == "--k":
            k = int(next(it))
        elif a == "--tree":
            tree = Path(next(it)).resolve()
        else:
            cases.append(a)
    unknown = [c for c in cases if c not in CASES]
    if unknown:
        raise SystemExit(f"unknown case {unknown[0]!r} (one of {', '.join(CASES)})")
    out = {c: run(c, tree, k) for c in cases or list(CASES)}
    print(json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1:])
