"""Identify the lost Table I: robot parameters, within documented plausible ranges, whose gait A optimum
meets the paper's targets (:mod:`gaitopt.analysis.targets`).

:data:`RANGES` is the search space, each range with its source; :func:`latin_hypercube` samples it;
:func:`candidate_starts` solves one candidate robot from several starts (local minima are real), each
start a solve of the library's pipeline; :func:`best_start` keeps its optimum by the library's one rule
(:func:`~gaitopt.solve.outcome.select_best`). ``scripts/calibrate.py`` is the command that runs it.
"""

from __future__ import annotations

import textwrap
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from gaitopt.analysis.parameters import fixed_step
from gaitopt.analysis.targets import GaitFeatures
from gaitopt.errors import GaitoptError
from gaitopt.problem.spec import GaitSpec
from gaitopt.solve.outcome import select_best
from gaitopt.solve.pipeline import Schedule, solve_gait

if TYPE_CHECKING:
    from gaitopt.solve.outcome import Outcome

#: (parameter entry, low, high, source of the range). Symmetric ranges set lower = -r, upper = +r.
RANGES = [
    ("bodies.foot.mass", 0.59, 1.5, "Winter 0.0145 M = 0.59 kg (human) up to the reconstruction notes' "
                                    "robot-like 1.0 kg plus a 6-axis force sensor and sole plate"),
    ("bodies.shank.mass", 1.9, 3.5, "Winter 0.0465 M = 1.9 kg (human) up to robot shanks carrying the "
                                    "ankle actuators (reconstruction notes: 2.5 kg)"),
    ("bodies.thigh.mass", 4.0, 6.0, "Winter 0.100 M = 4.1 kg (human) up to robot thighs carrying the knee "
                                    "actuator (reconstruction notes: 4.5 kg)"),
    ("bodies.shank.com_fraction", 0.45, 0.70, "Winter 0.567 from the ankle; robots with the ankle "
                                              "actuators near the knee put it higher"),
    ("bodies.trunk.com_fraction", 0.15, 0.65, "Winter HAT 0.626; the paper: 'only its locomotor system is "
                                              "realized', a pelvis-like trunk has its CoM near the hips"),
    ("segments.shank_length", 0.28, 0.40, "Drillis-Contini 0.246 H for H = 1.15-1.60 m"),
    ("segments.thigh_length", 0.28, 0.40, "Drillis-Contini 0.245 H for H = 1.15-1.60 m"),
    ("pelvis.hip_spacing", 0.10, 0.22, "Drillis-Contini bitrochanteric 0.191 H (H 1.15-1.6 m) less the "
                                       "joint offsets; humanoid pelvises 0.10-0.20 m"),
    ("foot.length", 0.16, 0.24, "Drillis-Contini 0.152 H for H 1.05-1.6 m; robot soles 0.2-0.24 m"),
    ("joints.hip_yaw.range", 0.03, 0.20, "twist at landing 6.5 deg (paper) = 0.11 rad over 4 yaw joints; "
                                         "the file's +-0.10 rad"),
    ("joints.knee.velocity", 2.5, 8.0, "assumed class range for humanoid knee actuators, 2.5-8 rad/s (human "
                                       "knee speeds in walking reach about 7 rad/s); the sensitivity "
                                       "analysis found it the one parameter that moves T"),
    ("joints.hip_pitch.velocity", 2.5, 8.0, "same class range as the knee"),
    ("joints.knee.upper", -0.35, 0.0, "the knee's extension stop, 0 (straight) to 20 deg of flexion: the "
                                      "paper's stance knee carries one of the largest torques (Section V-B), "
                                      "which a straight stance knee does not (its torque is near zero), and "
                                      "position-controlled humanoids keep the knee off its straight-leg "
                                      "singularity"),
]
SYMMETRIC = {"joints.hip_yaw.range": ("joints.hip_yaw.lower", "joints.hip_yaw.upper")}
#: parameter-file entry -> the source of its range (a symmetric range's two entries share it)
RANGE_SOURCE = {e: src for k, _, _, src in RANGES for e in SYMMETRIC.get(k, (k,))}


def changes_of(sample: dict[str, float]) -> dict[str, float]:
    """Parameter-file changes of a sample of :data:`RANGES` (a symmetric range sets both limits)."""
    out = {}
    for k, v in sample.items():
        if k in SYMMETRIC:
            lo, hi = SYMMETRIC[k]
            out[lo], out[hi] = -v, v
        else:
            out[k] = v
    return out


def latin_hypercube(n: int, rng: np.random.Generator) -> np.ndarray:
    """n points in [0, 1]^d (d = len(RANGES)), one per stratum of each coordinate."""
    d = len(RANGES)
    return (rng.permuted(np.tile(np.arange(n), (d, 1)), axis=1).T + rng.uniform(size=(n, d))) / n


def samples_of(U: np.ndarray) -> list[dict[str, float]]:
    """The Latin hypercube's points mapped onto :data:`RANGES`."""
    return [{k: lo + u * (hi - lo) for (k, lo, hi, _), u in zip(RANGES, row)} for row in U]


def problem_of(biped, speed: float, max_impulse_share: float | None = None):
    """Gait A at ``speed`` on ``biped``, optionally with I_z <= share m g T (the paper's mean vertical force,
    400.5 N against m g = 399.8 N, leaves the impact almost no share of the weight's momentum)."""
    return GaitSpec("A", speed, max_impulse_share=max_impulse_share).problem(biped)


@dataclass
class StartResult:
    """One start of a candidate: its name, features (None if it raised), outcome, wall time (s)."""

    name: str
    features: GaitFeatures | None
    outcome: "Outcome | None"
    seconds: float
    error: str = ""

    @property
    def status(self) -> str:
        return self.outcome.status.value if self.outcome is not None else "error"

    @property
    def cost(self) -> float:
        return self.outcome.cost if self.outcome is not None else float("nan")

    @property
    def max_violation(self) -> float:
        return self.outcome.max_violation if self.outcome is not None else float("inf")


def candidate_starts(biped, speed: float, nodes: int, refs: dict, best=None, cold: bool = False,
                     max_impulse_share: float | None = None) -> tuple[list[StartResult], GaitFeatures | None]:
    """Every start of one candidate robot and the features of its fixed-step optimum. Starts: ``base``
    (warm from the base robot's free optimum ``refs["free"]``), ``paper-step`` (the candidate's own
    optimum with the step fixed at the paper's, warm from ``refs["step"]``, then released), ``best``
    (warm from the best optimum so far), and with ``cold`` the default pipeline from the first guess."""
    schedule = Schedule(nodes=nodes)
    starts: list[StartResult] = []

    def run(name, fn):
        t0 = time.perf_counter()
        try:
            o = fn()
            starts.append(StartResult(name, GaitFeatures.of(o), o, time.perf_counter() - t0))
        except (GaitoptError, RuntimeError) as e:
            starts.append(StartResult(name, None, None, time.perf_counter() - t0, " ".join(str(e).split())[:100]))

    def make():
        return problem_of(biped, speed, max_impulse_share)

    run("base", lambda: solve_gait(make(), schedule, guess=refs["free"]))
    forced = []

    def paper_step():
        o = solve_gait(fixed_step(make()), schedule, guess=refs["step"])
        forced.append(o)
        return solve_gait(make(), schedule, guess=o)

    run("paper-step", paper_step)
    if best is not None:
        run("best", lambda: solve_gait(make(), schedule, guess=best))
    if cold:
        run("cold", lambda: solve_gait(make(), schedule))
    return starts, (GaitFeatures.of(forced[0]) if forced else None)


def best_start(starts: list[StartResult]) -> StartResult | None:
    """The candidate's optimum: its cheapest verified start (:func:`select_best`), or None if none verified."""
    ok = [s for s in starts if s.status == "optimal"]
    return select_best(ok) if ok else None


def header(base, what: str, argv: list[str], script: str = "scripts/calibrate.py", issue: str = "issue 7") -> str:
    """A written parameter file's description: what it is, and the command (``script`` with ``argv``) that wrote
    it; ``issue``: the issue the calibration answers."""
    args, skip = [], False
    for x in argv:  # the command without its --csv / --md outputs (not part of the calibration)
        if skip or x in ("--csv", "--md"):
            skip = not skip
            continue
        args.append(x)
    cmd = textwrap.wrap(f"python {script} " + " ".join(args), 100, break_on_hyphens=False,
                        subsequent_indent="    ")
    intro = textwrap.wrap(
        "Hydroid (LISV) biped, calibrated reconstruction of the paper's lost Table I (Tlalolini, Chevallereau "
        f"& Aoustin, 2011): the robot of {base} with the values whose source says \"calibrated: ...\" changed "
        f"so that its optima walk like the paper's ({issue}; README \"Fidelity\"). {what}.", 100)
    return "\n".join([*[f"# {line}" for line in intro], "#",
                      f"# Written by {script}, never edited by hand; the command:",
                      *[f"#   {line}" for line in cmd], "#",
                      "# Its URDF is generated from it (python scripts/generate_urdf.py PATH); loading refuses a URDF that",
                      "# is not its fresh generation."])


__all__ = ["RANGES", "SYMMETRIC", "RANGE_SOURCE", "changes_of", "latin_hypercube", "samples_of", "problem_of",
           "candidate_starts", "best_start", "header", "StartResult"]
