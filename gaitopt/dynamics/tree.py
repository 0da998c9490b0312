"""Recursive Newton-Euler over a Pinocchio model, in CasADi symbols.

:class:`Tree` reads a Pinocchio model (joint placements, axes, parents, inertias, frames) and evaluates,
for symbolic (q, v, a), the forward recursion (placements, twists, accelerations of every body) and the
backward recursion (joint torques and the wrench each joint transmits), exactly as ``pinocchio.rnea``
does (Featherstone / Luh-Walker-Paul, paper Section II-C):

    v_i = X_i^-1 v_parent + S_i qd_i,     a_i = X_i^-1 a_parent + S_i qdd_i + v_i x S_i qd_i,
    f_i = I_i a_i + v_i x* I_i v_i,       tau_i = S_i^T f_i,     f_parent += X_i f_i,

with a_0 = -g (gravity as a fictitious base acceleration). Supported joints: revolute about x, y, z or
an unaligned axis, and a free-flyer as the first joint. The free-flyer's pose is passed as (R, p) rather
than as a quaternion, its velocity and acceleration as local 6-vectors (linear, angular) like Pinocchio.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np
import pinocchio as pin

from gaitopt.dynamics import spatial as sp

_AXES = {"JointModelRX": (1.0, 0.0, 0.0), "JointModelRY": (0.0, 1.0, 0.0), "JointModelRZ": (0.0, 0.0, 1.0)}


@dataclass
class Kinematics:
    """Result of the forward recursion, lists indexed by Pinocchio joint id (0 = universe)."""

    oMi: list  # world placement (R, p) of each joint frame
    liMi: list  # placement of each joint frame in its parent's
    v: list  # twist of each body, local frame
    a: list  # spatial acceleration (including -g), local frame


class Tree:
    """A kinematic tree read from a Pinocchio model."""

    def __init__(self, model: pin.Model):
        self.model = model
        self.njoints = model.njoints
        self.parents = list(model.parents)
        self.placements, self.axes, self.inertias = [None], [None], [None]
        self.free_flyer = False
        for i in range(1, model.njoints):
            j = model.joints[i]
            name = j.shortname()
            M = model.jointPlacements[i]
            self.placements.append((ca.DM(M.rotation), ca.DM(M.translation)))
            if name in _AXES:
                self.axes.append(np.array(_AXES[name]))
            elif name == "JointModelRevoluteUnaligned":
                self.axes.append(np.array(j.axis).ravel())
            elif name == "JointModelFreeFlyer" and i == 1:
                self.free_flyer = True
                self.axes.append(None)
            else:
                raise NotImplementedError(f"joint {model.names[i]} of type {name} is not supported")
            Y = model.inertias[i]
            self.inertias.append((float(Y.mass), ca.DM(Y.lever), ca.DM(Y.inertia)))
        self.nv = model.nv
        self.gravity = ca.DM(model.gravity.linear)

    def _idx(self, i: int) -> int:
        return self.model.joints[i].idx_v

    def forward(self, q, v, a, base=None) -> Kinematics:
        """Forward recursion.

        q, v, a: joint coordinates of the revolute joints (nq_rev,), and generalised velocity and
        acceleration (nv,) -- for a free-flyer tree, v and a start with the base's local twist and its
        acceleration, and ``base = (R, p)`` gives its pose (q then holds only the revolute joints).
        """
        zero = ca.DM.zeros(3)
        oMi = [(ca.DM.eye(3), zero)]
        liMis = [None]
        vs = [(zero, zero)]
        accs = [(-self.gravity, zero)]
        qi = 0
        for i in range(1, self.njoints):
            par = self.parents[i]
            iv = self._idx(i)
            if self.axes[i] is None:  # free-flyer: liMi = base pose, S = identity
                liMi = sp.compose(self.placements[i], base)
                vJ = (v[iv:iv + 3], v[iv + 3:iv + 6])
                aJ = (a[iv:iv + 3], a[iv + 3:iv + 6])
            else:
                axis = self.axes[i]
                liMi = sp.compose(self.placements[i], (sp.rot(axis, q[qi]), zero))
                qi += 1
                ax = ca.DM(axis)
                vJ = (zero, ax * v[iv])
                aJ = (zero, ax * a[iv])
            vi = sp.add(sp.act_inv_motion(liMi, vs[par]), vJ)
            ai = sp.add(sp.add(sp.act_inv_motion(liMi, accs[par]), aJ), sp.cross_motion(vi, vJ))
            oMi.append(sp.compose(oMi[par], liMi))
            liMis.append(liMi)
            vs.append(vi)
            accs.append(ai)
        return Kinematics(oMi, liMis, vs, accs)

    def rnea(self, q, v, a, base=None):
        """Joint torques tau (nv,) and the list of transmitted wrenches f_i (local frames), like
        ``pinocchio.rnea`` and ``data.f``."""
        kin = self.forward(q, v, a, base)
        f = [None] + [sp.add(sp.inertia_motion(self.inertias[i], kin.a[i]),
                             sp.cross_force(kin.v[i], sp.inertia_motion(self.inertias[i], kin.v[i])))
                      for i in range(1, self.njoints)]
        tau = [None] * self.nv
        for i in range(self.njoints - 1, 0, -1):
            iv = self._idx(i)
            if self.axes[i] is None:
                for k in range(6):
                    tau[iv + k] = sp.vec6(f[i])[k]
            else:
                tau[iv] = ca.dot(ca.DM(self.axes[i]), f[i][1])
            par = self.parents[i]
            if par > 0:
                f[par] = sp.add(f[par], sp.act_force(kin.liMi[i], f[i]))
        return ca.vertcat(*tau), f, kin

    # -- quantities built on the forward recursion --------------------------------------------------
    def frame_placement(self, kin: Kinematics, frame_id: int):
        """World placement (R, p) of a Pinocchio frame."""
        fr = self.model.frames[frame_id]
        M = fr.placement
        return sp.compose(kin.oMi[fr.parentJoint], (ca.DM(M.rotation), ca.DM(M.translation)))

    def frame_velocity_world(self, kin: Kinematics, frame_id: int):
        """Twist of a frame: linear velocity of its origin and angular velocity, world axes (Pinocchio's
        LOCAL_WORLD_ALIGNED)."""
        fr = self.model.frames[frame_id]
        M = fr.placement
        vl, w = sp.act_inv_motion((ca.DM(M.rotation), ca.DM(M.translation)), kin.v[fr.parentJoint])
        R = self.frame_placement(kin, frame_id)[0]
        return R @ vl, R @ w

    def com(self, kin: Kinematics):
        """Centre of mass (world) and total mass."""
        total = sum(I[0] for I in self.inertias[1:])
        c = sum((I[0] * (kin.oMi[i][0] @ I[1] + kin.oMi[i][1]) for i, I in enumerate(self.inertias) if i > 0),
                ca.DM.zeros(3))
        return c / total, total

    def momentum_world(self, kin: Kinematics):
        """Linear momentum and angular momentum about the world origin, world axes."""
        h = (ca.DM.zeros(3), ca.DM.zeros(3))
        for i in range(1, self.njoints):
            h = sp.add(h, sp.act_force(kin.oMi[i], sp.inertia_motion(self.inertias[i], kin.v[i])))
        return h
