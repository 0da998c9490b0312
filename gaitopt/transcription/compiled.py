"""Per-point Functions compiled to C and cached on disk.

The NLP's Jacobian and Lagrangian Hessian are assembled from per-point SX Functions mapped over the
mesh (:mod:`gaitopt.transcription.nlp`). Interpreted by CasADi's virtual machine, the per-point
Hessian of gait A (about 150,000 SX instructions) costs about 0.5 ms a point; compiled with
``gcc -O1`` about 0.1 ms. Compiling takes about 30 s, so each shared library is cached under
:func:`cache_dir`, named by the SHA-256 of its C source, the compiler, its flags and the CasADi
version: the next build of the same per-point Functions loads it in milliseconds. Only Functions that
are never differentiated again may be compiled (an ``external`` has no derivatives).

Three modes (``SolveContext.compile``, ``gaitopt solve --compile/--no-compile``):

* ``True``: build the library now if it is not cached (about 30 s of gcc), then use it;
* ``False``: CasADi's virtual machine;
* :data:`AUTO` (the commands' default when a compiler is found): the cached library if there is one;
  otherwise the interpreted Functions now, and the library built in the background (a ``nice`` gcc
  that outlives the command, one per library however many processes ask), for the next NLP built
  (:class:`~gaitopt.solve.reuse.NLPCache` rebuilds an NLP once its library has appeared).

``-ffp-contract=off`` keeps every multiply and add separate, as CasADi's virtual machine evaluates
them, so the compiled Functions return the interpreted ones' values to the last bit
(``tests/test_transcription_compiled.py``): which of the two an NLP uses changes its speed, never
Ipopt's iterates, and AUTO's timing cannot change a result.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

from gaitopt.errors import InputError, SolveError

CFLAGS = ("-O1", "-ffp-contract=off", "-fPIC", "-shared")
#: the mode that uses a cached library or builds it in the background (see the module's docstring)
AUTO = "auto"
#: a background build's claim (``<lib>.building``) older than this (s) is taken for a crashed build
STALE_BUILD_S = 900.0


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


def _usable_cache(cache: Path | None = None) -> Path | None:
    """The cache directory (default :func:`cache_dir`) if the compiler is found and the cache is a
    writable directory, else None."""
    if shutil.which(compiler()) is None:
        return None
    try:
        return check_cache_dir(cache)
    except InputError:
        return None


def auto_available() -> bool:
    """Whether :data:`AUTO` can compile here: ``$GAITOPT_COMPILE`` is not "0", the compiler is found and
    the cache directory is writable."""
    return os.environ.get("GAITOPT_COMPILE", "") != "0" and _usable_cache() is not None


def mode_key(mode):
    """A compile mode as a cache key: :data:`AUTO` as it is, anything else as True or False."""
    return mode if mode == AUTO else bool(mode)


def resolve_mode(mode):
    """A command's ``--compile`` value as the mode it runs: :data:`AUTO` becomes False where
    :func:`auto_available` says it cannot compile."""
    return False if mode == AUTO and not auto_available() else mode


def add_compile_arguments(parser) -> None:
    """A command's ``--compile`` (build the library now, wait for gcc) and ``--no-compile`` (interpreted);
    neither: :data:`AUTO`."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--compile", dest="compile", action="store_const", const=True, default=AUTO,
                       help="compile the per-point derivatives to C with gcc now if not cached (about 30 s once). "
                            "Default: a cached library is used, else one is built in the background for the next "
                            "run (GAITOPT_COMPILE=0: never)")
    group.add_argument("--no-compile", dest="compile", action="store_const", const=False,
                       help="the interpreted per-point derivatives only (the same values, slower)")


def compile_mode(args):
    """The mode a command's parsed ``--compile/--no-compile`` runs (:func:`resolve_mode`); with True,
    the cache directory checked first (InputError naming it)."""
    if args.compile is True:
        check_cache_dir()
    return resolve_mode(args.compile)


def _source_and_library(functions: list, cache: Path) -> tuple[bytes, str, Path]:
    """(the C source of ``functions`` (CasADi Functions), the compiler, the cached library's path named
    by their hash)."""
    import casadi as ca  # here, not at the top: the commands' parsers import this module

    with tempfile.TemporaryDirectory() as tmp:
        cg = ca.CodeGenerator("gaitopt_nodes.c")
        for f in functions:
            cg.add(f)
        source = Path(cg.generate(tmp + os.sep)).read_bytes()
    cc = compiler()
    key = hashlib.sha256(b"\0".join([source, cc.encode(), " ".join(CFLAGS).encode(),
                                     ca.__version__.encode()])).hexdigest()[:20]
    return source, cc, cache / f"nodes_{key}.so"


def _externals(functions: list, lib: Path) -> list:
    import casadi as ca

    return [ca.external(f.name(), str(lib)) for f in functions]


def compile_functions(functions: list, cache: Path | None = None) -> list:
    """The same Functions, evaluated by one compiled shared library (built once, then cached).

    Raises SolveError (one line) if the compiler is missing or fails, InputError if the cache is not a
    writable directory."""
    source, cc, lib = _source_and_library(functions, check_cache_dir(cache))
    if not lib.exists():
        _build(source, cc, lib)
    return _externals(functions, lib)


def cached_or_background(functions: list, cache: Path | None = None) -> tuple[list, Path | None]:
    """:data:`AUTO`: (the compiled Functions, None) if their library is cached; else (``functions``
    unchanged, the library's path), its build started in the background unless one is running already.
    Where it cannot compile (no compiler, no writable cache: a worker of another machine), (``functions``,
    None): interpreted, never an error."""
    cache = _usable_cache(cache)
    if cache is None:
        return functions, None
    source, cc, lib = _source_and_library(functions, cache)
    if lib.exists():
        return _externals(functions, lib), None
    if lib.with_name(lib.name + ".failed").exists():  # gcc failed on this source before: interpreted
        return functions, None
    start_background_build(source, cc, lib)
    return functions, lib


def start_background_build(source: bytes, cc: str, lib: Path) -> bool:
    """Build ``lib`` from ``source`` in a niced process of its own process group (a Ctrl-C of the command
    does not reach it) that outlives this one: the library appears atomically when done (if gcc fails,
    ``<lib>.failed``). False if another build of it holds the claim ``<lib>.building``."""
    claim = lib.with_name(lib.name + ".building")
    try:
        fd = os.open(claim, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
    except FileExistsError:
        try:
            if time.time() - claim.stat().st_mtime < STALE_BUILD_S:
                return False
            claim.unlink()
            fd = os.open(claim, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except OSError:  # another process took the stale claim first
            return False
    os.close(fd)
    src = lib.with_name(f".{lib.stem}.{os.getpid()}.c")
    out = lib.with_name(f".{lib.stem}.{os.getpid()}.so")
    src.write_bytes(source)
    script = f'{cc} {" ".join(CFLAGS)} "$1" -o "$2" && mv -f "$2" "$3" || touch "$5"; rm -f "$1" "$2" "$4"'
    nice = ["nice", "-n", "19"] if shutil.which("nice") else []
    failed = lib.with_name(lib.name + ".failed")
    subprocess.Popen([*nice, "sh", "-c", script, "sh", str(src), str(out), str(lib), str(claim), str(failed)],
                     stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                     process_group=0)  # not a new session: nice counts only within one (autogroup)
    return True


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
