"""Tests for gaitopt.robot.urdf: the committed URDF is the generated one, and its geometry at q = 0."""

import numpy as np
import pinocchio as pin
import pytest

from gaitopt.provenance import problems_dir
from gaitopt.robot.model import ROBOT_ENV, check_urdf_current, default_params_path, load_biped, urdf_path_for
from gaitopt.robot.params import load_params
from gaitopt.robot.urdf import FOOT_POINTS, JOINT_NAMES, foot_points, generate_urdf, joint_limits

TOL = 1e-12


@pytest.fixture(scope="module")
def biped():
    return load_biped(default_params_path())


def robot_files():
    """Every robot parameter file under problems/ (a TOML file with a [robot] section)."""
    files = sorted(f for f in problems_dir().glob("*/*.toml") if "\n[robot]" in "\n" + f.read_text())
    assert default_params_path() in files
    return files


@pytest.mark.parametrize("path", robot_files(), ids=lambda f: f.parent.name)
def test_committed_urdf_is_a_fresh_generation(path):
    params = load_params(path)
    urdf = urdf_path_for(params.path)
    assert urdf.exists(), f"run `python scripts/generate_urdf.py {path}` and commit {urdf}"
    fresh = generate_urdf(params).encode()
    assert urdf.read_bytes() == fresh, f"run `python scripts/generate_urdf.py {path}` and commit {urdf}"
    check_urdf_current(params, urdf)  # what load_biped checks: no error


def test_anthropometric_robot_is_the_first_reconstruction():
    """The second robot keeps the anthropometric values; its provenance says so."""
    path = problems_dir() / "hydroid-anthropometric" / "hydroid-anthropometric.toml"
    p = load_params(path)
    assert p.name == "hydroid-anthropometric"
    assert "anthropometric reconstruction" in path.read_text().split("[robot]")[0]
    assert p.total_mass == pytest.approx(40.75, abs=1e-9)
    assert p.bodies["thigh"].mass.source.startswith("anthropometric")
    assert load_biped(path).mass == pytest.approx(40.75, abs=1e-9)


def test_default_robot_is_the_calibrated_one(monkeypatch, tmp_path):
    """Without $GAITOPT_ROBOT the default robot is problems/hydroid/hydroid.toml, the calibrated
    reconstruction written by scripts/calibrate.py (issue 7): its changed values say so."""
    monkeypatch.delenv(ROBOT_ENV, raising=False)
    path = default_params_path()
    assert path == problems_dir() / "hydroid" / "hydroid.toml"
    p = load_params(path)
    assert p.name == "hydroid" and p.total_mass == pytest.approx(40.75, abs=1e-12)
    calibrated = {n for n, prm in p.all_params() if prm.source.startswith("calibrated: scripts/calibrate.py")}
    assert {"joints.knee.upper", "bodies.trunk.com_fraction", "bodies.trunk.mass"} <= calibrated
    assert "Written by scripts/calibrate.py" in path.read_text().split("[robot]")[0]
    assert load_biped(path).mass == pytest.approx(40.75, abs=1e-9)
    monkeypatch.setenv(ROBOT_ENV, str(tmp_path / "mine.toml"))
    assert default_params_path() == tmp_path / "mine.toml"


def test_generation_is_deterministic_and_tracks_parameters(tmp_path):
    params = load_params(default_params_path())
    assert generate_urdf(params) == generate_urdf(params)
    text = default_params_path().read_text().replace("value = 0.295", "value = 0.300")
    path = tmp_path / "hydroid.toml"
    path.write_text(text)
    assert generate_urdf(load_params(path)) != generate_urdf(params)


def test_chain_has_the_15_named_revolute_joints(biped):
    m = biped.chain
    assert m.njoints == 16 and m.nq == 15 and m.nv == 15
    assert tuple(m.names[1:]) == JOINT_NAMES
    assert len(JOINT_NAMES) == 15 and JOINT_NAMES[0] == "toe"
    assert all(m.joints[i].shortname() in ("JointModelRX", "JointModelRY", "JointModelRZ")
               for i in range(1, m.njoints))
    assert [m.parents[i] for i in range(1, m.njoints)] == list(range(15)), "a single serial chain"
    assert m.inertias[1].mass > 0  # toe joint carries the stance foot


def test_chain_limits_follow_the_parameters(biped):
    p = biped.params
    m = biped.chain
    for k, name in enumerate(JOINT_NAMES):
        lo, hi = joint_limits(p, name)
        assert m.lowerPositionLimit[k] == pytest.approx(lo, abs=1e-12)
        assert m.upperPositionLimit[k] == pytest.approx(hi, abs=1e-12)
    # a pitch joint of the swing leg has the negated, reversed interval of its stance twin
    assert joint_limits(p, "sw_knee") == (-p.joints["knee"].upper.value, -p.joints["knee"].lower.value)
    assert joint_limits(p, "sw_hip_roll") == joint_limits(p, "st_hip_roll")


def test_total_mass_of_the_model(biped):
    assert biped.mass == pytest.approx(40.75, abs=1e-9)
    assert sum(I.mass for I in biped.floating.inertias) == pytest.approx(40.75, abs=1e-9)


def test_foot_frames_exist(biped):
    for model in (biped.chain, biped.floating):
        for side in ("st", "sw"):
            for pt in FOOT_POINTS:
                assert model.existFrame(f"{side}_{pt}"), f"{side}_{pt}"
        assert model.existFrame("trunk_center")


def test_geometry_at_q0(biped):
    m, d = biped.chain, biped.chain.createData()
    pin.framesForwardKinematics(m, d, np.zeros(15))
    p = biped.params
    w = biped.hip_spacing

    def pos(name):
        return d.oMf[m.getFrameId(name)].translation

    np.testing.assert_allclose(pos("st_toe"), [0.0, 0.0, 0.0], atol=TOL)
    np.testing.assert_allclose(pos("sw_toe"), [0.0, w, 0.0], atol=TOL)
    for side, y0 in (("st", 0.0), ("sw", w)):
        for name, (x, y, z) in foot_points(p).items():
            np.testing.assert_allclose(pos(f"{side}_{name}"), [x, y0 + y, 0.0], atol=TOL, err_msg=f"{side}_{name}")
        for c in ("fl", "fr", "bl", "br"):
            assert abs(pos(f"{side}_sole_{c}")[2]) <= TOL
    L, lw = p.foot_length, p.foot_width
    np.testing.assert_allclose(pos("st_heel"), [-L, 0.0, 0.0], atol=TOL)
    np.testing.assert_allclose(pos("st_sole_fl") - pos("st_sole_br"), [L, lw, 0.0], atol=TOL)
    # every frame is aligned with the world axes at q = 0
    for f in m.frames:
        np.testing.assert_allclose(d.oMf[m.getFrameId(f.name)].rotation, np.eye(3), atol=TOL)
    # standing straight: the hips are above the ankles at ankle + shank + thigh
    seg = p.segments
    hip_z = p.foot["ankle_height"].value + seg["shank_length"].value + seg["thigh_length"].value
    ankle_x = -(L - p.foot["ankle_to_heel"].value)
    np.testing.assert_allclose(d.oMi[m.getJointId("st_hip_pitch")].translation, [ankle_x, 0, hip_z], atol=TOL)
    np.testing.assert_allclose(d.oMi[m.getJointId("sw_hip_pitch")].translation, [ankle_x, w, hip_z], atol=TOL)
    np.testing.assert_allclose(pos("trunk_center"), [ankle_x, w / 2, hip_z], atol=TOL)
    # the whole-body CoM lies midway between the feet at q = 0 (left-right symmetric model)
    c = pin.centerOfMass(m, d, np.zeros(15))
    assert c[1] == pytest.approx(w / 2, abs=TOL)
