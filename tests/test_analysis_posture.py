"""gaitopt.analysis.posture: the trunk's pitch, roll and tilt, on poses whose answer is known and on a
committed optimum against the verification's own trunk tilt check."""

import math

import numpy as np
import pytest

from gaitopt.analysis.posture import trunk_axes, trunk_posture
from gaitopt.provenance import repo_root
from gaitopt.result import ResultFile
from gaitopt.robot.model import default_params_path, load_biped


@pytest.fixture(scope="module")
def biped():
    return load_biped(default_params_path())


def test_a_stance_ankle_rotation_tilts_the_whole_upright_robot_by_its_angle(biped):
    names = list(biped.joint_names)
    Q = np.zeros((3, biped.chain.nq))
    Q[1, names.index("st_ankle_pitch")] = 0.3  # the straight robot (q = 0) rotated about the ankle's y axis
    Q[2, names.index("st_ankle_roll")] = 0.2
    z = trunk_axes(biped, Q)
    assert z[0] == pytest.approx([0.0, 0.0, 1.0], abs=1e-12)
    assert z[1] == pytest.approx([math.sin(0.3), 0.0, math.cos(0.3)], abs=1e-12)  # forward
    assert z[2] == pytest.approx([0.0, -math.sin(0.2), math.cos(0.2)], abs=1e-12)  # to the right


def test_the_posture_of_a_committed_gait_b(biped):
    rf = ResultFile.load(repo_root() / "results" / "gait_B_1.00.json")
    p = trunk_posture(rf, biped)
    z = trunk_axes(biped, rf.trajectory.q)
    tilt = np.degrees(np.arccos(z[:, 2]))
    assert p.max_tilt == pytest.approx(tilt.max(), abs=1e-9)
    assert p.pitch[0] <= p.pitch[1] and p.roll[0] <= p.roll[1]
    # the tilt is at least each of its projections' angles
    assert p.max_tilt >= max(abs(v) for v in (*p.pitch, *p.roll)) - 1e-9
    assert "tilt at most" in p.line()
