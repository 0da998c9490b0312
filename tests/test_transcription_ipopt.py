"""gaitopt.transcription.ipopt: the OpenBLAS threads of CasADi's MUMPS."""

import os
import subprocess
import sys
from pathlib import Path

import casadi as ca
import pytest

LIB = Path(ca.__file__).parent / "libcasadi-tp-openblas.so.0"

pytestmark = pytest.mark.skipif(not LIB.is_file(), reason="this CasADi wheel has no libcasadi-tp-openblas.so.0")

#: a fresh interpreter: the threads of CasADi's OpenBLAS before and after an Ipopt solve built by gaitopt,
#: and numpy's own (which must be left alone)
PROBE = f"""
import ctypes
import casadi as ca
from gaitopt.transcription.ipopt import default_blas_threads
lib = ctypes.CDLL({str(LIB)!r})
before = lib.openblas_get_num_threads()
default_blas_threads()
x = ca.MX.sym("x")
ca.nlpsol("s", "ipopt", {{"x": x, "f": (x - 1) ** 2}}, {{"print_time": 0, "ipopt.print_level": 0, "ipopt.sb": "yes"}})(x0=0)
copies = sorted({{l.split()[-1] for l in open("/proc/self/maps") if "libcasadi-tp-openblas" in l}})
print(len(copies), before, lib.openblas_get_num_threads())
"""


def _probe(env_threads: str | None) -> tuple[int, int, int]:
    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")}
    if env_threads is not None:
        env["OPENBLAS_NUM_THREADS"] = env_threads
    out = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, env=env, check=True)
    copies, before, after = out.stdout.split()[-3:]
    return int(copies), int(before), int(after)


@pytest.mark.skipif(not Path("/proc/self/maps").is_file(), reason="needs /proc")
def test_casadi_openblas_gets_one_thread_in_the_copy_mumps_uses():
    """gaitopt sets one thread, and after an Ipopt solve with MUMPS one copy of the library is mapped
    (the one set: loading it by another of its names would have mapped a second)."""
    copies, _, after = _probe(None)
    assert (copies, after) == (1, 1)


@pytest.mark.skipif(not Path("/proc/self/maps").is_file(), reason="needs /proc")
def test_a_thread_count_the_user_set_is_kept():
    assert _probe("2") == (1, 2, 2)
