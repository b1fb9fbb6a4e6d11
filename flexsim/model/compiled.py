"""CasADi functions compiled to machine code once and kept in an on-disk cache.

CasADi's SX virtual machine costs about 2.3 ns per instruction; C code generated from the same function and
compiled with the system C compiler runs several times faster (TOOLING.md; the business jet's right-hand side,
150k instructions: 0.35 ms in the virtual machine, 0.05 ms compiled). Compiling a large function takes seconds
(15 s and 0.8 GB for the business jet at -O1; -O2 is no faster to run and takes 6 times longer to compile), so
the library is cached under a key of the function's serialization, the CasADi version and the compiler flags:
the same model compiles once per machine. The cache folder is ``$FLEXSIM_CACHE`` or ``~/.cache/flexsim``.

Three ways to ask (``mode``): ``True`` compiles now and waits; ``False`` never compiles; ``"auto"`` (the
default of time runs) uses the cached library if there is one and otherwise starts the compile in a detached
background process (one per library on the machine: a lock file next to it) and returns None, so that the
run goes on in the virtual machine and later runs pick the library up. ``FLEXSIM_COMPILE=0`` in the
environment turns "auto" into "never" (the test suite sets it).
"""

from __future__ import annotations

import atexit
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import casadi as ca

from ..processes import alive

FLAGS = ("-O1", "-fPIC", "-shared")
ENV = "FLEXSIM_COMPILE"  # "0" (or "false", "no", "off"): "auto" never compiles
STALE_LOCK_S = 3600.0  # a lock older than this (or whose process is gone) is taken over


class CompileError(RuntimeError):
    """The function could not be compiled (no C compiler, or the compiler failed)."""


def cache_dir() -> Path:
    return Path(os.environ.get("FLEXSIM_CACHE") or Path.home() / ".cache" / "flexsim")


def compiler() -> str | None:
    return os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")


def auto_enabled() -> bool:
    """Whether "auto" may compile: FLEXSIM_COMPILE is not 0/false/no/off."""
    return os.environ.get(ENV, "1").strip().lower() not in ("0", "false", "no", "off")


def library(f: ca.Function, flags: tuple[str, ...] = FLAGS, serialized: str | None = None) -> Path:
    """The cache path of ``f``'s library (the key: the function's serialization, CasADi version, flags);
    ``serialized``: ``f.serialize()`` where the caller has it already (the quickstart's right-hand side and outputs:
    21 MB of text, 0.45 s of CPU to serialize, once per run and not twice)."""
    text = f.serialize() if serialized is None else serialized
    key = hashlib.sha1("\n".join([text, ca.__version__, " ".join(flags)]).encode()).hexdigest()[:20]
    return cache_dir() / f"{f.name()}_{key}.so"


def build(serialized: str | Path, lib: str | Path, flags: tuple[str, ...] = FLAGS, cc: str | None = None) -> Path:
    """Generate C for the serialized function (a string, or a file holding it), compile it and write the
    library at ``lib`` atomically (a concurrent process sees the whole library or none)."""
    lib = Path(lib)
    cc = cc or compiler()
    if cc is None:
        raise CompileError("no C compiler found (set CC)")
    text = Path(serialized).read_text() if isinstance(serialized, Path) else serialized
    f = ca.Function.deserialize(text)
    name = f.name()
    lib.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        gen = ca.CodeGenerator(f"{name}.c", {"with_header": False})
        gen.add(f)
        src = gen.generate(tmp + os.sep)
        out = Path(tmp) / f"{name}.so"
        run = subprocess.run([cc, *flags, src, "-o", str(out)], capture_output=True, text=True)
        if run.returncode != 0:
            raise CompileError(f"{cc} failed on {name}: {run.stderr.strip()[:500]}")
        part = lib.with_suffix(f".{os.getpid()}.part")
        shutil.copyfile(out, part)
        os.replace(part, lib)
    return lib


def compiled(f: ca.Function, flags: tuple[str, ...] = FLAGS) -> ca.Function:
    """``f`` as an external function from a compiled library, compiled now (and cached) if it is not."""
    text = f.serialize()
    lib = library(f, flags, text)
    if not lib.exists():
        build(text, lib, flags)
    return ca.external(f.name(), str(lib))


def _lock_alive(lock: Path) -> bool:
    try:
        pid = int(lock.read_text().split()[0])
        age = time.time() - lock.stat().st_mtime
    except (OSError, ValueError, IndexError):
        return False
    return age <= STALE_LOCK_S and alive(pid)


def failed_reason(lib: Path) -> str | None:
    """Why a background compile of ``lib`` failed (it is not retried), or None."""
    bad = lib.with_suffix(".failed")
    try:
        return bad.read_text().strip()[:500] or "the compiler failed"
    except OSError:
        return None


def compile_in_background(f: ca.Function, lib: Path, flags: tuple[str, ...] = FLAGS,
                          serialized: str | None = None) -> bool:
    """Start compiling ``f`` (``serialized``: its serialization, if the caller has it) into ``lib`` in a detached
    process (niced, its own session, no terminal output) unless one is already at it; True if a compile is (now)
    under way."""
    cc = compiler()
    if cc is None:
        return False
    lib.parent.mkdir(parents=True, exist_ok=True)
    lock = lib.with_suffix(".lock")
    for _ in range(2):
        try:
            fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            break
        except FileExistsError:
            if _lock_alive(lock):
                return True
            lock.unlink(missing_ok=True)  # stale: its process is gone
    else:
        return False
    src = lib.with_suffix(".casadi")
    try:
        part = src.with_suffix(f".{os.getpid()}.part")
        part.write_text(f.serialize() if serialized is None else serialized)
        os.replace(part, src)
        proc = subprocess.Popen(
            [sys.executable, "-m", "flexsim.model.compile_job", str(src), str(lib), str(lock), cc, *flags],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, close_fds=True,
            start_new_session=True)
    except OSError:
        os.close(fd)
        lock.unlink(missing_ok=True)
        return False
    os.write(fd, f"{proc.pid}\n".encode())
    os.close(fd)
    _announce(f.name(), proc.pid, lib)
    return True


_STARTED: list[tuple[str, int, Path]] = []  # (function, pid, library) of the compiles this process started


def _announce(name: str, pid: int, lib: Path) -> None:
    """Say on stderr that a compile runs in the background, and make sure the process says at its exit which are
    still running (they outlive it on purpose: the library is for later runs)."""
    if not _STARTED:
        atexit.register(_still_running_at_exit)
    _STARTED.append((name, pid, lib))
    print(f"flexsim: compiling {name} to machine code in the background (pid {pid}): this run goes on in CasADi's "
          f"virtual machine, later runs load {lib}", file=sys.stderr, flush=True)


def background_compiles() -> list[tuple[str, int, Path]]:
    """The background compiles this process started that are still running: (function, pid, library)."""
    return [(name, pid, lib) for name, pid, lib in _STARTED
            if not lib.exists() and _lock_alive(lib.with_suffix(".lock"))]


def _still_running_at_exit() -> None:
    for name, pid, lib in background_compiles():
        try:
            print(f"flexsim: the background compile of {name} (pid {pid}) is still running: it ends by itself and "
                  f"writes {lib} for later runs", file=sys.stderr, flush=True)
        except (OSError, ValueError):  # stderr closed at exit
            pass


def compiled_or_pending(f: ca.Function, flags: tuple[str, ...] = FLAGS) -> tuple[ca.Function | None, str,
                                                                                Path | None]:
    """The "auto" mode: (external function, "compiled", library) if ``f``'s library is cached; otherwise
    (None, why the virtual machine runs, the library a background compile is writing or None): compiling in
    the background, no compiler, switched off, or the reason an earlier compile failed."""
    if not auto_enabled():
        return None, "virtual machine", None  # switched off on purpose: nothing to explain
    text = f.serialize()  # the library's key, and what a background compile reads
    lib = library(f, flags, text)
    if lib.exists():
        return ca.external(f.name(), str(lib)), "compiled", lib
    why = failed_reason(lib)
    if why is not None:
        return None, f"virtual machine (compiling failed: {why})", None
    if compile_in_background(f, lib, flags, text):
        return None, "virtual machine (compiling in the background)", lib
    return None, "virtual machine (no C compiler)", None
