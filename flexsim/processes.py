"""Processes: whether another one still runs (the locks of output folders and of background compiles), and ending
a process pool at once (on an interrupt)."""

from __future__ import annotations

import os
import time
from multiprocessing.connection import wait as ready


def alive(pid: int) -> bool:
    """True if process ``pid`` exists on this host (a process of another user counts)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def stop_pool(pool, wait: float = 2.0) -> None:
    """End a ProcessPoolExecutor now: its queued work dropped, its processes terminated, and this returns once they
    have exited (killed after ``wait`` s), so that nothing they were writing changes afterwards. Its futures are
    left to the pool: cancelling them here too made its manager thread fail (``InvalidStateError: CANCELLED``,
    printed from the thread) when it marked them broken."""
    procs = list((getattr(pool, "_processes", None) or {}).values())
    thread = getattr(pool, "_executor_manager_thread", None)  # read before shutdown, which sets it to None
    pool.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        p.terminate()
    deadline = time.monotonic() + wait
    while procs and time.monotonic() < deadline:  # a sentinel is ready once its process has exited
        done = ready([p.sentinel for p in procs], deadline - time.monotonic())
        procs = [p for p in procs if p.sentinel not in done]
    for p in procs:
        p.kill()
    if procs:
        ready([p.sentinel for p in procs], wait)
    # the pool's manager thread closes its wake-up pipe when it ends; if the interpreter exits first, the
    # executor's exit hook (concurrent.futures.process._python_exit) can write to that pipe as the thread closes
    # it, unlocked in CPython 3.11 ("OSError: [Errno 9] Bad file descriptor", printed at exit after an
    # interrupt): so the thread is let end here, its processes being gone (it reaps them itself: until it has, a
    # waitpid elsewhere may find no child to wait for and a process look as if it had not exited)
    if thread is not None and thread.is_alive():
        thread.join(wait)
