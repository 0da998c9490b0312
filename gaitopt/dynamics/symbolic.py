"""The biped's symbolic dynamics: one CasADi Function per concept.

Every Function has SX inside (cheap to call from MX graphs and to ``map`` over a mesh) and takes the
chain's coordinates ``q, v, a`` (nq,) = (toe q0, motorised q1..q_na); the Hydroid: nq = 15. Quantities are in SI units, in
world axes, with moments about the stance toe O_s (the world origin, centre of the foot tip).

================================  ===========================================  ============================
Function                          inputs -> outputs                            paper
================================  ===========================================  ============================
``inverse_dynamics``              q, v, a -> tau (nq,), wrench (6,)            NE(q, qd, qdd), (1), (4)
``flat_contact``                  wrench -> g (6,) >= 0                        f_z > 0, friction, ZMP (3)
``toe_contact``                   wrench -> g (4,) >= 0                        f_z > 0, friction, ZMP (11)
``zmp``                           wrench -> (x, y)                             (2)
``com``                           q -> c (3,)
``angular_momentum``              q, v -> sigma (3,) about O_s                 (7)-(8); sigma_ys = [1]
``mass_matrix``                   q -> M (nq, nq)
``placement_<frame>``             q -> p (3,), R (3, 3)
``velocity_<frame>``              q, v -> linear (3,), angular (3,)
``floating_velocity_<frame>``     q, V (nq+5,) -> linear (3,), angular (3,)
``impact``                        q, v- -> V+ (nq+5,), impulse (6,)             (12)
``impact_residual``               q, v-, V+, impulse -> r (26,) = 0            (12)
``relabel``                       q, v -> q', v'                               (15)-(17)
================================  ===========================================  ============================

``wrench = (f_x, f_y, f_z, m_x, m_y, m_z)`` is the ground's action on the stance foot. The torque tau[0]
of the passive toe equals m_y in the toe's own frame; in the toe-rotation subphase tau[0] = 0 is eq. (6).
``V = (v_base, w_base, qd1..qd_na)`` is the floating-base velocity: base = stance foot, frame at its toe
(rotated by q0 about y), twist in that frame (Pinocchio's free-flyer convention). ``impulse`` = (force,
moment) impulse of the ground on the landing foot, about its toe, world axes (N.s, N.m.s).

Why not Pinocchio's own CasADi bindings: the PyPI ``pin`` wheels ship without ``pinocchio.casadi``; the
recursion in :mod:`gaitopt.dynamics.tree` reads the Pinocchio model and is tested equal to it.
"""

from __future__ import annotations

from functools import cached_property

import casadi as ca

from gaitopt.dynamics import spatial as sp
from gaitopt.dynamics.tree import Tree
from gaitopt.robot.model import Biped


def _sym(name, n):
    return ca.SX.sym(name, n)


def friction_cone(fx, fy, fz, mu, eps):
    """mu f_z - sqrt(f_x^2 + f_y^2 + eps^2) >= 0: inside the Coulomb cone, with a margin of at most eps
    (same units as the force) that keeps the gradient non-zero at the apex."""
    return mu * fz - ca.sqrt(fx**2 + fy**2 + eps**2)


class BipedDynamics:
    """CasADi Functions of a :class:`~gaitopt.robot.model.Biped`, built once and cached."""

    def __init__(self, biped: Biped):
        self.biped = biped
        self.tree = Tree(biped.chain)
        self.ftree = Tree(biped.floating)
        self._frames: dict[str, ca.Function] = {}
        self.dims = biped.dims
        self.nq = self.dims.nq  #: chain coordinates
        self.nv = self.dims.nv_float  #: floating-base velocity components

    # ------------------------------------------------------------------ single support ---------------
    @cached_property
    def inverse_dynamics(self) -> ca.Function:
        """Joint torques (nq,) and ground wrench (6,) on the stance foot, about O_s, world axes."""
        q, v, a = _sym("q", self.nq), _sym("v", self.nq), _sym("a", self.nq)
        tau, f, kin = self.tree.rnea(q, v, a)
        wrench = sp.vec6(sp.act_force(kin.oMi[1], f[1]))  # joint 1 (toe) hangs from the world at O_s
        return ca.Function("inverse_dynamics", [q, v, a], [tau, wrench], ["q", "v", "a"], ["tau", "wrench"])

    @cached_property
    def flat_contact(self) -> ca.Function:
        """Flat-foot contact conditions, each >= 0 (N, N^2, N.m):

        f_z; mu f_z - sqrt(f_x^2 + f_y^2 + eps^2) (friction cone, smoothed on the safe side by
        eps = 1e-3 N so that its gradient never vanishes); and the ZMP (3) in the rectangle
        x in [-L_p, 0], y in [-l_p/2, l_p/2], multiplied through by f_z:
        m_y, L_p f_z - m_y, l_p/2 f_z - m_x, l_p/2 f_z + m_x.
        """
        w = _sym("wrench", 6)
        L, lw = self.biped.foot_length, self.biped.foot_width
        fz, mx, my = w[2], w[3], w[4]
        g = ca.vertcat(fz, self._cone(w), my, L * fz - my, lw / 2 * fz - mx, lw / 2 * fz + mx)
        return ca.Function("flat_contact", [w], [g], ["wrench"], ["g"])

    @cached_property
    def toe_contact(self) -> ca.Function:
        """Toe-line contact conditions, each >= 0: f_z, friction cone, and the ZMP on the toe line (11):
        l_p/2 f_z - m_x, l_p/2 f_z + m_x. (m_y = 0, eq. (6), is the passive toe's zero torque.)"""
        w = _sym("wrench", 6)
        lw = self.biped.foot_width
        fz, mx = w[2], w[3]
        g = ca.vertcat(fz, self._cone(w), lw / 2 * fz - mx, lw / 2 * fz + mx)
        return ca.Function("toe_contact", [w], [g], ["wrench"], ["g"])

    def _cone(self, w):
        return friction_cone(w[0], w[1], w[2], self.biped.friction, 1e-3)

    @cached_property
    def zmp(self) -> ca.Function:
        """ZMP (2): x = -m_y / f_z, y = m_x / f_z (m), relative to O_s."""
        w = _sym("wrench", 6)
        return ca.Function("zmp", [w], [ca.vertcat(-w[4] / w[2], w[3] / w[2])], ["wrench"], ["zmp"])

    @cached_property
    def com(self) -> ca.Function:
        q = _sym("q", self.nq)
        kin = self.tree.forward(q, ca.DM.zeros(self.nq), ca.DM.zeros(self.nq))
        return ca.Function("com", [q], [self.tree.com(kin)[0]], ["q"], ["com"])

    @cached_property
    def angular_momentum(self) -> ca.Function:
        """Whole-body angular momentum about O_s, world axes (kg.m^2/s); sigma[1] is the paper's sigma_ys."""
        q, v = _sym("q", self.nq), _sym("v", self.nq)
        kin = self.tree.forward(q, v, ca.DM.zeros(self.nq))
        return ca.Function("angular_momentum", [q, v], [self.tree.momentum_world(kin)[1]], ["q", "v"], ["sigma"])

    @cached_property
    def mass_matrix(self) -> ca.Function:
        """Joint-space inertia M(q) (nq, nq) of the chain = d tau / d a (exact, by CasADi)."""
        q, a = _sym("q", self.nq), _sym("a", self.nq)
        tree_no_g = self.tree
        tau, _, _ = tree_no_g.rnea(q, ca.DM.zeros(self.nq), a)
        M = ca.jacobian(tau, a)
        return ca.Function("mass_matrix", [q], [ca.densify(M)], ["q"], ["M"])

    # ------------------------------------------------------------------ frames ------------------------
    def placement(self, frame: str) -> ca.Function:
        """World placement of a named frame: position p (3,) and rotation R (3, 3)."""
        key = f"placement_{frame}"
        if key not in self._frames:
            fid = self.biped.frame_id(frame)
            q = _sym("q", self.nq)
            kin = self.tree.forward(q, ca.DM.zeros(self.nq), ca.DM.zeros(self.nq))
            R, p = self.tree.frame_placement(kin, fid)
            self._frames[key] = ca.Function(key, [q], [p, R], ["q"], ["p", "R"])
        return self._frames[key]

    def velocity(self, frame: str) -> ca.Function:
        """Twist of a named frame: linear velocity of its origin and angular velocity, world axes."""
        key = f"velocity_{frame}"
        if key not in self._frames:
            fid = self.biped.frame_id(frame)
            q, v = _sym("q", self.nq), _sym("v", self.nq)
            kin = self.tree.forward(q, v, ca.DM.zeros(self.nq))
            lin, ang = self.tree.frame_velocity_world(kin, fid)
            self._frames[key] = ca.Function(key, [q, v], [lin, ang], ["q", "v"], ["linear", "angular"])
        return self._frames[key]

    # ------------------------------------------------------------------ impact ------------------------
    def _floating_kin(self, q, V):
        base = (sp.rot((0.0, 1.0, 0.0), q[0]), ca.DM.zeros(3))
        return self.ftree.forward(q[1:], V, ca.DM.zeros(self.nv), base), base

    def floating_velocity(self, frame: str) -> ca.Function:
        """Twist (world axes) of a named frame for a floating-base velocity V (nq + 5,) at configuration q."""
        key = f"floating_velocity_{frame}"
        if key not in self._frames:
            fid = self.biped.frame_id(frame, self.biped.floating)
            q, V = _sym("q", self.nq), _sym("V", self.nv)
            kin, _ = self._floating_kin(q, V)
            lin, ang = self.ftree.frame_velocity_world(kin, fid)
            self._frames[key] = ca.Function(key, [q, V], [lin, ang], ["q", "V"], ["linear", "angular"])
        return self._frames[key]

    @cached_property
    def _impact_terms(self) -> ca.Function:
        """q -> floating-base mass matrix M (nv, nv) and the landing foot's contact Jacobian J (6, nv), nv = nq + 5
        (twist of ``sw_toe``, world axes), both exact derivatives of the recursion."""
        q, V, A = _sym("q", self.nq), _sym("V", self.nv), _sym("A", self.nv)
        base = (sp.rot((0.0, 1.0, 0.0), q[0]), ca.DM.zeros(3))
        ftree = self.ftree
        saved = ftree.gravity
        ftree.gravity = ca.DM.zeros(3)
        try:
            tau, _, _ = ftree.rnea(q[1:], ca.DM.zeros(self.nv), A, base)
        finally:
            ftree.gravity = saved
        M = ca.jacobian(tau, A)
        lin, ang = self.floating_velocity("sw_toe")(q, V)
        J = ca.jacobian(ca.vertcat(lin, ang), V)
        return ca.Function("impact_terms", [q], [ca.densify(M), ca.densify(J)], ["q"], ["M", "J"])

    def floating_from_chain(self, v):
        """Chain velocity (nq,) -> floating-base velocity (nq + 5,): the base rotates about the toe line."""
        return ca.vertcat(ca.DM.zeros(4), v[0], 0, v[1:])

    @cached_property
    def impact_residual(self) -> ca.Function:
        """Rigid inelastic impact (12) as equations, for a transcription to impose:
        M (V+ - V-) - J' I = 0 (nq + 5,) and J V+ = 0 (6,): the landing foot (flat) is at rest after."""
        q, vm, Vp, imp = _sym("q", self.nq), _sym("v_minus", self.nq), _sym("V_plus", self.nv), _sym("impulse", 6)
        M, J = self._impact_terms(q)
        Vm = self.floating_from_chain(vm)
        r = ca.vertcat(M @ (Vp - Vm) - J.T @ imp, J @ Vp)
        return ca.Function("impact_residual", [q, vm, Vp, imp], [r], ["q", "v_minus", "V_plus", "impulse"], ["r"])

    @cached_property
    def impact(self) -> ca.Function:
        """Impact map (12): pre-impact chain state (q, v-) -> post-impact floating velocity V+ (nq + 5,) and
        the impulse (6,) on the landing foot, solving [M -J'; J 0] [V+; I] = [M V-; 0]."""
        q, vm = ca.MX.sym("q", self.nq), ca.MX.sym("v_minus", self.nq)
        M, J = self._impact_terms(q)
        K = ca.blockcat([[M, -J.T], [J, ca.MX.zeros(6, 6)]])
        rhs = ca.vertcat(M @ self.floating_from_chain(vm), ca.MX.zeros(6))
        sol = ca.solve(K, rhs, "lapacklu")
        return ca.Function("impact", [q, vm], [sol[:self.nv], sol[self.nv:]], ["q", "v_minus"], ["V_plus", "impulse"])

    # ------------------------------------------------------------------ relabeling --------------------
    @cached_property
    def relabel(self) -> ca.Function:
        """(15)-(17): end-of-step (q, v) -> next step's (q', v') = ((0, E q_1:14), (0, E v_1:14)).
        ``v`` is the chain velocity relative to the landing foot (the joint part of V+ after impact)."""
        q, v = _sym("q", self.nq), _sym("v", self.nq)
        E = ca.DM(self.biped.relabel_matrix)
        return ca.Function("relabel", [q, v], [ca.vertcat(0, E @ q[1:]), ca.vertcat(0, E @ v[1:])],
                           ["q", "v"], ["q_next", "v_next"])


__all__ = ["BipedDynamics"]
