"""CasADi functions compiled to machine code once and kept in an on-disk cache.

CasADi's SX virtual machine costs about 2.3 ns per instruction; C code generated from the same function and
compiled with the system C compiler runs about 4 times faster (TOOLING.md; 0.33 -> 0.08 ms for the business
jet's right-hand side). Compiling a large function takes seconds (13 s for 140k instructions at -O1), so the
library is cached under a key of the function's serialization, the CasADi version and the compiler flags:
the same model compiles once per machine. The cache folder is ``$FLEXSIM_CACHE`` or ``~/.cache/flexsim``.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import casadi as ca

FLAGS = ("-O1", "-fPIC", "-shared")


class CompileError(RuntimeError):
    """The function could not be compiled (no C compiler, or the compiler failed)."""


def cache_dir() -> Path:
    return Path(os.environ.get("FLEXSIM_CACHE") or Path.home() / ".cache" / "flexsim")


def compiler() -> str | None:
    return os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")


def compiled(f: ca.Function, flags: tuple[str, ...] = FLAGS) -> ca.Function:
    """``f`` as an external function from a compiled library (built and cached on first use)."""
    key = hashlib.sha1("\n".join([f.serialize(), ca.__version__, " ".join(flags)]).encode()).hexdigest()[:20]
    name = f.name()
    lib = cache_dir() / f"{name}_{key}.so"
    if not lib.exists():
        cc = compiler()
        if cc is None:
            raise CompileError("no C compiler found (set CC)")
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
            os.replace(part, lib)  # atomic: a concurrent process sees the whole library or none
    return ca.external(name, str(lib))
