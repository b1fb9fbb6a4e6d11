"""Reading an input file (aircraft or scenario TOML) into its data within the limits every input file has: a path
flexsim accepts (paths.py), a regular file (no FIFO, device or folder), at most MAX_FILE_BYTES, UTF-8, nested at
most MAX_DEPTH deep (toml_scan.py before parsing, then on the data). Apart from the loader (load.py) so that a
command refusing a file (``flexsim check /dev/zero``) imports neither pydantic nor the schemas."""

from __future__ import annotations

import os
import tomllib
from pathlib import Path

from ..errors import SpecError
from .toml_scan import nesting_problem

MAX_FILE_BYTES = 1 << 20  # 1 MiB: the largest shipped file is 30 kB
MAX_DEPTH = 16  # tables and arrays nested in one another


def read_toml(path: str | Path) -> dict:
    """The TOML file's data; an invalid path (paths.py), a missing, unreadable, special (FIFO, device), too large,
    too deeply nested (a dotted key or brackets, found by a scan before parsing: toml_scan.py) or malformed file
    raises SpecError naming it."""
    import stat

    from ..paths import path_problem, shown

    problem = path_problem(path)
    if problem is not None:
        raise SpecError(f"{shown(path)}: the path {problem}")
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise SpecError(f"{path}: file not found") from None
    except OSError as e:
        raise SpecError(f"{path}: cannot read the file ({e.strerror})") from None
    if not stat.S_ISREG(info.st_mode):
        raise SpecError(f"{path}: not a regular file (a directory, FIFO or device cannot be read as TOML)")
    if info.st_size > MAX_FILE_BYTES:
        raise SpecError(f"{path}: the file is {info.st_size} bytes, more than the {MAX_FILE_BYTES} bytes allowed")
    try:
        with open(path, "rb") as f:
            raw = f.read(MAX_FILE_BYTES + 1)
        if len(raw) > MAX_FILE_BYTES:
            raise SpecError(f"{path}: the file is more than the {MAX_FILE_BYTES} bytes allowed")
        text = raw.decode("utf-8")
        problem = nesting_problem(text, MAX_DEPTH)  # before parsing: the parser's cost grows faster than the text
        if problem is not None:
            raise SpecError(f"{path}: {problem}")
        data = tomllib.loads(text)
    except OSError as e:
        raise SpecError(f"{path}: cannot read the file ({e.strerror})") from None
    except UnicodeDecodeError:
        raise SpecError(f"{path}: not a UTF-8 text file") from None
    except tomllib.TOMLDecodeError as e:
        raise SpecError(f"{path}: TOML syntax error: {e}") from None
    except RecursionError:
        raise SpecError(f"{path}: tables or arrays nested too deeply") from None
    if _depth(data) > MAX_DEPTH:
        raise SpecError(f"{path}: tables or arrays nested more than {MAX_DEPTH} deep")
    return data


def _depth(x, limit: int = MAX_DEPTH + 1) -> int:
    """Nesting depth of tables and arrays (stops counting past ``limit``)."""
    depth, level = 0, [x]
    while level and depth <= limit:
        depth += 1
        nxt = []
        for v in level:
            if isinstance(v, dict):
                nxt.extend(v.values())
            elif isinstance(v, list):
                nxt.extend(v)
        level = [v for v in nxt if isinstance(v, (dict, list))]
    return depth
