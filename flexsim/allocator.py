"""The C allocator's policy for a flexsim process (glibc on Linux; elsewhere nothing is done).

glibc's malloc gives the top of its heap back to the system whenever more than M_TRIM_THRESHOLD (128 kB, raised
only as mmapped blocks are freed) lies free there; flexsim's analyses allocate and free arrays of a few MB at a
high rate (the exact beam's block jacobian, the p-k pencils), so the same pages are returned and faulted in again:
the exact Goland p-k process spent 2.3-2.6 s of system time in page faults (783k minor faults) against 0.4 s before
those analyses (measured with /usr/bin/time; with the trim threshold raised: 56k faults, 0.25 s, and 3.7 s less CPU
in all). Raising the trim threshold and padding the heap's growth keeps the freed pages for reuse; the peak
resident memory is unchanged (242 against 237 MB there), the memory is kept until the process ends.
Setting either option also stops glibc from raising its mmap threshold (128 kB) as mapped blocks are freed, so
every array of 128 kB or more (a 96-state complex matrix is 147 kB) was mapped and unmapped on its own, its pages
faulted in at every allocation: the HALE wing's p-k process spent 1.6-10 s of system time so. Blocks below 32 MB
now come from the heap too (hale_wing: 0.4 s of system time, 66k minor faults).

rerun's library brings its own allocator (mimalloc 3.1.5 in rerun-sdk 0.47), which gives freed pages back to the
system 1 s after they were freed (its purge_delay): a recording's buffers (its ~10 MB of Arrow data, encoded and
compressed) were faulted in afresh at every recording after a run. ``MIMALLOC_PURGE_DELAY=-1`` keeps them for reuse
as the heap above: the business jet's recordings (benchmarks/gust_run.py's history, 20 per process, 0.2 s between
them) 2,900 -> 1,500 page faults each and -5.8 ms of their ~40 ms of CPU (median of 8 interleaved process pairs,
load 7), 14-20 MB more resident memory. mimalloc reads it when rerun's library is loaded, so it is set here, before
flexsim imports rerun (only when it writes a recording), and only where the environment does not set it.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys

M_TRIM_THRESHOLD, M_TOP_PAD, M_MMAP_THRESHOLD = -1, -2, -3  # glibc malloc.h
TRIM_THRESHOLD = 1 << 30  # bytes free at the heap's top before they are given back
TOP_PAD = 64 << 20  # bytes added to each growth of the heap
MMAP_THRESHOLD = 32 << 20  # blocks from this size on are mapped apart from the heap (glibc's largest)
RERUN_ALLOCATOR = {"MIMALLOC_PURGE_DELAY": "-1"}  # rerun's mimalloc: freed pages kept (never purged)


def keep_freed_memory() -> bool:
    """Set the policy above; True if the C library took it (glibc), False where there is no mallopt. rerun's
    allocator takes its part only if rerun was not imported yet."""
    for var, value in RERUN_ALLOCATOR.items():
        os.environ.setdefault(var, value)
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        mallopt = libc.mallopt
    except (OSError, AttributeError):  # not glibc (musl has no mallopt)
        return False
    mallopt.argtypes, mallopt.restype = [ctypes.c_int, ctypes.c_int], ctypes.c_int
    return (bool(mallopt(M_TRIM_THRESHOLD, TRIM_THRESHOLD)) and bool(mallopt(M_TOP_PAD, TOP_PAD))
            and bool(mallopt(M_MMAP_THRESHOLD, MMAP_THRESHOLD)))
