"""``gaitopt model``: a plain-text summary of the robot model, fitting a ~110-column terminal.

For a Hydroid parameter file: the robot's global data, every massive body (mass, centre of mass,
inertia, read back from the Pinocchio model built from the generated URDF), every chain joint in order
with its limits, and the provenance (source) of every number of the parameter file. For a biped
description (any flat-footed URDF robot, e.g. problems/g1/g1.toml): the re-rooted chain with its
provenance (:mod:`gaitopt.robot.reroot_summary`). :func:`print_summary` tells the two kinds apart.
"""

from __future__ import annotations

import math
import textwrap

import numpy as np

WIDTH = 110
_AXIS_OF = {"JointModelRX": "x", "JointModelRY": "y", "JointModelRZ": "z"}


def _g(x: float) -> str:
    """A number in a compact, exact-enough form."""
    return f"{x:.6g}"


def _rule(title: str) -> str:
    return f"\n{title}\n" + "-" * len(title)


def _body_link(model, i: int) -> str:
    """The URDF link carried by joint i (the first BODY frame attached to it)."""
    import pinocchio as pin

    for f in model.frames:
        if f.parentJoint == i and f.type == pin.FrameType.BODY:
            return f.name
    return model.names[i]


def summary_lines(biped) -> list[str]:
    """The summary of a :class:`~gaitopt.robot.model.Biped` as lines of at most :data:`WIDTH` chars."""
    p = biped.params
    out = [f"Robot {p.name!r}"]
    out.extend(textwrap.wrap(f"parameters: {p.path}; URDF: {biped.urdf_path.name}", WIDTH, initial_indent="  ",
                             subsequent_indent="    ", break_on_hyphens=False))
    return out + _global_lines(biped) + _body_lines(biped) + _joint_lines(biped) + _param_lines(p)


def _global_lines(biped) -> list[str]:
    p = biped.params
    declared = p.robot["total_mass"].value
    seg = p.segments
    return [
        _rule("Global"),
        f"total mass      {biped.mass:.6g} kg (Pinocchio model), {_g(declared)} kg declared, "
        f"difference {biped.mass - declared:+.2e} kg",
        f"height          {_g(p.robot['height'].value)} m",
        f"gravity         {_g(p.gravity)} m/s^2  (m g = {biped.mass * p.gravity:.6g} N)",
        f"friction        mu = {_g(p.friction)}",
        f"foot            {_g(p.foot_length)} m x {_g(p.foot_width)} m (length x width), ankle height "
        f"{_g(p.foot['ankle_height'].value)} m, ankle {_g(p.foot['ankle_to_heel'].value)} m in front "
        f"of the heel",
        f"hip spacing     {_g(biped.hip_spacing)} m",
        f"segments        shank {_g(seg['shank_length'].value)} m, thigh {_g(seg['thigh_length'].value)} m, "
        f"trunk {_g(seg['trunk_length'].value)} m",
    ]


def _body_lines(biped) -> list[str]:
    m = biped.chain
    out = [_rule("Bodies (Pinocchio model; CoM in the body frame, inertia about the CoM in body axes)"),
           f"{'body':10s} {'joint':15s} {'mass kg':>9s}  {'CoM x, y, z (m)':>26s}  "
           f"{'Ixx, Iyy, Izz (kg.m^2)':>33s}  {'products':>8s}"]
    massless = []
    for i in range(1, m.njoints):
        Y = m.inertias[i]
        link = _body_link(m, i)
        if Y.mass <= 0.0:
            massless.append(link)
            continue
        I = np.asarray(Y.inertia)
        c = np.asarray(Y.lever).ravel()
        off = max(abs(I[0, 1]), abs(I[0, 2]), abs(I[1, 2]))
        out.append(f"{link:10s} {m.names[i]:15s} {Y.mass:9.6f}  {c[0]:8.4f} {c[1]:8.4f} {c[2]:8.4f}  "
                   f"{I[0, 0]:10.3e} {I[1, 1]:10.3e} {I[2, 2]:10.3e}  {off:8.1e}")
    out.extend(textwrap.wrap("massless links (between the ankle and hip axes): " + ", ".join(massless),
                             WIDTH, subsequent_indent="  "))
    return out


def _joint_lines(biped) -> list[str]:
    p, m = biped.params, biped.chain
    out = [_rule("Chain joints (q index; limits of the Pinocchio model; swing-leg limits derived by E)"),
           f"{'q':>2s} {'joint':15s} {'axis':4s} {'lower rad':>10s} {'upper rad':>10s} {'lower deg':>10s} "
           f"{'upper deg':>10s} {'vel rad/s':>10s} {'torque N.m':>10s}  kind"]
    for i in range(1, m.njoints):
        k = i - 1
        lo, hi = float(m.lowerPositionLimit[k]), float(m.upperPositionLimit[k])
        axis = _AXIS_OF.get(m.joints[i].shortname(), "?")
        name = m.names[i]
        kind_name = "toe" if name == "toe" else name[3:]
        kind = "actuated" if p.joints[kind_name].actuated else "passive"
        out.append(f"{k:2d} {name:15s} {axis:4s} {lo:10.4f} {hi:10.4f} {math.degrees(lo):10.2f} "
                   f"{math.degrees(hi):10.2f} {float(m.velocityLimit[k]):10.3g} {float(m.effortLimit[k]):10.4g}"
                   f"  {kind}")
    return out


def _param_lines(p) -> list[str]:
    out = [_rule(f"Parameters and their provenance ({p.path.name})")]
    names = list(p.all_params())
    wn = max(len(n) for n, _ in names)
    head = f"{'name':{wn}s}  {'value':>10s} {'unit':7s} "
    out.append(head + "source")
    indent = " " * len(head)
    for n, prm in names:
        first = f"{n:{wn}s}  {prm.value:>10.10g} {prm.unit:7s} "
        wrapped = textwrap.wrap(prm.source, WIDTH - len(head)) or [""]
        out.append(first + wrapped[0])
        out.extend(indent + w for w in wrapped[1:])
    out += ["",
            "sources: 'paper text' = Tlalolini, Chevallereau & Aoustin (2011); 'anthropometric' = Winter /",
            "de Leva / Drillis-Contini tables scaled to the robot; 'assumed' = our choice (Table I is lost)."]
    return out


def print_summary(args) -> None:
    """Print the summary of the robot file ``args.robot`` (a path): a biped description's re-rooted chain
    (:func:`gaitopt.robot.reroot_summary.summary`), or a Hydroid parameter file's model
    (:func:`summary_lines`).

    Raises :class:`~gaitopt.errors.InputError` (one line) for a bad robot file or a missing or stale URDF."""
    from gaitopt.robot.description import is_description

    if is_description(args.robot):
        from gaitopt.robot.reroot import load_rerooted
        from gaitopt.robot.reroot_summary import summary

        print(summary(load_rerooted(args.robot)), end="")
        return
    from gaitopt.robot.model import load_biped

    biped = load_biped(args.robot)
    print("\n".join(summary_lines(biped)))


__all__ = ["print_summary", "summary_lines", "WIDTH"]
