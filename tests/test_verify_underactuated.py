"""The passive toe's simulated drift (gaitopt.verify.underactuated) and its sensitivity to the robot's
parameters (gaitopt.analysis.drift), on the default robot with hand-made plans."""

import numpy as np
import pinocchio as pin
import pytest

from gaitopt.analysis.drift import drift_sensitivity
from gaitopt.problem import gait_a
from gaitopt.transcription.base import Trajectory
from gaitopt.verify.underactuated import toe_drift, toe_line_reach


@pytest.fixture(scope="module")
def biped():
    return gait_a(1.0).biped


def _still(q, T=0.05):
    """A plan that holds the posture q for T s in a flat and a toe phase."""

    def sampler(t):
        n = len(t)
        return np.tile(q, (n, 1)), np.zeros((n, q.size)), np.zeros((n, q.size))

    return Trajectory({"flat": 0.1, "toe": T}, sampler, np.array([0.0, 0.1, 0.1 + T]))


def test_reach_is_the_largest_frame_displacement_per_radian(biped):
    """toe_line_reach against central differences of every frame's position in q0, at seeded postures."""
    model, data = biped.chain, biped.chain.createData()
    rng = np.random.default_rng(7)
    for _ in range(3):
        q = rng.uniform(-0.4, 0.4, model.nq)
        r = toe_line_reach(model, data, q)
        e = np.zeros(model.nq)
        e[0] = 1e-6

        def frames(x):
            pin.framesForwardKinematics(model, data, x)
            return np.array([f.translation.copy() for f in data.oMf])

        fd = np.max(np.linalg.norm(frames(q + e) - frames(q - e), axis=1)) / 2e-6
        assert r == pytest.approx(fd, rel=1e-7)
        assert 0.3 < r < 2.0  # the robot's size, m


def test_a_toe_held_against_gravity_falls_and_displaces_by_reach_times_angle(biped):
    """Leaning forward on the toe with nothing holding it, the toe turns (the weight's moment): the
    displacement reported is the angle times the reach at the posture, to the reach's variation."""
    q = np.zeros(biped.chain.nq)
    q[4], q[11] = -0.3, 0.3
    d = toe_drift(biped, _still(q))
    assert d.max_angle > 1e-3 and d.max_displacement > 1e-3
    r = toe_line_reach(biped.chain, biped.chain.createData(), q)
    assert d.reach == pytest.approx(r, rel=1e-12)  # the plan holds one posture
    assert d.max_displacement == pytest.approx(d.max_angle * r, rel=1e-12)


def test_sensitivity_perturbs_each_massive_segment_and_zero_perturbation_is_the_plan(biped):
    q = np.zeros(biped.chain.nq)
    q[4], q[11] = -0.3, 0.3
    plan = _still(q)
    s0 = drift_sensitivity(biped, plan, mass_rel=0.0, com_shift=0.0)
    massive = [biped.chain.names[j] for j in range(1, biped.chain.njoints) if biped.chain.inertias[j].mass > 0]
    assert set(s0.mass) == set(s0.com) == set(massive)
    for d in list(s0.mass.values()) + list(s0.com.values()):
        assert d.max_angle == s0.plan.max_angle
    s = drift_sensitivity(biped, plan, mass_rel=0.05, com_shift=0.02)
    assert any(abs(s.mass[n].max_angle - s.plan.max_angle) > 1e-6 for n in massive)
    assert all(s.com[n].max_displacement >= 0.0 for n in massive)
    assert drift_sensitivity(biped, Trajectory({"flat": 0.1}, plan.sampler, np.array([0.0, 0.1]))) is None
