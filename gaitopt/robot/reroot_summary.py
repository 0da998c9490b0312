"""A plain-text summary of a re-rooted biped, for ``gaitopt model --robot problems/g1/g1.toml``.

Prints where the URDF came from, the global numbers (mass, gravity, mu, sole), every chain joint in
order with the URDF joint it stands for and the sign (q_chain = sign q_urdf), its axis and limits, the
bodies of the chain (mass, the URDF links welded into each), the mirror check's tolerances and the
measured asymmetries, and the provenance of every number of the description. Lines fit
:data:`WIDTH` columns (sources are wrapped). Units: m, kg, rad, rad/s, N.m.
"""

from __future__ import annotations

import math
import textwrap

import numpy as np
import pinocchio as pin

from gaitopt.robot.urdf_model import joint_axis
from gaitopt.robot.mirror import tolerances
from gaitopt.robot.reroot import STANCE, SWING, RerootedBiped

WIDTH = 110


def _rule(title: str) -> list[str]:
    return ["", title, "-" * len(title)]


def _wrap(text: str, indent: str = "    ") -> list[str]:
    return textwrap.wrap(text, WIDTH, subsequent_indent=indent, break_on_hyphens=False) or [""]


def summary_lines(rb: RerootedBiped) -> list[str]:
    """The summary of ``rb`` as lines of at most :data:`WIDTH` characters."""
    desc, m = rb.description, rb.chain
    d = m.createData()
    pin.forwardKinematics(m, d, rb.neutral())
    out = [f"Robot {desc.name!r} (re-rooted URDF)"]
    out += _wrap(f"  description: {desc.path}; URDF: {desc.urdf_source}")
    out += _wrap(f"  chain rooted at the stance toe: stance leg = the URDF's {STANCE}, swing leg = its {SWING}; "
                 f"{rb.nq} coordinates (toe + {rb.na} actuated)")
    out += _rule("Global")
    out.append(f"total mass      {rb.mass:.6g} kg (sum of the chain's bodies)")
    out.append(f"gravity         {rb.gravity:.6g} m/s^2  (m g = {rb.mass * rb.gravity:.6g} N)")
    out.append(f"friction        mu = {rb.friction:.6g}")
    s = desc.legs[STANCE].sole
    out.append(f"sole            {rb.foot_length:.6g} m x {rb.foot_width:.6g} m (length x width)")
    out += _wrap(f"                x [{s.x_back:g}, {s.x_front:g}], y [{s.y_right:g}, {s.y_left:g}], z {s.z:g} in the "
                 f"stance foot frame {desc.legs[STANCE].foot}", " " * 16)
    out.append(f"toe line        the sole's front edge (x = {s.x_front:g} m); swing toe at y = {rb.hip_spacing:.6g} m at q = 0")

    out += _rule("Chain joints (q index; q_chain = sign q_urdf; axis in the joint frame; E: relabel sign)")
    out.append(f"{'q':>2s} {'joint':15s} {'URDF joint':24s} {'sign':>4s} {'axis':>20s} {'lower':>8s} {'upper':>8s} "
               f"{'vel':>6s} {'torque':>7s} {'E':>3s}")
    L = rb.limits
    for k, src in enumerate(rb.joint_sources):
        a = joint_axis(d, k + 1)
        axis = " ".join(f"{c:+.3f}" for c in a)
        e = "" if k == 0 else f"{rb.relabel_matrix[k - 1, rb.na - k]:+.0f}"
        out.append(f"{k:2d} {src.chain:15s} {src.urdf or '(passive toe)':24s} {src.sign:+4.0f} {axis:>20s} "
                   f"{L.lower[k]:8.4f} {L.upper[k]:8.4f} {L.velocity[k]:6.3g} {L.torque[k]:7.4g} {e:>3s}")
    out += _wrap(f"  the stance leg is reversed (ankle to hip), hence sign -1 and limits [-upper, -lower] of the URDF; "
                 f"limits in degrees: " + ", ".join(f"{n} [{math.degrees(lo):.1f}, {math.degrees(hi):.1f}]"
                                                  for n, lo, hi in zip(rb.joint_names, L.lower, L.upper)))

    out += _rule("Bodies (mass kg; CoM m in the chain joint's frame; URDF links welded into the body)")
    for c in range(1, m.njoints):
        Y = m.inertias[c]
        com = " ".join(f"{x:8.4f}" for x in np.asarray(Y.lever))
        out += _wrap(f"{m.names[c]:15s} {Y.mass:9.5f}  {com}  {', '.join(rb.bodies[m.names[c]])}", " " * 16)

    out += _rule("Mirror check (legs: kinematics at 1e-6, inertias at the tolerances below) and asymmetry")
    tol = tolerances(desc)
    out.append("tolerances      " + ", ".join(f"{k} {v:g}" for k, v in tol.items()) + " (kg, m, kg.m^2)")
    out += _wrap("measured        " + ", ".join(f"{k} {v:.3g}" for k, v in rb.asymmetry.items()), " " * 16)

    out += _rule(f"Values and their provenance ({desc.path.name})")
    names = list(rb.provenance.items())
    wn = max(len(n) for n, _ in names)
    head = f"{'name':{wn}s}  {'value':>10s} {'unit':7s} "
    out.append(head + "source")
    for n, p in names:
        wrapped = textwrap.wrap(p.source, max(30, WIDTH - len(head)), break_on_hyphens=False) or [""]
        out.append(f"{n:{wn}s}  {p.value:>10.6g} {p.unit:7s} " + wrapped[0])
        out.extend(" " * len(head) + w for w in wrapped[1:])
    return out


def summary(rb: RerootedBiped) -> str:
    """:func:`summary_lines` joined, with a final newline."""
    return "\n".join(summary_lines(rb)) + "\n"


__all__ = ["summary", "summary_lines", "WIDTH"]
