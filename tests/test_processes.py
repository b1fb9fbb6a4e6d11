"""flexsim.processes.stop_pool: a pool ended on an interrupt leaves nothing running that could write at exit."""

import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context

from flexsim.processes import stop_pool


def _sleep(seconds: float) -> float:
    time.sleep(seconds)
    return seconds


def test_a_stopped_pool_has_no_process_and_no_manager_thread_left():
    """After stop_pool its processes have exited and its manager thread has ended (and closed its wake-up pipe;
    the thread read before the pool's shutdown, which sets the pool's attribute to None: read after, as it was,
    this checked nothing, and stop_pool, which read it after too, never waited for the thread, whose own reaping of
    the processes then raced the test's join: exitcode None, seen once in the suite):
    the executor's exit hook then has no pipe to write to as the thread closes it (CPython 3.11's unlocked race,
    "OSError: [Errno 9] Bad file descriptor" printed at exit after an interrupt, seen once in test_interrupts)."""
    pool = ProcessPoolExecutor(max_workers=1, mp_context=get_context("spawn"))
    for _ in range(3):  # one running, one in the call queue, one pending
        pool.submit(_sleep, 30.0)
    procs = list(pool._processes.values())
    thread = pool._executor_manager_thread  # before stop_pool: the pool's shutdown sets the attribute to None
    assert thread is not None and thread.is_alive()
    t0 = time.monotonic()
    stop_pool(pool, wait=5.0)
    assert time.monotonic() - t0 < 5.0
    for p in procs:  # exited (its sentinel closes just before the kernel reports the exit: reaped here)
        p.join(1.0)
    assert procs and all(p.exitcode is not None for p in procs)
    assert not thread.is_alive()
