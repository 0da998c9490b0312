"""Tests for gaitopt.analysis.sensitivity: the envelope theorem's dJ*/dp agrees with a central difference
of re-solved optima (coarse mesh, one shared base solve)."""

import numpy as np
import pytest

from gaitopt.analysis.sensitivity import (Parameter, active_inequalities, base_point, envelope_derivative,
                                          lagrangian)
from gaitopt.analysis.variants import variant_biped
from gaitopt.problem.gait import gait_a
from gaitopt.provenance import problems_dir
from gaitopt.robot.model import load_biped
from gaitopt.solve.pipeline import Schedule, solve_gait

NODES = 8
#: the anthropometric robot: its cold solve at N = 8 converges in about 250 iterations; the numbers
#: below were measured on it
BASE = problems_dir() / "hydroid-anthropometric" / "hydroid-anthropometric.toml"


def make(biped):
    return gait_a(1.0, biped=biped)


@pytest.fixture(scope="module")
def solved():
    biped = load_biped(BASE)
    cold = solve_gait(make(biped), Schedule(nodes=NODES, starts=1))
    # the cold stage solves the elastic problem (the rear takeoff relaxed, gaitopt.solve.stage); the
    # envelope is of the problem itself, so the base is its warm re-solve, like the perturbed ones below
    out = solve_gait(make(biped), Schedule(nodes=NODES), guess=cold)
    assert out.status.value == "optimal"
    return biped, out, base_point(out, make, biped)


def test_lagrangian_at_the_optimum_is_the_cost(solved):
    _, out, pt = solved
    # complementarity: the multiplier terms vanish at a KKT point (Ipopt tol 1e-8 on the scaled NLP)
    assert pt.lagrangian == pytest.approx(out.final.result.cost, rel=1e-4)
    assert pt.stationarity < 1e-4  # lam_x of variables away from their bounds


@pytest.mark.parametrize("parameter", [
    Parameter.of("bodies.thigh.mass", "kg"),        # enters the dynamics (the trunk compensates)
    Parameter.symmetric_range("hip_yaw"),            # enters bounds only: variable bounds and a path term
], ids=lambda p: p.name)
def test_envelope_agrees_with_resolved_optima(solved, parameter, tmp_path):
    biped, out, pt = solved
    p, dJ = envelope_derivative(pt, out, make, BASE, parameter)
    # J*(p) is smooth only between changes of the active set: with h = 1 % the re-solved hip yaw
    # difference gave -360.5 against the envelope's -438.8 (a limit turns inactive within 1 %); 0.2 %
    h = 0.002 * abs(p)
    J = []
    for sign in (1.0, -1.0):
        b = variant_biped(BASE, parameter.changes(p + sign * h), tmp_path, tag=f"s{sign:+.0f}")
        o = solve_gait(make(b), Schedule(nodes=NODES), guess=out)
        assert o.final.result.success
        J.append(o.final.result.cost)
    fd = (J[0] - J[1]) / (2 * h)
    assert abs(dJ) > 1.0, "a parameter that matters"
    # measured (N = 8, h = 0.2 %): thigh mass 31.0476 vs 31.0478, hip yaw range -438.797 vs -438.795
    # (relative errors 5e-6, 3e-6)
    assert dJ == pytest.approx(fd, rel=2e-3)


def test_inactive_limit_has_no_sensitivity(solved):
    _, out, pt = solved
    # hip yaw torques stay far below their 78 N.m limit
    p, dJ = envelope_derivative(pt, out, make, BASE, Parameter.of("joints.hip_yaw.torque", "N.m"))
    assert abs(p * dJ) < 1e-6 * pt.cost


def test_same_robot_gives_the_same_lagrangian(solved):
    from gaitopt.transcription.hermite_simpson import HermiteSimpson
    from gaitopt.transcription.nlp import transcribe

    biped, _, pt = solved
    tp = transcribe(make(biped), HermiteSimpson(NODES), elastic=False)
    assert lagrangian(tp, pt.x, pt.lam_g, pt.lam_x) == pytest.approx(pt.lagrangian, rel=1e-12)


def test_active_inequalities_name_the_yaw_limits(solved):
    biped, _, pt = solved
    labels = [label for label, price, n in active_inequalities(pt, biped)]
    assert any("hip_yaw" in s for s in labels) and any("ankle_twist" in s for s in labels)
    assert not any("torque" in s for s in labels)  # no torque limit is active on this optimum
    assert all(np.isfinite(price) and price > 0 for _, price, _ in active_inequalities(pt, biped))
