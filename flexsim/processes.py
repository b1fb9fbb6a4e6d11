"""Whether another process still runs: used by the locks of output folders and of background compiles."""

from __future__ import annotations

import os


def alive(pid: int) -> bool:
    """True if process ``pid`` exists on this host (a process of another user counts)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
