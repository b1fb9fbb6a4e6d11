"""Independent numerical work side by side in threads (numpy's LAPACK and ufuncs and scipy.sparse's products release
the GIL; scipy.linalg.eig's wrapper holds it, so stability/eigen.py takes numpy's dgeev; CasADi's evaluations hold it
too: only numpy/scipy work gains from a thread).

``concurrently(f, g, ...)`` returns ``(f(), g(), ...)``: the first call runs in the caller's thread, each other one
in a thread of its own, started here and joined before it returns (an interrupt raised during the join leaves a
thread to finish its call alone, then end). The calls must be independent (no call writes what another reads), so
each result is what the call gives alone: the same numbers bit for bit as one after the other, whatever the
threads' timing. That holds with one BLAS thread per call (the command line, the benchmarks and the tests set
OPENBLAS_NUM_THREADS / OMP_NUM_THREADS / MKL_NUM_THREADS to 1): a multi-threaded BLAS already spreads one call over
the cores and may share them out differently between concurrent calls, so then (``ENABLED`` False: a variable unset
or not 1 when this module is first imported, which the command line does after setting them) the calls run one
after the other in the caller's thread, as they do where the work is small (``worth``: a thread's start costs about
50 us).

An exception of a call is raised after every thread has ended, the first call's in argument order first.

In a study's worker processes (flexsim/study.py: the local pool's workers from their initializer, a Dask task for
its duration) the threads are off (``off``): those run one process per core, so a thread finds no free core and
only adds its cost (stop 35: +25-50 % CPU per condition at 45 elements per wing on a quiet machine, no wall gain).
"""

from __future__ import annotations

import os
import threading
from contextlib import contextmanager
from typing import Callable, Iterator

_BLAS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
ENABLED = (os.cpu_count() or 1) > 1 and all(os.environ.get(v, "").strip() == "1" for v in _BLAS)
MIN_FLOPS = 2e6  # below about this much work per call (~1 ms), the calls run one after the other


def disable() -> None:
    """Calls in turn from now on in this process (a study's worker process: one per core)."""
    global ENABLED
    ENABLED = False


@contextmanager
def off() -> Iterator[None]:
    """Calls in turn within the block (a Dask task of a study), as before it after it (the caller makes sure that no
    other task of this process runs meanwhile: flexsim.study.one_at_a_time)."""
    global ENABLED
    was, ENABLED = ENABLED, False
    try:
        yield
    finally:
        ENABLED = was


def worth(flops: float) -> bool:
    """Whether calls of about ``flops`` floating-point operations each are worth a thread."""
    return ENABLED and flops >= MIN_FLOPS


def concurrently(*calls: Callable[[], object], parallel: bool = True) -> tuple:
    """(calls[0](), calls[1](), ...): side by side in threads where ``parallel`` and ENABLED, else in turn."""
    if not (parallel and ENABLED) or len(calls) < 2:
        return tuple(c() for c in calls)
    results: list = [None] * len(calls)
    errors: list = [None] * len(calls)

    def run(i: int) -> None:
        try:
            results[i] = calls[i]()
        except BaseException as e:  # noqa: BLE001 (raised in the caller's thread, below)
            errors[i] = e

    threads = [threading.Thread(target=run, args=(i,), name=f"flexsim concurrently {i}", daemon=True)
               for i in range(1, len(calls))]
    try:
        for t in threads:
            t.start()
        run(0)
    finally:
        for t in threads:
            if t.ident is not None:
                t.join()
    for e in errors:
        if e is not None:
            raise e
    return tuple(results)
