"""Tests for scripts/calibrate.py's search space (no solve): the Latin hypercube is stratified and every
corner of the documented ranges is a valid robot (the parameter loader's physical checks)."""


import numpy as np
import pytest

from gaitopt.analysis.variants import variant_biped, with_fixed_total
from gaitopt.robot.model import default_params_path
from gaitopt.robot.params import load_params


@pytest.fixture(scope="module")
def calibrate(script):
    return script("calibrate")


def test_every_range_has_a_source_and_is_ordered(calibrate):
    for name, lo, hi, source in calibrate.RANGES:
        assert lo < hi, name
        assert len(source) > 20, name


def test_latin_hypercube_is_stratified(calibrate):
    n = 7
    U = calibrate.latin_hypercube(n, np.random.default_rng(3))
    assert U.shape == (n, len(calibrate.RANGES))
    for col in U.T:
        assert sorted(np.floor(col * n).astype(int)) == list(range(n))


@pytest.mark.parametrize("corner", ["low", "high"])
def test_range_corners_are_valid_robots(calibrate, corner, tmp_path):
    sample = {k: (lo if corner == "low" else hi) for k, lo, hi, _ in calibrate.RANGES}
    ch = with_fixed_total(load_params(default_params_path()), calibrate.changes_of(sample))
    b = variant_biped(default_params_path(), ch, tmp_path, fixed_total=False)
    assert b.mass == pytest.approx(40.75, abs=1e-9)
    lim = dict(zip(b.joint_names, b.limits.upper))
    assert lim["st_hip_yaw"] == pytest.approx(sample["joints.hip_yaw.range"])
