"""A small synthetic humanoid URDF and its description, for tests that must not need example-robot-data.

It has what the real robots have and more, so that the re-rooting is exercised beyond them: legs of
hip yaw (an unaligned axis), roll, pitch, knee, ankle pitch and roll, with tilted joint frames (rpy)
that cancel along the leg, full (non-diagonal) inertias, a massive sensor on a fixed joint, a locked
toe joint inside each foot, right-leg axes written as the mirror images M a of the left's (the hip
and ankle pitch axes as -y, mirror sign sigma = -1) except the knee's (+y, sigma = +1), a collision box under each foot, a trunk with a locked waist, locked arms and a locked
continuous head joint (so the trunk is not symmetric), and one leg limit the URDF lacks (velocity 0),
supplied by the description. The right leg is the exact mirror image of the left.
"""

from __future__ import annotations

from pathlib import Path

MIRROR = (1.0, -1.0, 1.0)


def _v(xs) -> str:
    return " ".join(f"{x:.12g}" for x in xs)


def _inertial(m, com, I) -> str:
    ixx, iyy, izz, ixy, ixz, iyz = I
    return (f'<inertial><origin xyz="{_v(com)}" rpy="0 0 0"/><mass value="{m}"/>'
            f'<inertia ixx="{ixx}" ixy="{ixy}" ixz="{ixz}" iyy="{iyy}" iyz="{iyz}" izz="{izz}"/></inertial>')


def _mirror_inertia(I):
    ixx, iyy, izz, ixy, ixz, iyz = I
    return ixx, iyy, izz, -ixy, ixz, -iyz


#: (role, parent suffix, child link, origin xyz, rpy, axis, lower, upper, mass, com, inertia) of the left leg
LEG = [
    ("hip_yaw", "pelvis", "hip1", (0.01, 0.08, -0.05), (0.1, 0, 0), (0, 0.28, 0.96), -0.6, 0.9,
     0.8, (0.01, 0.01, -0.02), (0.002, 0.003, 0.0025, 1e-4, -2e-4, 3e-4)),
    ("hip_roll", "hip1", "hip2", (0.02, 0.015, -0.04), (0, -0.17, 0), (1, 0, 0), -0.4, 1.2,
     1.1, (0.0, 0.02, -0.03), (0.003, 0.002, 0.004, -1e-4, 2e-4, 1e-4)),
    ("hip_pitch", "hip2", "thigh", (0.0, 0.0, -0.03), (0, 0, 0), (0, 1, 0), -2.0, 1.5,
     3.2, (0.02, 0.01, -0.15), (0.04, 0.045, 0.01, 2e-3, -1e-3, 4e-3)),
    ("knee", "thigh", "shank", (-0.03, 0.004, -0.32), (0, 0.17, 0), (0, 1, 0), -0.05, 2.4,
     2.1, (0.01, -0.005, -0.14), (0.03, 0.031, 0.006, -1e-3, 5e-4, -2e-3)),
    ("ankle_pitch", "shank", "ankle", (0.0, 0.0, -0.30), (-0.1, 0, 0), (0, 1, 0), -0.9, 0.6,
     0.3, (0.0, 0.0, 0.0), (2e-4, 2e-4, 2e-4, 0, 1e-5, 0)),
    ("ankle_roll", "ankle", "foot", (0.0, 0.0, -0.02), (0, 0, 0), (1, 0, 0), -0.3, 0.3,
     0.9, (0.03, 0.004, -0.04), (5e-4, 2e-3, 2.2e-3, 1e-5, 3e-4, -2e-5)),
]
#: the foot's collision box (size, origin) in the foot frame: sole x [-0.07, 0.13], y [-0.05, 0.05], z -0.07
BOX = ((0.2, 0.1, 0.02), (0.03, 0.0, -0.06))


def urdf_text() -> str:
    """The toy's URDF (both legs, pelvis root, upper body)."""
    out = ['<?xml version="1.0"?>', '<robot name="toy">',
           '<link name="pelvis">' + _inertial(6.0, (0.0, 0.0, 0.05), (0.05, 0.04, 0.06, 0, 1e-3, 0)) + '</link>']
    for side, s in (("left", 1.0), ("right", -1.0)):
        for role, parent, child, xyz, rpy, axis, lo, hi, m, com, I in LEG:
            if side == "right":
                xyz, com, I = (xyz[0], -xyz[1], xyz[2]), (com[0], -com[1], com[2]), _mirror_inertia(I)
                rpy = (-rpy[0], rpy[1], -rpy[2])
                axis = (axis[0], -axis[1], axis[2])  # M a (sigma -1): pitch axes written as -y
                if role == "knee":  # -M a = +y (sigma +1, as a real robot's pitch axes)
                    axis = (0, 1, 0)
                else:  # sigma -1: the mirrored range is the negated one
                    lo, hi = -hi, -lo
            p = "pelvis" if parent == "pelvis" else f"{side}_{parent}"
            vel = 0 if role == "ankle_roll" else 7.5
            out.append(f'<link name="{side}_{child}">{_inertial(m, com, I)}'
                       + (f'<collision><origin xyz="{_v((BOX[1][0], 0, BOX[1][2]))}" rpy="0 0 0"/>'
                          f'<geometry><box size="{_v(BOX[0])}"/></geometry></collision>' if child == "foot" else "")
                       + '</link>')
            out.append(f'<joint name="{side}_{role}" type="revolute"><parent link="{p}"/><child link="{side}_{child}"/>'
                       f'<origin xyz="{_v(xyz)}" rpy="{_v(rpy)}"/><axis xyz="{_v(axis)}"/>'
                       f'<limit lower="{lo}" upper="{hi}" effort="{40 + 10 * len(role)}" velocity="{vel}"/></joint>')
        out.append(f'<link name="{side}_shank_sensor">{_inertial(0.15, (0, 0, 0), (1e-4, 1e-4, 1e-4, 0, 0, 0))}</link>')
        out.append(f'<joint name="{side}_shank_sensor_joint" type="fixed"><parent link="{side}_shank"/>'
                   f'<child link="{side}_shank_sensor"/><origin xyz="0.04 {0.01 * s} -0.1" rpy="0 0 0"/></joint>')
        out.append(f'<link name="{side}_toes">{_inertial(0.12, (0.02, 0.0, -0.01), (1e-4, 2e-4, 2e-4, 0, 1e-5, 0))}</link>')
        out.append(f'<joint name="{side}_toes_joint" type="revolute"><parent link="{side}_foot"/><child link="{side}_toes"/>'
                   f'<origin xyz="0.1 0 -0.05" rpy="0 0 0"/><axis xyz="0 1 0"/>'
                   f'<limit lower="-0.5" upper="0.5" effort="5" velocity="5"/></joint>')
        out.append(f'<link name="{side}_arm">{_inertial(1.5, (0.0, 0.02 * s, -0.2), (0.02, 0.02, 0.003, 0, 1e-4, 0))}</link>')
        out.append(f'<joint name="{side}_shoulder" type="revolute"><parent link="torso"/><child link="{side}_arm"/>'
                   f'<origin xyz="0 {0.15 * s} 0.3" rpy="0 0 0"/><axis xyz="0 1 0"/>'
                   f'<limit lower="-1" upper="1" effort="30" velocity="4"/></joint>')
    out.append('<link name="torso">' + _inertial(9.0, (0.0, 0.0, 0.2), (0.2, 0.15, 0.1, 0, 0, 0)) + '</link>')
    out.append('<joint name="waist_yaw" type="revolute"><parent link="pelvis"/><child link="torso"/>'
               '<origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>'
               '<limit lower="-0.5" upper="0.5" effort="50" velocity="3"/></joint>')
    out.append('<link name="head">' + _inertial(2.0, (0.03, 0.0, 0.08), (0.01, 0.01, 0.01, 0, 0, 0)) + '</link>')
    out.append('<joint name="neck" type="continuous"><parent link="torso"/><child link="head"/>'
               '<origin xyz="0 0 0.45" rpy="0 0 0"/><axis xyz="0 0 1"/><limit effort="5" velocity="3"/></joint>')
    out.append('<link name="imu"/><joint name="imu_joint" type="fixed"><parent link="torso"/><child link="imu"/>'
               '<origin xyz="0.05 0.01 0.2" rpy="0.1 0.2 0.3"/></joint>')
    out.append("</robot>")
    return "\n".join(out) + "\n"


def _leg_toml(side: str) -> str:
    joints = ", ".join(f'{r} = "{side}_{r}"' for r, *_ in LEG)
    return f'[legs.{side}]\njoints = {{ {joints} }}\nfoot = "{side}_foot"\n'


def toml_text() -> str:
    """The toy's description (the sole from the collision box)."""
    return (
        '[biped]\nname = "toy"\nurdf = "toy.urdf"\n'
        'gravity = { value = 9.81, unit = "m/s^2", source = "assumed" }\n'
        'friction = { value = 0.7, unit = "-", source = "assumed" }\n'
        '[toe]\nlower = { value = 0.0, unit = "rad", source = "assumed" }\n'
        'upper = { value = 0.7, unit = "rad", source = "assumed" }\n'
        'velocity = { value = 6.0, unit = "rad/s", source = "assumed" }\n'
        + _leg_toml("left") + _leg_toml("right")
        + '[limits.left_ankle_roll]\nvelocity = { value = 9.0, unit = "rad/s", source = "test: the URDF says 0" }\n'
        '[limits.right_ankle_roll]\nvelocity = { value = 9.0, unit = "rad/s", source = "test: the URDF says 0" }\n'
        '[locked]\n"*" = { value = 0.1, unit = "rad", source = "test" }\n'
        'waist_yaw = { value = 0.2, unit = "rad", source = "test" }\n'
        'neck = { value = 0.3, unit = "rad", source = "test" }\n'
    )


def write(directory: Path, urdf: str | None = None, toml: str | None = None) -> Path:
    """Write the toy (or the given texts) as toy.urdf and toy.toml in ``directory``; the TOML's path."""
    directory = Path(directory)
    (directory / "toy.urdf").write_text(urdf_text() if urdf is None else urdf)
    path = directory / "toy.toml"
    path.write_text(toml_text() if toml is None else toml)
    return path
