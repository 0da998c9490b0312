"""Running Ipopt on a transcribed NLP: the solver's options, its result, its timers, and a relay of
its iterations.

:func:`solve` runs one :class:`~gaitopt.transcription.nlp.Transcribed` from its layout's initial guess
(or a given point and multipliers) and returns an :class:`NLPResult`: the blocks by name, the
multipliers, Ipopt's status, counters and timers. An :class:`IterationRelay` is the solver's
iteration callback, built once with the NLP; a solve points it at a function of (iteration, objective,
violation) for the live progress line, or at nothing.
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Callable

import casadi as ca
import numpy as np

from gaitopt.transcription.blocks import IMPULSE, V_PLUS

if TYPE_CHECKING:
    from gaitopt.transcription.nlp import Transcribed

#: The threads of the OpenBLAS that CasADi's MUMPS links (the wheel's libcasadi-tp-openblas): one, unless
#: ``OPENBLAS_NUM_THREADS`` is set. Its idle threads wait for work by spinning (system time). Gait B's
#: toe stage from the committed gait A (calibrated robot, 1 m/s, (flat 10, toe 10) graded), in one
#: process on 2 cores: 24.3 s of wall and 30.2 s of CPU (18.3 s system) for 185 iterations with
#: OpenBLAS's default of a thread per core, 24.2 s and 22.5 s of CPU (1.7 s system) for 183 with one.
#: With its two branches in two processes (``gaitopt solve --gait B --guess results/gait_A_1.00.json``),
#: the spinning threads take the other branch's core: 152 ms per iteration against 133 in the long
#: stage (README "Speed").
BLAS_THREADS = 1


@functools.cache
def default_blas_threads() -> int | None:
    """Give CasADi's OpenBLAS :data:`BLAS_THREADS` threads, unless ``OPENBLAS_NUM_THREADS`` is set or the
    library is not found (another platform's wheel); returns the threads set, or None. The library is
    loaded by the file name MUMPS links, so that this is the copy CasADi uses (pip installs the
    library's other names as copies); numpy's own OpenBLAS is left alone."""
    import ctypes
    import os
    from pathlib import Path

    if os.environ.get("OPENBLAS_NUM_THREADS"):
        return None
    lib = Path(ca.__file__).parent / "libcasadi-tp-openblas.so.0"
    if not lib.is_file():
        return None
    try:
        ctypes.CDLL(str(lib)).openblas_set_num_threads(BLAS_THREADS)
    except (OSError, AttributeError):
        return None
    return BLAS_THREADS


#: Ipopt's "acceptable" stop: 10 consecutive iterates with the scaled KKT error below 1e-4, the
#: constraints satisfied to 1e-8 (scaled) and the objective changing by less than 1e-5 (relative) per
#: iteration. Gait B at N = 20 otherwise crept along a flat valley for hundreds of iterations of
#: tiny full steps (cost 459.61 -> 459.58 in iterations 540-550, dual infeasibility 8e-6 throughout).
#: The return status says which stop it was; the verification checks feasibility independently.
ACCEPTABLE = {"ipopt.acceptable_tol": 1e-4, "ipopt.acceptable_iter": 10, "ipopt.acceptable_constr_viol_tol": 1e-8,
              "ipopt.acceptable_obj_change_tol": 1e-5}


@dataclass
class NLPResult:
    values: dict
    x: np.ndarray
    lam_g: np.ndarray
    cost: float
    cost_terms: dict
    success: bool
    status: str
    iterations: int
    wall_time: float
    max_scaled_violation: float = field(default=np.nan)
    lam_x: np.ndarray | None = field(default=None, repr=False)  #: bound multipliers (scaled x)
    #: Ipopt's counters and timers as CasADi reports them: n_call_<callback>, t_wall_<...>, t_proc_<...>
    #: (s; callbacks nlp_f, nlp_g, nlp_grad_f, nlp_jac_g, nlp_hess_l)
    ipopt_stats: dict = field(default_factory=dict, repr=False)
    #: the largest slack of an elastic term (scaled units; 0 when every elastic row holds exactly)
    elastic_slack: float = 0.0

    @property
    def V_plus(self) -> np.ndarray:
        """Post-impact floating-base velocity (nq + 5,), m/s and rad/s."""
        return np.asarray(self.values[V_PLUS], dtype=float).ravel()

    @property
    def impulse(self) -> np.ndarray:
        """Impulse on the landing foot (6,), N.s and N.m.s, world axes, about its toe."""
        return np.asarray(self.values[IMPULSE], dtype=float).ravel()

    @property
    def timing(self) -> dict:
        """Wall times (s): "total", per callback "f", "g", "grad_f", "jac_g", "hess_l" (function and
        derivative evaluations), and "ipopt", the rest (Ipopt's own work, MUMPS included)."""
        return ipopt_timing(self.ipopt_stats)


class IterationRelay(ca.Callback):
    """Ipopt's iteration callback (CasADi ``iteration_callback``), forwarding (iteration, scaled
    objective, largest scaled constraint violation) to the function a solve set, if any. Built with
    the solver (CasADi needs it at construction); costs one Python call per iteration."""

    def __init__(self, name: str, nx: int, ng: int):
        ca.Callback.__init__(self)
        self.nx, self.ng = int(nx), int(ng)
        self.target = None
        self.lbg = self.ubg = None
        self.iteration = 0
        self.construct(name, {})

    def start(self, target, lbg, ubg) -> None:
        self.target, self.lbg, self.ubg, self.iteration = target, np.asarray(lbg), np.asarray(ubg), 0

    def stop(self) -> None:
        self.target = None

    def get_n_in(self):
        return ca.nlpsol_n_out()

    def get_n_out(self):
        return 1

    def get_name_in(self, i):
        return ca.nlpsol_out(i)

    def get_name_out(self, i):
        return "ret"

    def get_sparsity_in(self, i):
        n = ca.nlpsol_out(i)
        if n == "f":
            return ca.Sparsity.scalar()
        if n in ("x", "lam_x"):
            return ca.Sparsity.dense(self.nx)
        if n in ("g", "lam_g"):
            return ca.Sparsity.dense(self.ng)
        return ca.Sparsity(0, 0)

    def eval(self, arg):
        if self.target is not None:
            g = np.array(arg[ca.nlpsol_out().index("g")]).ravel()
            viol = 0.0
            if g.size:
                viol = float(max(np.max(self.lbg - g, initial=0.0), np.max(g - self.ubg, initial=0.0)))
            f = float(arg[ca.nlpsol_out().index("f")])
            self.target(self.iteration, f, viol)
        self.iteration += 1
        return [0]


def solve(tp: "Transcribed", x0: np.ndarray | None = None, lam_g0=None, lam_x0=None,
          live: Callable[[int, float, float], None] | None = None) -> NLPResult:
    """Run Ipopt from ``x0`` (scaled; default: the layout's initial guess) at the speed ``tp.speed``,
    with the multipliers ``lam_g0``, ``lam_x0`` if given (they are used only if the solver was built
    with ``ipopt.warm_start_init_point`` = "yes"). ``live``: called at every iteration with (iteration,
    scaled objective, largest scaled constraint violation)."""
    lbx, ubx = tp.layout.bounds()
    x0 = tp.layout.initial() if x0 is None else x0
    args = dict(x0=np.clip(x0, lbx, ubx), p=tp.p, lbx=lbx, ubx=ubx, lbg=tp.lbg, ubg=tp.ubg)
    if lam_g0 is not None:
        args["lam_g0"] = lam_g0
    if lam_x0 is not None:
        args["lam_x0"] = lam_x0
    relay = tp.relay
    if relay is not None:
        relay.start(live, tp.lbg, tp.ubg)
    t0 = time.perf_counter()
    try:
        sol = tp.solver(**args)
    finally:
        if relay is not None:
            relay.stop()
    wall = time.perf_counter() - t0
    st = tp.solver.stats()
    xs = np.array(sol["x"]).ravel()
    terms = np.array(tp.cost_terms_p(xs, tp.p)).ravel()
    gv = np.array(tp.g_p(xs, tp.p)).ravel()
    viol = max(np.max(np.maximum(tp.lbg - gv, 0), initial=0), np.max(np.maximum(gv - tp.ubg, 0), initial=0))
    values = tp.layout.unpack(xs)
    slack = max([float(np.max(v)) for k, v in values.items() if k.startswith("elastic.")], default=0.0)
    return NLPResult(values, xs, np.array(sol["lam_g"]).ravel(), float(terms.sum()),
                     dict(zip(tp.problem.cost_names(), terms.tolist())), bool(st["success"]),
                     str(st["return_status"]), int(st["iter_count"]), wall, float(viol),
                     np.array(sol["lam_x"]).ravel(),
                     {k: v for k, v in st.items() if k.startswith(("n_call_", "t_wall_", "t_proc_"))}, slack)


CALLBACKS = ("f", "g", "grad_f", "jac_g", "hess_l")


def ipopt_timing(stats: dict, clock: str = "wall") -> dict:
    """Times (s) from a CasADi Ipopt solver's ``stats()`` (``record_time``), ``clock`` "wall" or "proc"
    (CPU): the total, each callback's (``t_<clock>_nlp_<name>``), and "ipopt", the rest (Ipopt's own
    work, MUMPS included)."""
    out = {"total": float(stats.get(f"t_{clock}_total", math.nan))}
    for name in CALLBACKS:
        out[name] = float(stats.get(f"t_{clock}_nlp_{name}", 0.0))
    out["ipopt"] = out["total"] - sum(out[n] for n in CALLBACKS)
    return out


__all__ = ["NLPResult", "solve", "ipopt_timing", "ACCEPTABLE", "IterationRelay"]
