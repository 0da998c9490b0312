"""Spatial algebra on CasADi symbols, in Pinocchio's conventions.

A placement X = (R, p) maps child-frame coordinates to parent-frame ones (x_parent = R x_child + p).
A motion m = (v, w) is a twist: v the linear velocity of the frame origin, w the angular velocity,
both in the frame's axes. A force f = (f, n) is a wrench: force and moment about the frame origin.
All functions take and return CasADi 3-vectors (SX or MX) and work for numpy too.
"""

from __future__ import annotations

import casadi as ca


def cross(a, b):
    """3-vector cross product."""
    return ca.vertcat(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def rot(axis, angle):
    """Rotation matrix about a unit axis (numpy 3-vector) by a symbolic angle (Rodrigues)."""
    c, s = ca.cos(angle), ca.sin(angle)
    x, y, z = (float(a) for a in axis)
    K = ca.DM([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    return ca.DM.eye(3) + s * K + (1 - c) * (K @ K)


def compose(X1, X2):
    """X1 * X2."""
    R1, p1 = X1
    R2, p2 = X2
    return R1 @ R2, R1 @ p2 + p1


def act_motion(X, m):
    """Motion m in the child frame -> parent frame."""
    R, p = X
    v, w = m
    w2 = R @ w
    return R @ v + cross(p, w2), w2


def act_inv_motion(X, m):
    """Motion m in the parent frame -> child frame."""
    R, p = X
    v, w = m
    return R.T @ (v - cross(p, w)), R.T @ w


def act_force(X, f):
    """Force f in the child frame -> parent frame (moment about the parent origin)."""
    R, p = X
    fl, n = f
    f2 = R @ fl
    return f2, R @ n + cross(p, f2)


def cross_motion(m1, m2):
    """Motion cross product m1 x m2."""
    v1, w1 = m1
    v2, w2 = m2
    return cross(w1, v2) + cross(v1, w2), cross(w1, w2)


def cross_force(m, f):
    """Motion-force cross product m x* f."""
    v, w = m
    fl, n = f
    return cross(w, fl), cross(w, n) + cross(v, fl)


def inertia_motion(inertia, m):
    """Spatial inertia (mass, com c, inertia about the com Ic; all in the body frame) times a motion:
    f = mass (v - c x w), n = Ic w + c x f (moment about the body origin)."""
    mass, c, Ic = inertia
    v, w = m
    f = mass * (v - cross(c, w))
    return f, Ic @ w + cross(c, f)


def add(a, b):
    return a[0] + b[0], a[1] + b[1]


def vec6(pair):
    """Stack (linear, angular) into a 6-vector."""
    return ca.vertcat(pair[0], pair[1])
