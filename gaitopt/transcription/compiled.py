"""Per-point Functions compiled to C and cached on disk (opt-in: ``solve_gait(..., compile=True)``,
``gaitopt solve --compile``).

The NLP's Jacobian and Lagrangian Hessian are assembled from per-point SX Functions mapped over the
mesh (:mod:`gaitopt.transcription.nlp`). Interpreted by CasADi's virtual machine, the per-point
Hessian of gait A (about 150,000 SX instructions) costs about 0.5 ms a point; compiled with
``gcc -O1`` about 0.1 ms. Compiling takes about 30 s, so each shared library is cached under
:func:`cache_dir`, named by the SHA-256 of its C source, the compiler, its flags and the CasADi
version: the next build of the same per-point Functions loads it in milliseconds. Only Functions that
are never differentiated again may be compiled (an ``external`` has no derivatives).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import casadi as ca

from gaitopt.errors import InputError, SolveError

CFLAGS = ("-O1", "-fPIC", "-shared")


def cache_dir() -> Path:
    """``$GAITOPT_CACHE``, else ``$XDG_CACHE_HOME/gaitopt``, else ``~/.cache/gaitopt``."""
    if os.environ.get("GAITOPT_CACHE"):
        return Path(os.environ["GAITOPT_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "gaitopt"


def check_cache_dir(cache: Path | None = None) -> Path:
    """The cache directory (default :func:`cache_dir`), created if missing; InputError (one line,
    naming the directory and ``GAITOPT_CACHE``) if it is not a directory or cannot be created or written."""
    cache = Path(cache) if cache is not None else cache_dir()
    hint = " (set GAITOPT_CACHE to a directory)"
    if cache.exists() and not cache.is_dir():
        raise InputError(f"cache of compiled functions {cache} is not a directory{hint}")
    try:
        cache.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise InputError(f"cannot create the cache of compiled functions {cache}: {e.strerror or e}{hint}") from None
    if not os.access(cache, os.W_OK | os.X_OK):
        raise InputError(f"cache of compiled functions {cache} is not writable{hint}")
    return cache


def compiler() -> str:
    """The C compiler: ``$CC``, else ``gcc``."""
    return os.environ.get("CC", "gcc")


def compile_functions(functions: list[ca.Function], cache: Path | None = None) -> list[ca.Function]:
    """The same Functions, evaluated by one compiled shared library (built once, then cached).

    Raises SolveError (one line) if the compiler is missing or fails, InputError if the cache is not a
    writable directory."""
    cache = check_cache_dir(cache)
    with tempfile.TemporaryDirectory() as tmp:
        cg = ca.CodeGenerator("gaitopt_nodes.c")
        for f in functions:
            cg.add(f)
        source = Path(cg.generate(tmp + os.sep)).read_bytes()
    cc = compiler()
    key = hashlib.sha256(b"\0".join([source, cc.encode(), " ".join(CFLAGS).encode(),
                                     ca.__version__.encode()])).hexdigest()[:20]
    lib = cache / f"nodes_{key}.so"
    if not lib.exists():
        _build(source, cc, lib)
    return [ca.external(f.name(), str(lib)) for f in functions]


def _build(source: bytes, cc: str, lib: Path) -> None:
    if shutil.which(cc) is None:
        raise SolveError(f"cannot compile the per-point functions: C compiler {cc!r} not found "
                         "(install gcc, set CC, or solve without --compile)")
    check_cache_dir(lib.parent)
    with tempfile.TemporaryDirectory(dir=lib.parent) as tmp:
        src, out = Path(tmp) / "nodes.c", Path(tmp) / "nodes.so"
        src.write_bytes(source)
        r = subprocess.run([cc, *CFLAGS, str(src), "-o", str(out)], capture_output=True, text=True)
        if r.returncode != 0:
            first = (r.stderr.strip().splitlines() or ["no output"])[0]
            raise SolveError(f"compiling the per-point functions with {cc} failed: {first}")
        os.replace(out, lib)  # atomic: a concurrent build or a crash never leaves half a library
