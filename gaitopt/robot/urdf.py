"""URDF generation from a :class:`~gaitopt.robot.params.RobotParams`.

The model is the paper's single serial chain rooted at the stance toe (Section II-B, Fig. 3)::

    ground -(toe, y)-> st_foot -(twist z, roll x, pitch y)-> st_shank -(knee y)-> st_thigh
      -(hip pitch y, roll x, yaw z)-> trunk -(hip yaw z, roll x, pitch y)-> sw_thigh -(knee y)-> sw_shank
      -(ankle pitch y, roll x, twist z)-> sw_foot

15 revolute joints (q0 passive, q1..q14 motorised). At q = 0 the robot stands straight with both feet
flat, the stance (right) foot's toe at the origin and the swing (left) leg at y = +hip_spacing; every
joint frame is aligned with the world axes. The 3 axes of each ankle and each hip intersect; the links
between them are massless. Operational frames (fixed joints) mark each foot's toe (centre of the foot
tip), heel, sole centre and the four sole corners (``*_sole_fl`` front-left (+y), ``fr``, ``bl``,
``br``) and the trunk centre between the hips.

The swing leg's angle limits follow from the relabeling E: a pitch joint of the swing leg has the
negated, reversed interval of its stance twin; roll and yaw joints keep theirs (see
:mod:`gaitopt.robot.relabel`).
"""

from __future__ import annotations

from gaitopt.robot.params import AXES, LEG_JOINTS, RobotParams

#: Chain order of the 15 joints (index = position in q).
JOINT_NAMES = (
    ("toe",)
    + tuple(f"st_{j}" for j in LEG_JOINTS)
    + tuple(f"sw_{j}" for j in reversed(LEG_JOINTS))
)
#: Sign relating a joint to its mirror twin under the relabeling (reverse the chain and mirror y):
#: pitch axes (y) flip, roll (x) and yaw (z) axes keep their sign.
AXIS_SIGN = {"x": 1.0, "y": -1.0, "z": 1.0}
FOOT_POINTS = ("toe", "heel", "sole", "sole_fl", "sole_fr", "sole_bl", "sole_br")


def _f(x: float) -> str:
    return f"{x:.12g}" if abs(x) > 1e-15 else "0"


def _xyz(v) -> str:
    return " ".join(_f(c) for c in v)


def _inertial(mass, com, ixx, iyy, izz) -> str:
    return (f'    <inertial>\n      <origin xyz="{_xyz(com)}" rpy="0 0 0"/>\n      <mass value="{_f(mass)}"/>\n'
            f'      <inertia ixx="{_f(ixx)}" ixy="0" ixz="0" iyy="{_f(iyy)}" iyz="0" izz="{_f(izz)}"/>\n'
            f'    </inertial>\n')


def foot_points(p: RobotParams) -> dict[str, tuple[float, float, float]]:
    """Sole points of a foot relative to its toe (m), foot frame axes."""
    L, w = p.foot_length, p.foot_width
    return {"toe": (0.0, 0.0, 0.0), "heel": (-L, 0.0, 0.0), "sole": (-L / 2, 0.0, 0.0),
            "sole_fl": (0.0, w / 2, 0.0), "sole_fr": (0.0, -w / 2, 0.0),
            "sole_bl": (-L, w / 2, 0.0), "sole_br": (-L, -w / 2, 0.0)}


def joint_limits(p: RobotParams, name: str) -> tuple[float, float]:
    """Angle limits (rad) of a chain joint, the swing leg's derived from the stance leg's by E."""
    if name == "toe":
        j = p.joints["toe"]
        return j.lower.value, j.upper.value
    side, kind = name[:2], name[3:]
    j = p.joints[kind]
    lo, hi = j.lower.value, j.upper.value
    if side == "sw" and AXIS_SIGN[j.axis] < 0:
        lo, hi = -hi, -lo
    return lo, hi


def _links(p: RobotParams, ankle: tuple) -> dict[str, str]:
    """Link name -> its <inertial> element, for the links with mass (and the massless ground)."""
    L, ha = p.foot_length, p.foot["ankle_height"].value
    ls, lt = p.segments["shank_length"].value, p.segments["thigh_length"].value
    ltr, w = p.segments["trunk_length"].value, p.pelvis["hip_spacing"].value

    def body(kind, length, com_from_origin):
        assert length == p.body_length(kind)
        return _inertial(p.bodies[kind].mass.value, com_from_origin, *p.principal_moments(kind))

    foot_com_toe = (-L / 2, 0.0, ha / 2)
    fs, ft = p.bodies["shank"].com_fraction.value, p.bodies["thigh"].com_fraction.value
    ftr = p.bodies["trunk"].com_fraction.value
    return {
        "ground": "",
        "st_foot": body("foot", L, foot_com_toe),
        "st_shank": body("shank", ls, (0.0, 0.0, fs * ls)),
        "st_thigh": body("thigh", lt, (0.0, 0.0, ft * lt)),
        "trunk": body("trunk", ltr, (0.0, w / 2, ftr * ltr)),
        "sw_thigh": body("thigh", lt, (0.0, 0.0, -(1 - ft) * lt)),
        "sw_shank": body("shank", ls, (0.0, 0.0, -(1 - fs) * ls)),
        "sw_foot": body("foot", L, tuple(c - a for c, a in zip(foot_com_toe, ankle))),
    }


def _chain(p: RobotParams, ankle: tuple) -> list[tuple]:
    """The revolute joints as (joint, parent, child, origin, axis), toe to swing ankle."""
    ls, lt = p.segments["shank_length"].value, p.segments["thigh_length"].value
    w = p.pelvis["hip_spacing"].value
    zero = (0.0, 0.0, 0.0)
    chain = [
        ("toe", "ground", "st_foot", zero, "y"),
        ("st_ankle_twist", "st_foot", "st_ankle_l1", ankle, "z"),
        ("st_ankle_roll", "st_ankle_l1", "st_ankle_l2", zero, "x"),
        ("st_ankle_pitch", "st_ankle_l2", "st_shank", zero, "y"),
        ("st_knee", "st_shank", "st_thigh", (0.0, 0.0, ls), "y"),
        ("st_hip_pitch", "st_thigh", "st_hip_l1", (0.0, 0.0, lt), "y"),
        ("st_hip_roll", "st_hip_l1", "st_hip_l2", zero, "x"),
        ("st_hip_yaw", "st_hip_l2", "trunk", zero, "z"),
        ("sw_hip_yaw", "trunk", "sw_hip_l1", (0.0, w, 0.0), "z"),
        ("sw_hip_roll", "sw_hip_l1", "sw_hip_l2", zero, "x"),
        ("sw_hip_pitch", "sw_hip_l2", "sw_thigh", zero, "y"),
        ("sw_knee", "sw_thigh", "sw_shank", (0.0, 0.0, -lt), "y"),
        ("sw_ankle_pitch", "sw_shank", "sw_ankle_l1", (0.0, 0.0, -ls), "y"),
        ("sw_ankle_roll", "sw_ankle_l1", "sw_ankle_l2", zero, "x"),
        ("sw_ankle_twist", "sw_ankle_l2", "sw_foot", zero, "z"),
    ]
    assert tuple(c[0] for c in chain) == JOINT_NAMES
    return chain


def generate_urdf(p: RobotParams) -> str:
    """The URDF text of the chain (deterministic: the same parameters give the same bytes)."""
    L, ha, a_heel = p.foot_length, p.foot["ankle_height"].value, p.foot["ankle_to_heel"].value
    ankle = (-(L - a_heel), 0.0, ha)  # ankle centre relative to the toe
    links, chain = _links(p, ankle), _chain(p, ankle)
    fixed = []  # (frame, parent link, origin)
    for side, toe in (("st", (0.0, 0.0, 0.0)), ("sw", tuple(-a for a in ankle))):
        for name, pt in foot_points(p).items():
            fixed.append((f"{side}_{name}", f"{side}_foot", tuple(t + c for t, c in zip(toe, pt))))
    fixed.append(("trunk_center", "trunk", (0.0, p.pelvis["hip_spacing"].value / 2, 0.0)))

    out = ['<?xml version="1.0"?>',
           f'<!-- Generated by scripts/generate_urdf.py from {p.path.name}: do not edit by hand. -->',
           f'<robot name="{p.name}">']
    names = list(links) + [c[2] for c in chain if c[2] not in links] + [f[0] for f in fixed]
    for n in dict.fromkeys(names):
        out.append(f'  <link name="{n}">\n{links.get(n, "")}  </link>')
    for name, parent, child, origin, axis in chain:
        kind = name[3:] if name != "toe" else "toe"
        j = p.joints[kind]
        lo, hi = joint_limits(p, name)
        out.append(
            f'  <joint name="{name}" type="revolute">\n    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
            f'    <origin xyz="{_xyz(origin)}" rpy="0 0 0"/>\n    <axis xyz="{_xyz(AXES[axis])}"/>\n'
            f'    <limit lower="{_f(lo)}" upper="{_f(hi)}" velocity="{_f(j.velocity.value)}" '
            f'effort="{_f(j.torque.value)}"/>\n  </joint>')
    for name, parent, origin in fixed:
        out.append(f'  <joint name="{name}_joint" type="fixed">\n    <parent link="{parent}"/>\n'
                   f'    <child link="{name}"/>\n    <origin xyz="{_xyz(origin)}" rpy="0 0 0"/>\n  </joint>')
    out.append("</robot>")
    return "\n".join(out) + "\n"
