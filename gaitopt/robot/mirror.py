"""Leg mirror symmetry and the relabeling signs derived from it (paper eqs. (15)-(17), modelling note 5).

After the impact the legs swap roles, and the next step is the mirror image (y -> -y) of the current
one. Let M = diag(1, -1, 1), the reflection of the URDF's pelvis frame in its x-z plane. The legs are
mirror images when, at the locked configuration (legs at 0, pelvis frame coordinates), for every role:

* the right joint's origin is M times the left's: p_R = M p_L;
* its axis (world direction) is the mirrored left axis up to a sign: a_R = -sigma M a_L, sigma = +-1;
* the bodies they move (with what is welded to them) have the same mass, mirrored centres of mass
  c_R = M c_L and mirrored rotational inertias about them I_R = M I_L M;
* their limits are the mirror images: [lo_R, hi_R] = [lo_L, hi_L] if sigma = +1, [-hi_L, -lo_L] if
  sigma = -1; same velocity and effort limits;
* the foot frames are mirrored (R_R = M R_L M, p_R = M p_L) and so are the soles (same x range and z,
  y range negated and swapped).

Signs. A reflection reverses rotations: M R(a, t) M = R(M a, -t). So the mirror image of the robot
at URDF angles q has q'_left = sigma q_right and q'_right = sigma q_left: sigma = +1 for an axis
normal to the mirror (pitch, y), -1 for one in it (roll x, yaw z). In the chain the stance leg is
reversed (q_chain = -q_urdf) and the swing leg is not, so the chain's relabeling is
q'_{st r} = -sigma_r q_{sw r} and q'_{sw r} = -sigma_r q_{st r}: E = antidiag(-sigma) (pitch -1,
roll and yaw +1, as the Hydroid's). Proven geometrically in tests/test_robot_reroot.py.

A robot whose legs differ by more than :data:`MIRROR_TOL` is refused with one line naming the first
mismatch. A description may widen the inertial tolerances (``[mirror]`` mass, com, inertia, each
with its source) for a URDF whose leg inertias are not exact mirror images (Talos); the kinematic
ones (origins, axes, feet, soles, limits) stay. Inertial asymmetry does not affect the relabeling of
configurations (kinematics); it makes the next step's robot the mirror image of the actual one, a
model error reported by :func:`asymmetry`, as is the trunk's (the pelvis with the locked upper body
need not be symmetric): its lateral CoM and its products of inertia Ixy, Iyz.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from gaitopt.errors import InputError
from gaitopt.robot.description import BipedDescription
from gaitopt.robot.urdf_model import joint_axis, welded_to

M = np.diag([1.0, -1.0, 1.0])
#: tolerances of the mirror check, per unit
MIRROR_TOL = {"m": 1e-6, "rad": 1e-6, "kg": 1e-6, "kg.m^2": 1e-6, "rad/s": 1e-6, "N.m": 1e-6}


def _bodies(desc: BipedDescription, data: pin.Data) -> dict[int, pin.Inertia]:
    """Spatial inertia (pelvis coordinates) of each leg joint's welded body and of the trunk (key 1)."""
    m = desc.model
    legs = {m.getJointId(n) for leg in desc.legs.values() for n in leg.joints}
    out = {j: pin.Inertia.Zero() for j in [1, *legs]}
    for i, c in welded_to(m, legs).items():
        out[c] += data.oMi[i].act(m.inertias[i])
    return out


def _placed(desc: BipedDescription):
    m = desc.model
    d = m.createData()
    pin.forwardKinematics(m, d, desc.locked_configuration())
    pin.updateFramePlacements(m, d)
    return m, d


def _check(key: str, what: str, value, mirrored, unit: str, tol: float | None = None) -> float:
    """The mismatch max |value - mirrored|; InputError if above ``tol`` (default MIRROR_TOL[unit])."""
    tol = MIRROR_TOL[unit] if tol is None else tol
    a, b = np.atleast_1d(np.asarray(value, float)), np.atleast_1d(np.asarray(mirrored, float))
    diff = np.abs(a - b)
    err = float(diff.max())
    if not err <= tol:
        k = np.unravel_index(int(np.argmax(diff)), diff.shape)
        at = "" if a.size == 1 else f" [{', '.join(str(int(i)) for i in k)}]"
        raise InputError(f"{key}: the legs are not mirror images: {what}{at} {a[k]:.6g}, mirror of the left "
                         f"{b[k]:.6g} (off by {err:.3g} {unit} > {tol:g})")
    return err


def tolerances(desc: BipedDescription) -> dict[str, float]:
    """The inertial tolerances of the mirror check: mass (kg), com (m), inertia (kg.m^2)."""
    out = {"mass": MIRROR_TOL["kg"], "com": MIRROR_TOL["m"], "inertia": MIRROR_TOL["kg.m^2"]}
    out.update({k: p.value for k, p in desc.mirror.items()})
    return out


def relabel_signs(desc: BipedDescription) -> dict[str, float]:
    """E's sign for each role (-sigma, see the module docstring), after checking that the legs are
    mirror images; InputError naming the first mismatch (role, then origin, axis, body, limits)."""
    return _mirror(desc)[0]


def asymmetry(desc: BipedDescription) -> dict[str, float]:
    """The measured inertial asymmetry: the legs' largest mismatches ``legs.mass`` (kg), ``legs.com``
    (m), ``legs.inertia`` (kg.m^2), and the trunk's mirror-odd terms in the pelvis frame,
    ``trunk.com_y`` (m), ``trunk.Ixy`` and ``trunk.Iyz`` about its CoM (kg.m^2)."""
    err = _mirror(desc)[1]
    Y = _bodies(desc, _placed(desc)[1])[1]
    return {**{f"legs.{k}": v for k, v in err.items()},
            "trunk.com_y": float(Y.lever[1]), "trunk.Ixy": float(Y.inertia[0, 1]), "trunk.Iyz": float(Y.inertia[1, 2])}


def _mirror(desc: BipedDescription):
    m, d = _placed(desc)
    L, R = desc.legs["left"], desc.legs["right"]
    bodies = _bodies(desc, d)
    tol = tolerances(desc)
    err = {"mass": 0.0, "com": 0.0, "inertia": 0.0}
    signs = {}
    for role, nl, nr in zip(L.roles, L.joints, R.joints):
        key = f"legs.right.joints.{role}"
        jl, jr = m.getJointId(nl), m.getJointId(nr)
        _check(key, f"joint {nr} origin (m)", d.oMi[jr].translation, M @ d.oMi[jl].translation, "m")
        a_l = d.oMi[jl].rotation @ joint_axis(d, jl)
        a_r = d.oMi[jr].rotation @ joint_axis(d, jr)
        sigma = 1.0 if np.abs(a_r + M @ a_l).max() < np.abs(a_r - M @ a_l).max() else -1.0
        _check(key, f"joint {nr} axis", a_r, -sigma * M @ a_l, "rad")
        yl, yr = bodies[jl], bodies[jr]
        for k, what, a, b, unit in (("mass", "mass", yr.mass, yl.mass, "kg"),
                                    ("com", "centre of mass", yr.lever, M @ yl.lever, "m"),
                                    ("inertia", "inertia", yr.inertia, M @ yl.inertia @ M, "kg.m^2")):
            e = _check(key, f"{what} of the body moved by {nr} ({unit})", a, b, unit, tol[k])
            err[k] = max(err[k], e)
        ll, lr = L.limits[nl], R.limits[nr]
        lo, hi = (ll["lower"].value, ll["upper"].value) if sigma > 0 else (-ll["upper"].value, -ll["lower"].value)
        _check(f"limits.{nr}", f"range of {nr} (rad)", [lr["lower"].value, lr["upper"].value], [lo, hi], "rad")
        _check(f"limits.{nr}.velocity", f"velocity limit of {nr}", lr["velocity"].value, ll["velocity"].value, "rad/s")
        _check(f"limits.{nr}.effort", f"effort limit of {nr}", lr["effort"].value, ll["effort"].value, "N.m")
        signs[role] = -sigma
    fl = d.oMf[m.getFrameId(L.foot, pin.FrameType.BODY)]
    fr = d.oMf[m.getFrameId(R.foot, pin.FrameType.BODY)]
    _check("legs.right.foot", f"foot frame {R.foot} origin (m)", fr.translation, M @ fl.translation, "m")
    _check("legs.right.foot", f"foot frame {R.foot} axes", fr.rotation, M @ fl.rotation @ M, "rad")
    sl, sr = L.sole, R.sole
    _check("legs.right.sole", "sole x_back, x_front, y_right, y_left, z (m)",
           [sr.x_back, sr.x_front, sr.y_right, sr.y_left, sr.z], [sl.x_back, sl.x_front, -sl.y_left, -sl.y_right, sl.z], "m")
    return signs, err


__all__ = ["M", "MIRROR_TOL", "relabel_signs", "asymmetry", "tolerances"]
