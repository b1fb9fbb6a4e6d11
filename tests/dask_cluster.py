"""A Dask cluster started as a user starts one, for the tests and benchmarks/study_map.py: ``dask scheduler`` and
``dask worker`` processes of their own in a folder of their own."""

import os
import signal
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def dask_cluster(folder: Path, n_workers: int = 2, nanny: bool = False):
    """A Dask scheduler and ``n_workers`` workers started as a user starts them (``dask scheduler``, ``dask
    worker``: processes of their own, in ``folder``, not this one); their address. Each worker has the default
    threads (the cores), as `dask worker ADDRESS` has; ``nanny``: with Dask's nanny (its default: a process of
    its own that only watches its worker and restarts it), else without. Every process is ended on the way out,
    failed or not: the workers first, then the scheduler (ended together, a worker that lost its scheduler while
    it closed on SIGTERM hung for the 10 s allowed in 5 of 9 tries, Dask 2026.11; the workers first: 0 of 8),
    each killed if it has not ended 10 s after SIGTERM. Start it only when needed: an idle cluster takes 8 % of a
    core (heartbeats, the workers' profilers)."""
    from dask.distributed import Client

    folder.mkdir(exist_ok=True)
    file = folder / "scheduler.json"
    procs = []

    def start(*args):
        procs.append(subprocess.Popen([sys.executable, "-m", "dask", *args], cwd=folder, stdout=subprocess.DEVNULL,
                                      stderr=subprocess.DEVNULL, start_new_session=True))

    try:
        start("scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard", "--scheduler-file", str(file))
        for _ in range(n_workers):
            start("worker", "--scheduler-file", str(file), "--no-dashboard", *(() if nanny else ("--no-nanny",)))
        deadline = time.monotonic() + 120
        while not file.exists() and time.monotonic() < deadline:
            time.sleep(0.2)
        with Client(scheduler_file=str(file), timeout=60) as client:
            client.wait_for_workers(n_workers, timeout=120)
            address = client.scheduler.address
        yield address
    finally:
        for group in (procs[1:], procs[:1]):  # the workers, then the scheduler
            for p in group:
                try:
                    os.killpg(p.pid, signal.SIGTERM)
                except ProcessLookupError:
                    pass
            for p in group:
                try:
                    p.wait(10)
                except subprocess.TimeoutExpired:
                    os.killpg(p.pid, signal.SIGKILL)
                    p.wait()
