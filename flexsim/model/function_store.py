"""CasADi functions kept on disk between runs, so that a large model's jacobians are built once per machine.

Building the symbolic jacobians of the business jet (172 states) takes 5-9 s per run; loading their serialization
(CasADi's own format, ``Function.serialize``) takes a fifth of that. A function is stored under a key made of
what it is derived from: the serialization of the model's symbolic expressions (every residual, load and output
expression), the function's name, the source text of the module that derives it, and the CasADi version; the
same model on the same code loads what it built before, and anything else builds afresh. Only functions that
took at least MIN_BUILD_S to build and have at most MAX_INSTRUCTIONS are stored (small models build faster
than they load, very large functions serialize and load as slowly as they build), and only those whose build took
at least STORE_GAIN times the load their instructions would cost (LOAD_S_PER_INSTRUCTION): loading costs about the
same per instruction for every function, building does not (measured, CPU: the business jet's linearization, 0.90 M
instructions, built in 5.7 s, loads in 1.3 s; a 20-element exact Goland wing's, 1.64 M instructions, builds in
2.3 s and loads in 2.8 s, after 3.5 s of serializing): serialized at once
(CasADi is not thread-safe), compressed and written by a thread while the run goes on. Files are zlib
compressed and written atomically; the least recently used are removed beyond MAX_MB; a file that cannot be read is built again. ``$FLEXSIM_FUNCTION_STORE=0`` turns the store off; its folder is
``$FLEXSIM_CACHE/functions`` (default ``~/.cache/flexsim/functions``).
"""

from __future__ import annotations

import hashlib
import inspect
import os
import threading
import time
import zlib
from pathlib import Path
from typing import Callable

import casadi as ca

MIN_BUILD_S = 0.5
MAX_INSTRUCTIONS = 10_000_000  # beyond it serializing and loading cost as much as building: not stored (the
# 45-element flying wing's linearization, 32.5 M instructions: built in 77 s, serialized in as long, 422 MB)
LOAD_S_PER_INSTRUCTION = 1.5e-6  # CPU s to load a stored function, per instruction (1.2-1.7e-6 measured)
STORE_GAIN = 2.0  # a function is stored if its build took at least this many times its estimated load
MAX_MB = 2000.0
ENV = "FLEXSIM_FUNCTION_STORE"


def store_dir() -> Path:
    return Path(os.environ.get("FLEXSIM_CACHE") or Path.home() / ".cache" / "flexsim") / "functions"


class FunctionStore:
    """Functions of one model by name, loaded from or saved to the store (module docstring)."""

    def __init__(self, model_key: str, folder: Path | None = None, enabled: bool | None = None):
        self.model_key = model_key
        self.folder = folder or store_dir()
        self.enabled = (os.environ.get(ENV, "1") != "0") if enabled is None else enabled
        self.loaded: list[str] = []  # names loaded from the store (for the tests and the notes)
        self._writing: list[threading.Thread] = []

    def wait(self) -> None:
        """Until the functions being written are on disk."""
        for th in self._writing:
            th.join()
        self._writing.clear()

    @classmethod
    def for_expressions(cls, inputs: list, outputs: list, source: object, **kw) -> "FunctionStore":
        """The store of a model whose symbolic content is ``outputs`` (SX expressions of the symbols ``inputs``)
        and whose functions are derived by the code of ``source`` (a module or class). If the content cannot be
        serialized (an expression with other free symbols), the store is off; so it is when turned off
        ($FLEXSIM_FUNCTION_STORE=0, ``enabled=False``), without the content serialized for a key nobody reads."""
        if not kw.get("enabled", os.environ.get(ENV, "1") != "0"):
            return cls("", enabled=False)
        h = hashlib.sha256()
        h.update(ca.__version__.encode())
        h.update(inspect.getsource(source).encode())
        try:
            h.update(ca.Function("model_content", inputs, outputs).serialize().encode())
        except RuntimeError:
            return cls("", enabled=False)
        return cls(h.hexdigest()[:32], **kw)

    def _path(self, name: str) -> Path:
        return self.folder / f"{self.model_key}_{name}.casadi.z"

    def get(self, name: str, make: Callable[[], ca.Function]) -> ca.Function:
        if not self.enabled:
            return make()
        path = self._path(name)
        if path.is_file():
            try:
                f = ca.Function.deserialize(zlib.decompress(path.read_bytes()).decode())
                os.utime(path)  # recently used
                self.loaded.append(name)
                return f
            except (OSError, RuntimeError, zlib.error, UnicodeDecodeError):
                pass  # unreadable or from another CasADi: build it again (and replace it)
        t = time.thread_time()  # the build's CPU time (the store's writes run in other threads)
        f = make()
        if _worth_storing(time.thread_time() - t, _instructions(f)):
            # serialized and encoded here (a fifth of the build): CasADi is not thread-safe, and a serialization in
            # a thread beside the run's own CasADi work corrupted the heap once ("corrupted double-linked list" in
            # a study worker); a thread compresses and writes the bytes while the run goes on, both without the
            # GIL (encoding in the thread held it and slowed the run by a third), not a daemon: the interpreter
            # waits for it before it exits
            th = threading.Thread(target=self._save, args=(path, f.serialize().encode()), name=f"store {name}")
            th.start()
            self._writing.append(th)
        return f

    def _save(self, path: Path, text: bytes) -> None:
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            data = zlib.compress(text, 1)
            tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
            tmp.write_bytes(data)
            os.replace(tmp, path)
            self._trim()
        except (OSError, RuntimeError):
            pass  # a store that cannot be written (read-only home, full disk) only costs time

    def _trim(self) -> None:
        for tmp in self.folder.glob(".*.tmp"):  # left by a process killed while it wrote
            try:
                if time.time() - tmp.stat().st_mtime > 3600:
                    tmp.unlink()
            except OSError:
                pass
        files = sorted(self.folder.glob("*.casadi.z"), key=lambda p: p.stat().st_mtime)
        total = sum(p.stat().st_size for p in files)
        limit = float(os.environ.get("FLEXSIM_FUNCTION_STORE_MB", MAX_MB)) * 1e6
        while files and total > limit:
            p = files.pop(0)
            total -= p.stat().st_size
            p.unlink(missing_ok=True)


def _worth_storing(build_s: float, instructions: int) -> bool:
    """Whether a function built in ``build_s`` with ``instructions`` loads faster than it builds (module
    docstring)."""
    return (build_s >= MIN_BUILD_S and instructions <= MAX_INSTRUCTIONS
            and build_s >= STORE_GAIN * LOAD_S_PER_INSTRUCTION * instructions)


def _instructions(f: ca.Function) -> int:
    """The function's instruction count (0 where CasADi gives none)."""
    try:
        return int(f.n_instructions())
    except RuntimeError:
        return 0
