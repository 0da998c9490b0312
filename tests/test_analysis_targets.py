"""Tests for gaitopt.analysis.targets: the gait A target bands and the distance to them."""

import math

import pytest

from gaitopt.analysis.targets import GaitFeatures, gait_a_checks, gait_a_distance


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
