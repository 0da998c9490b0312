"""What a user asks for: the gait, its speed and the formulation's options, as one frozen value.

A :class:`GaitSpec` is the whole input of a gait problem besides the robot; a result file stores it,
and ``spec.problem(biped, dyn)`` rebuilds the exact problem it was solved for (the cache of transcribed
NLPs keys on it too). It replaces the options dict of earlier versions::

    spec = GaitSpec("B", speed=1.2, toe_angle_range=(5.0, 45.0))
    problem = spec.problem(biped, dyn)
    spec.label                       # "B"; "B-impactless" with impactless=True

Units: speed m/s, clearance m, leg gap m, step width m, toe angles deg, the impulse share I_z / (m g T) (-).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace

from gaitopt.errors import InputError

GAIT_NAMES = ("A", "B")
#: deg, the paper's bounds on gait B's final toe angle (Section IV-A)
DEFAULT_TOE_ANGLE_RANGE = (5.0, 45.0)
#: bounds of a walking speed (m/s). Walking (a foot always on the ground) is bounded by the Froude
#: number v^2 / (g l) < 1 of the stance leg, a pendulum of length l that gravity must hold on the
#: ground: 2.4 m/s for the Hydroid's 0.6 m leg (the paper's fastest point), 3 m/s for an adult's 0.9 m;
#: race walkers reach 4.4 m/s. 5 m/s is above all of them. (Unbounded, 1e20 m/s asked the first guess
#: for a 3.9e9 m step, 581 GiB.) Below 1 cm/s a step within the phases' duration bounds (at most
#: 2.5 s) is shorter than 2.5 cm: standing, not walking.
MIN_SPEED, MAX_SPEED = 0.01, 5.0


@dataclass(frozen=True)
class GaitSpec:
    """One gait problem's definition.

    gait: "A" (flat foot, impact) or "B" (flat foot, then toe rotation, impact); speed (m/s, > 0);
    impactless: the swing foot lands at rest (no impulse); clearance: swing-foot height at mid-step (m);
    trunk_roll_zero: the trunk's roll zero at the double support (the paper's choice);
    max_step_width: bound on the landing toe's lateral distance (m), or None; toe_angle_range: gait B's
    final toe angle bounds (deg; None: the paper's 5..45 for gait B; gait A has none); max_impulse_share:
    optional bound I_z <= share m g T on the landing's vertical impulse, or None; max_trunk_tilt: bound on
    the trunk's tilt from the vertical throughout the step (deg), or None; torque_rate: time constant t_c
    (s) of a penalty t_c^2 (1/d) int ||dGamma/dt||^2 dt on the torques' rate (at the points) added to the NLP's
    cost (:func:`~gaitopt.problem.library.torque_rate`), or None. It smooths the torques; the reported
    cost J stays the paper's. torque_rate_between: that penalty also through each interval's quarter points
    (dt; the verification's 4x grid), not only the points. leg_gap: the least lateral distance of the swing ankle and knee from the
    stance ones in the trunk's frame (m, :func:`~gaitopt.problem.library.leg_gap`); None: the robot's
    foot width.
    """

    gait: str = "A"
    speed: float = 1.0
    impactless: bool = False
    clearance: float = 0.02
    trunk_roll_zero: bool = False
    max_step_width: float | None = None
    toe_angle_range: tuple[float, float] | None = None
    max_impulse_share: float | None = None
    max_trunk_tilt: float | None = None
    torque_rate: float | None = None
    leg_gap: float | None = None
    torque_rate_between: bool = False

    def __post_init__(self):
        if self.gait not in GAIT_NAMES:
            raise InputError(f"unknown gait {self.gait!r} (available: {', '.join(GAIT_NAMES)})")
        object.__setattr__(self, "speed", check_speed(self.speed))
        object.__setattr__(self, "impactless", _flag(self.impactless, "impactless"))
        object.__setattr__(self, "trunk_roll_zero", _flag(self.trunk_roll_zero, "trunk_roll_zero"))
        c = finite_number(self.clearance, "clearance")
        if c < 0 or c > 0.5:
            raise InputError(f"clearance must be 0 to 0.5 m, got {self.clearance!r}")
        object.__setattr__(self, "clearance", c)
        if self.max_step_width is not None:
            w = finite_number(self.max_step_width, "max_step_width")
            if not 0 < w <= 2.0:
                raise InputError(f"max step width must be > 0 and at most 2 m, got {self.max_step_width!r}")
            object.__setattr__(self, "max_step_width", w)
        if self.max_impulse_share is not None:
            s = finite_number(self.max_impulse_share, "max_impulse_share")
            if not 0 <= s <= 1:
                raise InputError(f"max impulse share must be 0 to 1, got {self.max_impulse_share!r}")
            object.__setattr__(self, "max_impulse_share", s)
        if self.max_trunk_tilt is not None:
            t = finite_number(self.max_trunk_tilt, "max_trunk_tilt")
            if not 0 < t < 90:
                raise InputError(f"max trunk tilt must be > 0 and < 90 deg, got {self.max_trunk_tilt!r}")
            object.__setattr__(self, "max_trunk_tilt", t)
        if self.torque_rate is not None:
            r = finite_number(self.torque_rate, "torque_rate")
            if not 0 < r <= 1:
                raise InputError(f"torque rate time constant must be > 0 and at most 1 s, got {self.torque_rate!r}")
            object.__setattr__(self, "torque_rate", r)
        object.__setattr__(self, "torque_rate_between", _flag(self.torque_rate_between, "torque_rate_between"))
        if self.torque_rate_between and self.torque_rate is None:
            raise InputError("torque_rate_between needs a torque rate time constant (torque_rate)")
        if self.leg_gap is not None:
            g = finite_number(self.leg_gap, "leg_gap")
            if not -0.5 <= g <= 0.5:
                raise InputError(f"leg gap must be -0.5 to 0.5 m, got {self.leg_gap!r}")
            object.__setattr__(self, "leg_gap", g)
        rng = self.toe_angle_range
        if self.gait == "A" and rng is not None:
            raise InputError("a final toe angle range applies only to a gait with a toe phase (gait A has none)")
        if self.gait == "B":
            object.__setattr__(self, "toe_angle_range", check_toe_range(DEFAULT_TOE_ANGLE_RANGE if rng is None else rng))

    @property
    def label(self) -> str:
        """The gait's name in file names and sweeps: "A", "B" or "B-impactless"."""
        return f"{self.gait}-impactless" if self.impactless else self.gait

    def replace(self, **changes) -> "GaitSpec":
        """A copy with ``changes`` (validated again)."""
        return replace(self, **changes)

    def structure(self) -> tuple:
        """Everything but the speed (the transcribed NLP's parameter): equal for the points of a sweep."""
        d = asdict(self)
        d.pop("speed")
        return tuple(sorted(d.items()))

    def to_dict(self) -> dict:
        """JSON-ready (the result file's ``spec``)."""
        d = asdict(self)
        if d["toe_angle_range"] is not None:
            d["toe_angle_range"] = list(d["toe_angle_range"])
        return d

    @classmethod
    def from_dict(cls, d, where: str = "spec") -> "GaitSpec":
        """From :meth:`to_dict`'s form; InputError naming the key for anything else."""
        if not isinstance(d, dict):
            raise InputError(f"{where} must be an object, got {type(d).__name__}")
        known = {f for f in cls.__dataclass_fields__}
        extra = sorted(set(d) - known)
        if extra:
            raise InputError(f"{where}: unknown key(s) {', '.join(map(str, extra))}")
        kw = dict(d)
        if kw.get("toe_angle_range") is not None:
            r = kw["toe_angle_range"]
            if not isinstance(r, (list, tuple)) or len(r) != 2:
                raise InputError(f"{where}.toe_angle_range must be [lo, hi] in deg, got {r!r}")
            kw["toe_angle_range"] = tuple(r)
        try:
            return cls(**kw)
        except InputError as e:
            raise InputError(f"{where}: {e}") from None

    def problem(self, biped=None, dyn=None):
        """The :class:`~gaitopt.problem.gait.GaitProblem` of this spec on ``biped`` (default: the
        default robot) with its dynamics ``dyn`` (default: built)."""
        from gaitopt.problem.gait import problem_of

        return problem_of(self, biped, dyn)


def check_speed(speed) -> float:
    """``speed`` as a float in [MIN_SPEED, MAX_SPEED] m/s; InputError otherwise."""
    if isinstance(speed, bool):
        raise InputError(f"speed must be a number, got {speed!r}")
    try:
        v = float(speed)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"speed must be a number, got {speed!r}") from None
    if not math.isfinite(v) or not MIN_SPEED <= v <= MAX_SPEED:
        raise InputError(f"speed must be {MIN_SPEED} to {MAX_SPEED} m/s (walking speeds), got {speed!r}")
    return v


def check_toe_range(rng) -> tuple[float, float]:
    """(lo, hi) in deg with 0 <= lo <= hi < 90; InputError otherwise."""
    try:
        lo, hi = (float(x) for x in rng)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"toe angle range must be two numbers (deg), got {rng!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 <= lo <= hi < 90.0):
        raise InputError(f"toe angle range must satisfy 0 <= lo <= hi < 90 deg, got {rng!r}")
    return lo, hi


def finite_number(x, name: str) -> float:
    """``x`` as a finite float (a bool is not a number), else an InputError naming ``name``."""
    if isinstance(x, bool):
        raise InputError(f"{name} must be a number, got {x!r}")
    try:
        v = float(x)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"{name} must be a number, got {x!r}") from None
    if not math.isfinite(v):
        raise InputError(f"{name} must be finite, got {x!r}")
    return v


def _flag(x, name: str) -> bool:
    if not isinstance(x, bool):
        raise InputError(f"{name} must be true or false, got {x!r}")
    return x


__all__ = ["GaitSpec", "GAIT_NAMES", "DEFAULT_TOE_ANGLE_RANGE", "MIN_SPEED", "MAX_SPEED", "check_speed", "finite_number",
           "check_toe_range"]
