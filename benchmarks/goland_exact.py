"""Issue 23's goal for Goland's wing as a geometrically exact beam: the Theodorsen p-k and V-g step of
scenarios/goland_wing.toml (its third step) on aircraft/goland_wing.toml with ``beam = "exact"`` and
``n_elements = 20``, as a whole `flexsim run --no-figures` process from an empty store ($FLEXSIM_CACHE a new empty
folder for each run: every CasADi function built), several times. Prints each run's CPU (user + sys of the process,
from its own rusage) and peak RSS, then the medians; the goal is under 3 s of CPU.
Last line: one JSON object (cpu_s, peak_rss_mb, wall_s, analysis_s, pk_s, vg_s, runs, load, bytecode).

flexsim's bytecode is compiled first (``python -m compileall``), as an installed package has it (pip compiles it at
install): where the environment sets PYTHONDONTWRITEBYTECODE=1 (this machine does) and the tree's bytecode is stale,
every process would otherwise compile flexsim's modules from source, 0.15-0.25 s of CPU that a user's run does not
pay; ``--source`` leaves the bytecode as it is (the last line's "bytecode" says which).

Run: python benchmarks/goland_exact.py [runs] [--source]
"""

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
       "RERUN_ANALYTICS": "0"}
N_ELEMENTS = 20


def aircraft(folder: Path) -> Path:
    """aircraft/goland_wing.toml with its wing an exact beam of N_ELEMENTS elements (after its n_strips line)."""
    lines = (ROOT / "aircraft" / "goland_wing.toml").read_text().splitlines()
    at = next(i for i, line in enumerate(lines) if line.startswith("n_strips"))
    lines[at + 1:at + 1] = ['beam = "exact"', f"n_elements = {N_ELEMENTS}"]
    path = folder / "goland_exact.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def scenario(folder: Path) -> Path:
    """The scenario's header and its Theodorsen step, on the exact-beam aircraft."""
    text = (ROOT / "scenarios" / "goland_wing.toml").read_text()
    head, *steps = text.split("[[step]]")
    theodorsen = [s for s in steps if "Theodorsen" in s][0]
    head = "\n".join(f'aircraft = "{aircraft(folder)}"' if line.startswith("aircraft") else line
                     for line in head.splitlines()) + "\n"
    path = folder / "goland_exact_pk.toml"
    path.write_text(head + "[[step]]" + theodorsen)
    return path


def timed(cmd: list[str], env: dict) -> tuple[float, float, float]:
    """(wall s, CPU s, peak RSS MB) of one child process, from its own rusage (os.wait4)."""
    t = time.perf_counter()
    p = subprocess.Popen(cmd, env=env, cwd=ROOT, stdout=subprocess.DEVNULL)
    _, status, ru = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t
    p.returncode = os.waitstatus_to_exitcode(status)
    if p.returncode:
        raise subprocess.CalledProcessError(p.returncode, cmd)
    return wall, ru.ru_utime + ru.ru_stime, ru.ru_maxrss / 1024


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    runs = int(args[0]) if args else 5
    compiled = "--source" not in sys.argv
    if compiled:
        subprocess.run([sys.executable, "-m", "compileall", "-q", str(ROOT / "flexsim")], check=True,
                       stdout=subprocess.DEVNULL)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        scen = scenario(Path(tmp))
        for i in range(runs):
            out, cache = Path(tmp) / f"out{i}", Path(tmp) / f"cache{i}"  # a new, empty store each run
            wall, cpu, rss = timed([sys.executable, "-m", "flexsim.cli", "run", str(scen), "--out", str(out),
                                    "--quiet", "--no-figures"], {**ENV, "FLEXSIM_CACHE": str(cache)})
            res = json.loads((out / "results.json").read_text())
            secs = {e["method"]: e["seconds"] for e in res["flutter"]}
            rows.append({"cpu_s": cpu, "peak_rss_mb": rss, "wall_s": wall, "analysis_s": res["wall_time_s"],
                         "pk_s": secs.get("pk", float("nan")), "vg_s": secs.get("vg", float("nan"))})
            print(f"run {i + 1}: " + ", ".join(f"{k} {v:.2f}" for k, v in rows[-1].items()), flush=True)
    med = {k: statistics.median(r[k] for r in rows) for k in rows[0]}
    med["runs"] = runs
    med["load"] = os.getloadavg()[0]
    med["bytecode"] = "compiled" if compiled else "as found"
    print(f"medians of {runs} runs (load {med['load']:.2f}): " + ", ".join(
        f"{k} {v:.3f}" for k, v in med.items() if k not in ("runs", "load", "bytecode")))
    print(json.dumps(med))


if __name__ == "__main__":
    main()
