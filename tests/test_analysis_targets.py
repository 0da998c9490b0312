"""Tests for gaitopt.analysis.targets: the gait A target bands and the distance to them."""

import math
from types import SimpleNamespace

import pytest

from gaitopt.analysis.targets import GaitFeatures, gait_a_checks, gait_a_distance, gait_b_checks


def features(**kw):
    base = dict(status="optimal", J=7090.0, T=0.39, step=0.39, width=0.2, twist_deg=6.5, impulse_share=0.0,
                hip_spacing=0.16)
    base.update(kw)
    return GaitFeatures(**base)


def test_the_paper_gait_meets_every_target_at_distance_zero():
    f = features()
    assert all(gait_a_checks(f).values())
    assert gait_a_distance(f) == 0.0


@pytest.mark.parametrize("change,target", [
    (dict(T=0.149, step=0.149), "T"), (dict(twist_deg=-25.0), "twist"), (dict(impulse_share=0.16), "impulse"),
    (dict(width=0.366), "narrow"), (dict(J=186.0), "J"), (dict(step=0.46), "step"),
])
def test_each_band(change, target):
    f = features(**change)
    checks = gait_a_checks(f)
    assert not checks[target]
    assert gait_a_distance(f) > 0


def test_band_edges_and_failed_solves():
    assert gait_a_checks(features(T=0.39 * 1.149, step=0.39 * 0.851, twist_deg=9.4, impulse_share=0.02,
                                  width=0.26, J=7090 * 1.49)) == dict.fromkeys(
        ["T", "step", "twist", "impulse", "narrow", "J"], True)
    assert gait_a_distance(features(status="verification_failed")) == math.inf
    # today's anthropometric optimum (README): far from the targets
    assert gait_a_distance(features(J=181.6, T=0.151, step=0.151, width=0.365, twist_deg=-25.0,
                                    impulse_share=0.16)) > 100


def paper_b(**kw):
    """The figures of a gait B result (the attributes gait_b_checks reads of a ResultFile)."""
    r = dict(cost=3356.6, durations={"flat": 0.18, "toe": 0.24}, step_length=0.42, toe_angle_deg=36.9)
    r.update(kw)
    return SimpleNamespace(**r)


def test_the_paper_gait_b_meets_every_target():
    assert all(gait_b_checks(paper_b(), 7090.0).values())


@pytest.mark.parametrize("change,target", [
    (dict(durations={"flat": 0.31, "toe": 0.24}), "T_f"), (dict(durations={"flat": 0.18, "toe": 0.035}), "T_r"),
    (dict(step_length=0.35), "step"), (dict(toe_angle_deg=5.0), "toe"), (dict(cost=1000.0), "J"),
])
def test_each_gait_b_band(change, target):
    assert not gait_b_checks(paper_b(**change), 7090.0)[target]


def test_gait_b_cost_ratio_band():
    """J_B / J_A within 0.1 of the paper's 0.47."""
    assert gait_b_checks(paper_b(), 3356.6 / 0.56)["ratio"] and gait_b_checks(paper_b(), 3356.6 / 0.38)["ratio"]
    assert not gait_b_checks(paper_b(), 3356.6 / 0.58)["ratio"]
    assert not gait_b_checks(paper_b(), 3356.6 / 0.36)["ratio"]


def test_features_of_a_result_file():
    from gaitopt.provenance import repo_root
    from gaitopt.result import ResultFile

    r = ResultFile.load(repo_root() / "results" / "hydroid-anthropometric" / "gait_A_1.00.json")
    f = GaitFeatures.of_result(r, 0.16)
    assert (f.status, f.J, f.T, f.width, f.impulse_share, f.hip_spacing) == (
        "optimal", r.cost, r.durations["flat"], abs(r.step_width), r.vertical_impulse_share, 0.16)
