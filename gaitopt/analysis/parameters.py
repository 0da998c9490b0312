"""The unknown parameters of the Hydroid reconstruction, and the paper's step as a constraint.

:data:`PARAMETERS` lists every parameter of the parameter file that the paper does not give (issue 7):
the segments' masses (the trunk compensates them, so the total stays the paper's 40.75 kg), centres of
mass, radii of gyration and lengths, the foot's and the pelvis' dimensions, the joint ranges, speed
and torque limits. Not in it, because the paper gives them: the total mass, mu, the stance ankle's
torque limits and the toe's range. :func:`fixed_step` holds the step at a length (the paper's 0.39 m
at 1 m/s, :data:`~gaitopt.analysis.targets.PAPER_A`), a start from which the free problem is released.
"""

from __future__ import annotations

from gaitopt.analysis.sensitivity import Parameter
from gaitopt.analysis.targets import PAPER_A

P = Parameter.of
LEG_JOINTS = ("ankle_twist", "ankle_roll", "ankle_pitch", "knee", "hip_pitch", "hip_roll", "hip_yaw")

PARAMETERS: tuple[Parameter, ...] = tuple(
    [P(f"bodies.{b}.mass", "kg") for b in ("foot", "shank", "thigh")]
    + [P(f"bodies.{b}.com_fraction") for b in ("shank", "thigh", "trunk")]
    + [P(f"bodies.{b}.gyration_transverse") for b in ("foot", "shank", "thigh", "trunk")]
    + [P(f"bodies.{b}.gyration_longitudinal") for b in ("foot", "shank", "thigh", "trunk")]
    + [P(f"segments.{s}_length", "m") for s in ("shank", "thigh", "trunk")]
    + [P(f"foot.{k}", "m") for k in ("length", "width", "ankle_height", "ankle_to_heel")]
    + [P("pelvis.hip_spacing", "m")]
    + [Parameter.symmetric_range(j) for j in ("hip_roll", "hip_yaw", "ankle_twist", "ankle_roll")]
    + [P("joints.knee.lower", "rad"), P("joints.knee.upper", "rad"), P("joints.hip_pitch.lower", "rad"),
       P("joints.hip_pitch.upper", "rad"), P("joints.ankle_pitch.lower", "rad"), P("joints.ankle_pitch.upper", "rad")]
    + [P(f"joints.{j}.velocity", "rad/s") for j in LEG_JOINTS]
    + [P(f"joints.{j}.torque", "N.m") for j in ("knee", "hip_pitch", "hip_roll", "hip_yaw")]
)
#: every motorised joint's speed limit at once (a scan of the actuator class)
ALL_VELOCITY = Parameter("joints.all.velocity", "rad/s", tuple((f"joints.{j}.velocity", 1.0) for j in LEG_JOINTS))


def parameter(name: str) -> Parameter:
    """The parameter of :data:`PARAMETERS` (or ALL_VELOCITY) named ``name``; KeyError otherwise."""
    by_name = {p.name: p for p in PARAMETERS + (ALL_VELOCITY,)}
    if name not in by_name:
        raise KeyError(name)
    return by_name[name]


def fixed_step(problem, step: float = PAPER_A["step"]):
    """``problem`` with its landing toe's x fixed at ``step`` m (an event constraint ``paper_step``): the
    start of the long-step local minimum, from which the free problem is then solved. Returns it."""
    problem.add_event_constraint("paper_step", lambda e: e.position("sw_toe")[0], lb=step, ub=step, scale=0.01,
                                 doc=f"step length fixed at {step} m (a start, then released)")
    return problem


__all__ = ["PARAMETERS", "ALL_VELOCITY", "parameter", "fixed_step"]
