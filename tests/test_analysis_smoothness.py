"""gaitopt.analysis.smoothness: total variation over range, on signals whose answer is known and on the
committed optima (every torque's TV is at least its range)."""

import numpy as np
import pytest

from gaitopt.analysis.smoothness import MAX_RATIO, result_torque_variation, torque_variation
from gaitopt.provenance import repo_root
from gaitopt.result import ResultFile

JOINTS = ("toe", "a", "b", "c", "d")


def test_known_signals():
    t = np.linspace(0.0, 1.0, 201)
    tau = np.column_stack([
        np.zeros_like(t),                      # the passive toe: left out
        np.sin(np.pi * t),                     # up and down once: TV = 2 range
        np.where(t < 0.5, -1.0, 3.0),          # one jump: TV = range
        np.full_like(t, 7.0),                  # constant: ratio 0
        np.where(np.arange(len(t)) % 2, 1.0, -1.0),  # chattering point to point: TV = 200 range
    ])
    tv = torque_variation(tau, JOINTS)
    assert tv.joints == JOINTS[1:]
    assert tv.ratio == pytest.approx([2.0, 1.0, 0.0, 200.0], rel=1e-12)
    assert tv.range == pytest.approx([1.0, 4.0, 0.0, 2.0], abs=1e-12)
    assert tv.worst(2) == [("d", pytest.approx(200.0)), ("a", pytest.approx(2.0))]
    assert tv.max_ratio == pytest.approx(200.0)


def test_bad_shapes_are_refused():
    with pytest.raises(ValueError, match="shape"):
        torque_variation(np.zeros((1, 5)), JOINTS)
    with pytest.raises(ValueError, match="shape"):
        torque_variation(np.zeros((10, 4)), JOINTS)


@pytest.mark.parametrize("name", ["gait_A_1.00.json", "gait_B_1.00.json"])
def test_committed_optima(name):
    rf = ResultFile.load(repo_root() / "results" / name)
    tv = result_torque_variation(rf)
    assert len(tv.joints) == len(rf.model.joint_names) - 1 and "toe" not in tv.joints
    moving = tv.range > 1e-6
    assert np.all(tv.ratio[moving] >= 1.0 - 1e-12)  # a torque's TV is at least its range
    assert MAX_RATIO == 4.0
