"""The standard constraints and costs of the paper (Section IV-A, eq. (34)), as term factories.

Each factory takes the biped (for limits and sizes) and returns a named term; gait factories in
:mod:`gaitopt.problem.gait` compose them. Units and scales are given in each docstring.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from gaitopt.problem.terms import CostTerm, EventConstraint, PathConstraint, RateCost

SWING_CORNERS = ("sw_sole_fl", "sw_sole_fr", "sw_sole_bl", "sw_sole_br")
#: Back-off of the torque limits in the NLP (fraction of the limit); the verification checks the true
#: limits between the collocation points. (Angle and speed limits need none: the transcriptions bound
#: them between the points exactly, see their ``inequalities``.)
BACKOFF = 0.01
#: Back-off of the friction-cone rows (times m g, N): 8 N. The cone is active at the end of the step,
#: where f_z falls fast; with 4 N a gait of bounded step width broke it between the points by 0.75 N.
FRICTION_BACKOFF = 0.02
#: Back-off of the ZMP rows (m; times m g): 2 mm inside the sole edges at full weight.
ZMP_BACKOFF = 0.002
#: Added to the swing clearance profile's height in the NLP (m).
CLEARANCE_BACKOFF = 0.001
STANCE_CORNERS = ("st_sole_fl", "st_sole_fr", "st_sole_bl", "st_sole_br")
#: the stance sole's corners on the toe line: the points still on the ground in a toe phase
TOE_CORNERS = ("st_sole_fl", "st_sole_fr")


def _mg(biped) -> float:
    return biped.mass * biped.gravity


# ----------------------------------------------------------------------------- path constraints ------
def torque_limits(biped) -> PathConstraint:
    """|Gamma_j| <= Gamma_j^max for the motorised joints (N.m; scale: the limit)."""
    lim = biped.limits.torque[1:]
    return PathConstraint("torque", lambda c: c.tau[1:], -lim, lim, lim, doc="actuator torque limits",
                          margin=BACKOFF * lim, check="torque")


def joint_angle_limits(biped) -> PathConstraint:
    """Joint angle limits of the motorised joints q1..q_na (rad; scale 1 rad)."""
    lo, hi = biped.limits.lower[1:], biped.limits.upper[1:]
    return PathConstraint("joint_angle", lambda c: c.q[1:], lo, hi, 1.0, doc="joint ranges", check="joint_angle")


def joint_velocity_limits(biped) -> PathConstraint:
    """|qdot_j| <= qdot_j^max for the motorised joints (rad/s; scale: the limit)."""
    lim = biped.limits.velocity[1:]
    return PathConstraint("joint_velocity", lambda c: c.v[1:], -lim, lim, lim, doc="actuator speed limits", check="joint_velocity")


def flat_foot_contact(biped) -> PathConstraint:
    """Unilateral force, friction cone and ZMP in the sole, eq. (3): ``flat_contact(wrench) >= 0`` (6 rows)
    (scales m g for forces, m g L_p for moments)."""
    mg = _mg(biped)
    L = biped.foot_length
    scale = np.array([mg, mg, mg * L, mg * L, mg * L, mg * L])
    zmp = ZMP_BACKOFF * mg  # N.m: the ZMP kept 2 mm inside the sole at full weight, between the points too
    return PathConstraint("flat_contact", lambda c: c.dyn.flat_contact(c.wrench), 0.0, np.inf, scale,
                          phases=("flat",), doc="f_z >= 0, friction cone, ZMP in the foot (3)",
                          margin=np.array([0.0, FRICTION_BACKOFF * mg, zmp, zmp, zmp, zmp]), check="flat_contact")


def toe_line_contact(biped) -> PathConstraint:
    """Unilateral force, friction cone and ZMP on the toe line, eq. (11)."""
    mg = _mg(biped)
    L = biped.foot_length
    scale = np.array([mg, mg, mg * L, mg * L])
    zmp = ZMP_BACKOFF * mg
    return PathConstraint("toe_contact", lambda c: c.dyn.toe_contact(c.wrench), 0.0, np.inf, scale,
                          phases=("toe",), doc="f_z >= 0, friction cone, ZMP on the toe line (11)",
                          margin=np.array([0.0, FRICTION_BACKOFF * mg, zmp, zmp]), check="toe_contact")


#: the verification's pass threshold of the passive toe torque between the points (per m g L_p): none.
#: The residual there is reported, and the simulated drift of the toe decides (see :func:`passive_toe`)
PASSIVE_TOE_TOLERANCE = math.inf


def passive_toe(biped) -> PathConstraint:
    """Gamma_0 = 0 in the toe-rotation subphase: no moment about the toe line, eq. (6) (N.m; scale
    m g L_p).

    Imposed at the points. Between them the transcription's polynomials cannot satisfy the zero
    dynamics exactly, so the residual there is a discretisation error, and the toe has no actuator that
    would have to produce it. What it means physically is whether the toe, moved by its zero dynamics
    with the actuated joints following the plan, follows the planned angle. The verification simulates
    that (:func:`gaitopt.verify.underactuated.toe_drift`, reported as ``passive_toe_drift``), and the
    drift may displace no frame of the robot by more than 1 mm (the reasoning at
    :data:`gaitopt.verify.check.DRIFT_TOLERANCE_M`). The residual torque on the fine grid is reported, but
    it is not a pass criterion (PASSIVE_TOE_TOLERANCE, README "Verification and the passive toe").
    Measured on gait B at 1 m/s (calibrated robot, N = 10): residuals of 0.017-0.019 m g L_p alternate
    in sign at the quarter points of the toe intervals just after heel-off, while the toe drifts 1.2e-6
    rad."""
    return PathConstraint("passive_toe", lambda c: c.tau[0], 0.0, 0.0, _mg(biped) * biped.foot_length,
                          phases=("toe",), doc="m_Gy = 0 (6)", check="passive_toe",
                          verify_tolerance=PASSIVE_TOE_TOLERANCE)


def toe_angle_limits(biped) -> PathConstraint:
    """0 <= q0 <= q0_max in the toe-rotation subphase (rad): the stance heel above the ground, the toe
    within its range. The transcriptions also bound q0 between the points (Bezier hulls). Not imposed
    at heel-off, where q0 = 0 and its rate 0 by continuity with the flat subphase."""
    lim = biped.limits
    return PathConstraint("toe_angle", lambda c: c.q[0], float(lim.lower[0]), float(lim.upper[0]), 1.0,
                          phases=("toe",), doc="toe joint range, heel off the ground", check="toe_angle",
                          at_phase_start=False)


def swing_clearance(biped, height: float) -> PathConstraint:
    """Sole corners of the swing foot above ``height * (4 sigma (1 - sigma))^2`` (m): on or above the
    ground throughout the step, ``height`` above it at mid-step (sigma = normalised step time). Not imposed
    at the step's ends, where the foot is flat on the ground by periodicity and ``landing_flat``.

    The NLP raises the floor by a margin CLEARANCE_BACKOFF * 4 sigma (1 - sigma) (1 mm at mid-step),
    which vanishes at the ends (a constant one would force the foot up 1 mm by the first point after
    takeoff, ever faster as the mesh is refined) but only linearly, so that it still covers the
    trajectory between the first points after takeoff (with the margin vanishing like the squared
    profile, a gait A at N = 10 dipped 0.02 mm below the floor there); the verification checks the
    true floor."""

    def fn(c):
        bump = 4 * c.sigma * (1 - c.sigma)
        floor = height * bump**2 + (CLEARANCE_BACKOFF * bump if c.backoff else 0.0)
        return ca.vertcat(*[c.position(f)[2] - floor for f in SWING_CORNERS])

    return PathConstraint("swing_clearance", fn, 0.0, np.inf, 0.01, doc=f"swing foot clearance {height} m",
                          interior=True, check="swing_clearance", params={"height": float(height)})


#: the leg pairs kept apart by :func:`leg_gap`: the ankles and the knees (their joint frames)
LEG_GAP_FRAMES = ("ankle_pitch", "knee")
#: back-off of the leg gap in the NLP (m): the legs 2 mm further apart at the points than the bound, so
#: that the motion between them keeps it too; the verification checks the bound itself
LEG_GAP_BACKOFF = 0.002


def leg_gap(gap: float) -> PathConstraint:
    """The legs do not pass through each other: in the trunk's frame (its y axis to the left, the swing
    leg's side), the swing ankle and the swing knee at least ``gap`` (m) to the left of the stance ones,
    throughout the step:

        e_y(R_trunk)' (p_sw - p_st) >= gap   for the ankle and the knee frames (:data:`LEG_GAP_FRAMES`).

    Not in the paper, whose robot walked with its feet a hip spacing apart. Without it the cheapest
    gaits B and impactless B on this robot crossed their legs: the swing ankle swung up to 0.1 m past the
    stance one, the shanks' axes 1 cm apart as they passed (README, Findings). The default ``gap`` is the
    foot's width: two soles centred under the ankles then never overlap sideways. Scaled per 0.01 m;
    the NLP imposes it :data:`LEG_GAP_BACKOFF` further apart."""

    def fn(c):
        ey = c.rotation("trunk_center")[:, 1]
        return ca.vertcat(*[ca.dot(ey, c.position(f"sw_{f}") - c.position(f"st_{f}")) for f in LEG_GAP_FRAMES])

    return PathConstraint("leg_gap", fn, float(gap), np.inf, 0.01, doc=f"legs at least {gap:g} m apart",
                          margin=LEG_GAP_BACKOFF, check="leg_gap", params={"gap": float(gap)})


#: back-off of the trunk tilt bound in the NLP, deg (imposed on cos(tilt), where it is that angle's cosine step)
TRUNK_TILT_BACKOFF_DEG = 0.2


def trunk_tilt_max(max_deg: float) -> PathConstraint:
    """The trunk's tilt from the vertical (the angle between its z axis and the world's, pitch and roll
    together) at most ``max_deg`` deg throughout the step: cos(tilt) = R_trunk[2, 2] >= cos(max_deg).
    Not in the paper, whose spline optima kept the trunk near upright; without it this robot's cheapest
    gaits B lean the trunk (about 70 % of the mass) 45-58 deg forward (README, Findings). Scaled per 0.01
    of cos(tilt); the NLP imposes it :data:`TRUNK_TILT_BACKOFF_DEG` (or half the bound, if smaller) inside,
    the verification the bound itself."""
    lim = math.cos(math.radians(max_deg))
    inner = math.cos(math.radians(max_deg - min(TRUNK_TILT_BACKOFF_DEG, max_deg / 2)))
    return PathConstraint("trunk_tilt", lambda c: c.rotation("trunk_center")[2, 2], lim, np.inf, 0.01,
                          doc=f"trunk tilt <= {max_deg:g} deg", margin=inner - lim, check="trunk_tilt",
                          params={"max_deg": float(max_deg)})


# ----------------------------------------------------------------------------- events ----------------
def landing_flat() -> EventConstraint:
    """The swing foot lands flat: sole height 0 and its z axis vertical (m, -)."""

    def fn(e):
        R = e.rotation("sw_sole")
        return ca.vertcat(e.position("sw_sole")[2], R[0, 2], R[1, 2])

    return EventConstraint("landing_flat", fn, 0.0, 0.0, np.array([0.01, 0.01, 0.01]), doc="swing foot flat at T", check="landing_flat")


def landing_approach() -> EventConstraint:
    """The swing foot reaches the ground from above: pre-impact vertical velocity of its sole corners
    <= 0 (m/s). Without it a corner can come up from below the ground just before landing, between the
    last collocation points."""
    return EventConstraint("landing_approach",
                           lambda e: ca.vertcat(*[e.dyn.velocity(f)(e.q_end, e.v_end)[0][2] for f in SWING_CORNERS]),
                           -np.inf, 0.0, 0.01, doc="swing foot lands from above", check="landing_approach")


def step_progression(p, R):
    """The distance d walked per step (m), from the landing toe's position p (3,) and the landing sole's
    rotation R (3, 3), both in the stance toe's frame (CasADi).

    The cycle is two steps, the second the mirror image S = diag(1, -1, 1) of the first in the landing
    foot's frame, so its toe lands at D = p + R S p, and d = |D_xy| / 2. With the foot landing flat
    (``landing_flat``) R is a yaw psi: D = (x (1 + c) + s y, y (1 - c) + s x) with c, s = cos psi,
    sin psi, and the two steps' yaws cancel (the cycle is a pure translation). Without twist d = x, the
    paper's step length; with the landing foot twisted, x alone overstates the progression (a -25 deg
    twist and a 0.365 m wide step made a gait with x = 0.151 m per step walk 0.068 m per step)."""
    D = p + R @ ca.DM(np.diag([1.0, -1.0, 1.0])) @ p
    return ca.sqrt(D[0] ** 2 + D[1] ** 2) / 2


def step_speed() -> EventConstraint:
    """Average speed v = d / T, d the distance walked per step (:func:`step_progression`, m)."""
    return EventConstraint("speed", lambda e: step_progression(e.position("sw_toe"), e.rotation("sw_sole"))
                           - e.speed * e.T, 0.0, 0.0, 0.01, doc="d = v T", check="speed")


def impact_equations(biped) -> EventConstraint:
    """Rigid inelastic impact (12): M (V+ - V-) = J' I and J V+ = 0 (N.s and m/s)."""
    mg = _mg(biped)
    scale = np.concatenate([np.full(biped.dims.nv_float, 0.1 * mg * 0.05), np.full(6, 0.01)])
    return EventConstraint("impact", lambda e: e.dyn.impact_residual(e.q_end, e.v_end, e.V_plus, e.impulse),
                           0.0, 0.0, scale, doc="impact model (12)", check="impact")


def impulse_validity(biped) -> EventConstraint:
    """Impulse on the landing foot: I_z >= 0 and inside the friction cone (N.s), the cone smoothed on
    the safe side by 1e-3 N.s (see :func:`gaitopt.dynamics.symbolic.friction_cone`)."""
    from gaitopt.dynamics.symbolic import friction_cone

    mu = biped.friction

    def fn(e):
        I = e.impulse
        return ca.vertcat(I[2], friction_cone(I[0], I[1], I[2], mu, 1e-3))

    return EventConstraint("impulse", fn, 0.0, np.inf, np.array([1.0, 1.0]), doc="I_z >= 0, friction cone", check="impulse")


#: the rear foot's takeoff in elastic mode: its violation costs this much (J_REF per 0.01 m/s) in the NLP
#: instead of being forbidden. An exact penalty (same optimum) while the weight exceeds the row's
#: multiplier: 0.44 at the calibrated gait A's optimum at 1 m/s (README, "What drives the calibrated
#: optimum"). Why: as a hard constraint it made the cold solves crawl -- its multipliers grew to 1e11
#: while the iterates were still infeasible, with mu stuck at 0.1, Hessian regularisation in 80-90 % of
#: the iterations and the primal steps cut short (gait A at 1 m/s, N = 8: 365 iterations, 165 s; elastic,
#: with mu_init 0.01: 140 iterations, 8 s, the same optimum J 2458.01). The verification checks it exactly.
REAR_TAKEOFF_ELASTIC = 1.0


def rear_foot_takeoff(frames=STANCE_CORNERS, elastic: float | None = REAR_TAKEOFF_ELASTIC) -> EventConstraint:
    """The rear (old stance) foot leaves the ground after the impact: vertical post-impact velocity of
    its sole points on the ground (``frames``: the four corners after a flat phase, the toe corners
    after a toe phase) >= 0 (m/s). ``elastic``: see REAR_TAKEOFF_ELASTIC (None: a hard constraint)."""
    frames = tuple(frames)
    return EventConstraint("rear_takeoff",
                           lambda e: ca.vertcat(*[e.post_impact_velocity(f)[2] for f in frames]),
                           0.0, np.inf, 0.01, doc="rear foot does not push into the ground", check="rear_takeoff",
                           params={"frames": frames}, elastic=elastic)


def landing_at_rest() -> EventConstraint:
    """Impactless landing: the swing sole's linear and angular velocity are zero just before it touches
    the ground (m/s, rad/s), so that the impact map gives a zero impulse and V+ = V- (the paper's
    impactless gaits, Fig. 9)."""

    def fn(e):
        lin, ang = e.dyn.velocity("sw_sole")(e.q_end, e.v_end)
        return ca.vertcat(lin, ang)

    return EventConstraint("landing_at_rest", fn, 0.0, 0.0, 0.01, doc="swing foot at rest at landing (no impact)", check="landing_at_rest")


def final_toe_angle(lo: float, hi: float) -> EventConstraint:
    """The toe angle at the impact within [lo, hi] (rad): the paper's [5, 45] deg."""
    return EventConstraint("final_toe_angle", lambda e: e.q_end[0], lo, hi, 0.01,
                           doc=f"final toe angle in [{np.degrees(lo):.1f}, {np.degrees(hi):.1f}] deg", check="final_toe_angle")


def periodicity() -> EventConstraint:
    """Relabeled post-impact state = initial state, q1..q14 and their rates (15)-(17). The toe
    coordinate of the next step is zero by construction (the new stance foot is flat)."""

    def fn(e):
        qn, vn = e.dyn.relabel(e.q_end, e.v_plus_chain)
        return ca.vertcat(qn[1:] - e.q_start[1:], vn[1:] - e.v_start[1:])

    return EventConstraint("periodicity", fn, 0.0, 0.0, 0.01, doc="cyclic gait, legs swap roles", check="periodicity")


def trunk_roll_zero() -> EventConstraint:
    """Trunk frontal inclination zero at the double support (the paper's choice, Section III-A2)."""
    return EventConstraint("trunk_roll_zero", lambda e: e.rotation("trunk_center")[2, 1], 0.0, 0.0, 0.01,
                           doc="trunk roll = 0 at impact", check="trunk_roll_zero")


def step_width_max(width: float) -> EventConstraint:
    """Step width at most ``width``: the landing toe's lateral distance from the stance toe (m). Not in
    the paper; without it the reconstructed robot spreads its legs (see the README)."""
    return EventConstraint("step_width", lambda e: e.position("sw_toe")[1], -np.inf, width, 0.01,
                           doc=f"step width <= {width} m", check="step_width")


def impulse_share_max(biped, share: float) -> EventConstraint:
    """Optional: the landing's vertical impulse I_z <= share m g T (N.s). The paper's mean vertical ground
    force, 400.5 N "coherent with the weight" m g = 399.8 N (Section V-A), leaves the impact almost no
    share of the weight's momentum over a step."""
    mg = _mg(biped)
    return EventConstraint("impulse_share", lambda e: e.impulse[2] - share * mg * e.T, -np.inf, 0.0, 1.0,
                           doc=f"vertical impulse <= {share:g} m g T", check="impulse_share",
                           params={"share": float(share)})


# ----------------------------------------------------------------------------- costs -----------------
def torque_squared() -> CostTerm:
    """Gamma' Gamma over the motorised joints (N^2.m^2), eq. (34) once divided by d."""
    return CostTerm("torque_squared", lambda c: ca.sumsqr(c.tau[1:]), doc="(1/d) int Gamma'Gamma dt (34)", check="torque_squared")


def torque_rate(time_constant: float, between: bool = False) -> RateCost:
    """The rate of the motorised joints' torques, penalised with weight time_constant^2 (s^2): the NLP
    minimises J + (t_c^2 / d) int ||dGamma/dt||^2 dt. Off by default; it damps the torques' chattering
    at the mesh's frequency (their total variation several times their range, in directions the cost
    hardly sees) at the price of a little J. ``between``: the rate also through each interval's quarter
    points (:class:`~gaitopt.problem.terms.RateCost`)."""
    where = ", knots, midpoints and quarter points" if between else ""
    return RateCost("torque_rate", lambda c: c.tau[1:], float(time_constant) ** 2,
                    doc=f"(t_c^2/d) int ||dGamma/dt||^2 dt, t_c = {time_constant:g} s{where}", between=bool(between))
