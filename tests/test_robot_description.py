"""Tests for gaitopt.robot.description (and the mirror check of gaitopt.robot.mirror): the toy robot,
the G1 and Talos descriptions, and one test per bad input (one line, InputError, naming the key)."""

from __future__ import annotations

import importlib.metadata
import re

import numpy as np
import pytest

import toy_biped
from gaitopt.errors import InputError
from gaitopt.provenance import problems_dir
from gaitopt.robot.description import is_description, load_description
from gaitopt.robot.reroot import load_rerooted
from gaitopt.robot.reroot_summary import WIDTH, summary

try:
    ERD = importlib.metadata.distribution("example-robot-data")
except importlib.metadata.PackageNotFoundError:
    ERD = None
needs_erd = pytest.mark.skipif(ERD is None, reason="example-robot-data is not installed (pip install gaitopt[robots])")
G1 = problems_dir() / "g1" / "g1.toml"
TALOS = problems_dir() / "talos" / "talos.toml"


def _message(path) -> str:
    """The one-line InputError of loading (and re-rooting) the description at ``path``."""
    with pytest.raises(InputError) as exc:
        load_rerooted(path)
    msg = str(exc.value)
    assert "\n" not in msg, msg
    return msg


def _toy(tmp_path, urdf=(), toml=()):
    """The toy with text replacements (old, new) in its URDF and TOML (each must occur)."""
    u, t = toy_biped.urdf_text(), toy_biped.toml_text()
    for old, new in urdf:
        assert old in u, old
        u = u.replace(old, new)
    for old, new in toml:
        assert old in t, old
        t = t.replace(old, new)
    return toy_biped.write(tmp_path, u, t)


# --- the toy -----------------------------------------------------------------------------------------
def test_toy_description(tmp_path):
    d = load_description(toy_biped.write(tmp_path))
    assert d.name == "toy" and d.urdf == tmp_path / "toy.urdf"
    for side in ("left", "right"):
        leg = d.legs[side]
        assert leg.roles == ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")
        assert leg.joints == tuple(f"{side}_{r}" for r in leg.roles) and leg.foot == f"{side}_foot"
        s = leg.sole  # from the collision box: size (0.2, 0.1, 0.02) at (0.03, 0, -0.06)
        np.testing.assert_allclose([s.x_back, s.x_front, s.y_right, s.y_left, s.z], [-0.07, 0.13, -0.05, 0.05, -0.07],
                                   atol=1e-15)
        assert "<collision><box" in s.source and s.length == pytest.approx(0.2) and s.width == pytest.approx(0.1)
        vel = leg.limits[f"{side}_ankle_roll"]["velocity"]
        assert vel.value == 9.0 and vel.source == "test: the URDF says 0"  # the URDF's 0: supplied
        assert leg.limits[f"{side}_knee"]["effort"].source.startswith("URDF toy.urdf: <limit effort>")
    locked = {n: p.value for n, p in d.locked.items()}
    assert locked == {"left_toes_joint": 0.1, "right_toes_joint": 0.1, "waist_yaw": 0.2, "left_shoulder": 0.1,
                      "right_shoulder": 0.1, "neck": 0.3}
    q = d.locked_configuration()
    assert q[d.model.idx_qs[d.model.getJointId("waist_yaw")]] == 0.2
    for name, p in d.all_params():
        assert p.unit and p.source.strip(), name


def test_toy_summary(tmp_path):
    rb = load_rerooted(toy_biped.write(tmp_path))
    text = summary(rb)
    assert all(len(line) <= WIDTH for line in text.splitlines())
    for s in rb.joint_sources[1:]:
        assert re.search(rf"\b{s.chain}\s+{s.urdf}\s+{re.escape(f'{s.sign:+.0f}')}\s", text), s
    assert "stance leg = the URDF's right" in text and "limits.left_ankle_roll.velocity" in text


# --- bad input: one line naming the key ---------------------------------------------------------------
def test_a_joint_the_urdf_lacks(tmp_path):
    msg = _message(_toy(tmp_path, toml=[('knee = "left_knee"', 'knee = "left_kne"')]))
    assert msg == "legs.left.joints.knee: the URDF has no joint 'left_kne'"
    msg = _message(_toy(tmp_path, toml=[('neck = {', 'nose = {')]))
    assert msg == "locked.nose: the URDF has no joint 'nose'"
    msg = _message(_toy(tmp_path, toml=[("[limits.left_ankle_roll]", "[limits.left_ankle_rol]")]))
    assert msg == "limits.left_ankle_rol: the URDF has no joint 'left_ankle_rol'"


def test_a_leg_that_is_not_a_chain_from_the_pelvis_to_a_foot(tmp_path):
    swapped = 'hip_pitch = "left_hip_pitch", hip_roll = "left_hip_roll"'
    msg = _message(_toy(tmp_path, toml=[('hip_roll = "left_hip_roll", hip_pitch = "left_hip_pitch"', swapped)]))
    assert msg.startswith("legs.left.joints.hip_pitch: URDF joint left_hip_pitch hangs from left_hip_roll, "
                          "not left_hip_yaw (a leg is a chain from the pelvis to its foot"), msg
    msg = _message(_toy(tmp_path, toml=[('hip_yaw = "left_hip_yaw", ', '')]))  # starts below the pelvis
    assert msg.startswith("legs.left.joints.hip_roll: URDF joint left_hip_roll hangs from left_hip_yaw, not the root link pelvis")
    msg = _message(_toy(tmp_path, toml=[('knee = "left_knee"', 'knee = "right_knee"')]))
    assert msg.startswith("legs.left.joints.knee: URDF joint right_knee hangs from right_hip_pitch, not left_hip_pitch")
    msg = _message(_toy(tmp_path, toml=[('foot = "left_foot"', 'foot = "left_shank"')]))
    assert msg == "legs.left.foot: link left_shank is not carried by the leg's last joint left_ankle_roll"
    msg = _message(_toy(tmp_path, toml=[('foot = "left_foot"', 'foot = "left_hoof"')]))
    assert msg == "legs.left.foot: the URDF has no link 'left_hoof'"
    msg = _message(_toy(tmp_path, toml=[('hip_yaw = "right_hip_yaw"', 'hip_roll = "right_hip_yaw"'),
                                        ('hip_roll = "right_hip_roll"', 'hip_yaw = "right_hip_roll"')]))
    assert msg.startswith("legs.right.joints: roles hip_roll, hip_yaw, hip_pitch"), msg
    msg = _message(_toy(tmp_path, toml=[("[legs.right]\njoints = { hip_yaw = \"right_hip_yaw\", hip_roll = \"right_hip_roll\", "
                                         "hip_pitch = \"right_hip_pitch\", knee = \"right_knee\", ankle_pitch = "
                                         "\"right_ankle_pitch\", ankle_roll = \"right_ankle_roll\" }\nfoot = \"right_foot\"",
                                         "[legs.right]\njoints = { hip_yaw = \"left_hip_yaw\", hip_roll = \"left_hip_roll\", "
                                         "hip_pitch = \"left_hip_pitch\", knee = \"left_knee\", ankle_pitch = "
                                         "\"left_ankle_pitch\", ankle_roll = \"left_ankle_roll\" }\nfoot = \"left_foot\"")]))
    assert msg == "legs.right.joints: a URDF joint is in both legs"
    msg = _message(_toy(tmp_path, toml=[('hip_yaw = "left_hip_yaw"', 'hip_twist = "left_hip_yaw"')]))
    assert msg.startswith("legs.left.joints.hip_twist: unknown role")


def test_a_sole_that_does_not_enclose_the_foot_frame_origin(tmp_path):
    sole = 'foot = "left_foot"\nsole = { x = [0.01, 0.2], y = [-0.05, 0.05], z = -0.07, unit = "m", source = "test" }'
    msg = _message(_toy(tmp_path, toml=[('foot = "left_foot"', sole)]))
    assert msg == ("legs.left.sole: the rectangle x [0.01, 0.2] x y [-0.05, 0.05] m does not enclose the origin of "
                   "the foot frame left_foot")
    box = '<collision><origin xyz="0.03 0 -0.06"'  # both feet's boxes moved 0.1 m forward
    msg = _message(_toy(tmp_path, urdf=[(box, '<collision><origin xyz="0.13 0 -0.06"')]))
    assert msg.startswith("legs.left.sole: the rectangle x [0.03, 0.23]"), msg
    no_box = re.sub(r'<collision>.*?</collision>', '', toy_biped.urdf_text())
    msg = _message(toy_biped.write(tmp_path, no_box))
    assert msg == "legs.left.sole: missing (link left_foot has 0 collision boxes, not 1: give the sole)"


def test_a_locked_joint_outside_its_limits(tmp_path):
    msg = _message(_toy(tmp_path, toml=[('waist_yaw = { value = 0.2', 'waist_yaw = { value = 0.7')]))
    assert msg == "locked.waist_yaw: 0.7 rad is outside the URDF limits [-0.5, 0.5] of joint waist_yaw"
    msg = _message(_toy(tmp_path, toml=[('"*" = { value = 0.1', '"*" = { value = 0.7')]))
    assert msg == "locked.*: 0.7 rad is outside the URDF limits [-0.5, 0.5] of joint left_toes_joint"
    msg = _message(_toy(tmp_path, toml=[('waist_yaw = {', 'left_knee = {')]))
    assert msg == "locked.left_knee: URDF joint left_knee is a leg joint (legs.left.joints.knee)"
    msg = _message(_toy(tmp_path, toml=[('"*" = { value = 0.1, unit = "rad", source = "test" }\n', '')]))
    assert msg.startswith("locked.left_toes_joint: missing (URDF joint left_toes_joint is in no leg"), msg


def test_a_moving_body_with_no_inertia(tmp_path):
    urdf = re.sub(r'(<link name="left_hip2">)<inertial>.*?</inertial>', r'\1', toy_biped.urdf_text())
    msg = _message(toy_biped.write(tmp_path, urdf))
    assert msg == ("legs.left.joints.hip_roll: the body moved by URDF joint left_hip_roll (link left_hip2) has no "
                   "inertia (mass 0 kg)")


def test_a_missing_effort_or_velocity_limit(tmp_path):
    knee = 'effort="80" velocity="7.5"/></joint>'  # both knees (effort 40 + 10 len("knee"))
    msg = _message(_toy(tmp_path, urdf=[(knee, 'effort="0" velocity="7.5"/></joint>')]))
    assert msg == "limits.left_knee.effort: missing (URDF joint left_knee has no effort limit: give it with its source)"
    supplied = ('[locked]', '[limits.left_knee]\neffort = { value = 80.0, unit = "N.m", source = "test: datasheet" }\n'
                '[limits.right_knee]\neffort = { value = 80.0, unit = "N.m", source = "test: datasheet" }\n[locked]')
    rb = load_rerooted(_toy(tmp_path, urdf=[(knee, 'effort="0" velocity="7.5"/></joint>')], toml=[supplied]))
    assert rb.provenance["limits.left_knee.effort"].source == "test: datasheet"
    assert rb.limits.torque[rb.joint_names.index("sw_knee")] == 80.0
    no_supply = ('[limits.left_ankle_roll]\nvelocity = { value = 9.0, unit = "rad/s", source = "test: the URDF says 0" }\n', '')
    msg = _message(_toy(tmp_path, toml=[no_supply]))
    assert msg == ("limits.left_ankle_roll.velocity: missing (URDF joint left_ankle_roll has no velocity limit: "
                   "give it with its source)")


def test_legs_that_are_not_mirror_images(tmp_path):
    heavier = '<link name="right_thigh"><inertial><origin xyz="0.02 -0.01 -0.15" rpy="0 0 0"/><mass value="3.2"/>'
    msg = _message(_toy(tmp_path, urdf=[(heavier, heavier.replace("3.2", "3.3"))]))
    assert msg == ("legs.right.joints.hip_pitch: the legs are not mirror images: mass of the body moved by "
                   "right_hip_pitch (kg) 3.3, mirror of the left 3.2 (off by 0.1 kg > 1e-06)")
    # a stated, sourced tolerance accepts it; the kinematic checks stay at 1e-6
    wider = ('[locked]', '[mirror]\nmass = { value = 0.2, unit = "kg", source = "test" }\n[locked]')
    rb = load_rerooted(_toy(tmp_path, urdf=[(heavier, heavier.replace("3.2", "3.3"))], toml=[wider]))
    assert rb.asymmetry["legs.mass"] == pytest.approx(0.1)
    knee = '<origin xyz="-0.03 -0.004 -0.32"'
    msg = _message(_toy(tmp_path, urdf=[(knee, '<origin xyz="-0.031 -0.004 -0.32"')], toml=[wider]))
    # (pelvis coordinates: the knee origin is 1 mm off along the tilted hip_roll frame's x axis)
    assert re.fullmatch(r"legs\.right\.joints\.knee: the legs are not mirror images: joint right_knee origin \(m\) "
                        r"\[0\] \S+, mirror of the left \S+ \(off by 0\.000986 m > 1e-06\)", msg), msg
    msg = _message(_toy(tmp_path, urdf=[('lower="-1.2" upper="0.4"', 'lower="-1.3" upper="0.4"')]))
    assert msg == ("limits.right_hip_roll: the legs are not mirror images: range of right_hip_roll (rad) [0] -1.3, "
                   "mirror of the left -1.2 (off by 0.1 rad > 1e-06)")
    axis = '<axis xyz="0 0.28 0.96"/>'  # the left hip yaw turned about another axis
    msg = _message(_toy(tmp_path, urdf=[(axis, '<axis xyz="0 0.6 0.8"/>')]))
    assert msg.startswith("legs.right.joints.hip_yaw: the legs are not mirror images: joint right_hip_yaw axis"), msg


def test_bad_files(tmp_path):
    msg = _message(_toy(tmp_path, toml=[("[toe]", "[toes]\n[toe]")]))
    assert msg == "toes: unknown section in toy.toml"
    (tmp_path / "bad.toml").write_text("[robot\n")
    assert _message(tmp_path / "bad.toml").startswith(f"{tmp_path / 'bad.toml'}: invalid TOML")
    assert _message(tmp_path / "none.toml").startswith("cannot read biped description")
    msg = _message(_toy(tmp_path, toml=[('urdf = "toy.urdf"', 'urdf = { package = "no-such-robot-data", path = "a.urdf" }')]))
    assert msg == "biped.urdf: package 'no-such-robot-data' is not installed (pip install no-such-robot-data)"
    msg = _message(_toy(tmp_path, toml=[('urdf = "toy.urdf"', 'urdf = "nope.urdf"')]))
    assert msg == f"biped.urdf: no file {tmp_path / 'nope.urdf'}"
    msg = _message(_toy(tmp_path, toml=[('friction = { value = 0.7, unit = "-", source = "assumed" }',
                                         'friction = { value = 0.7, unit = "-" }')]))
    assert msg == "biped.friction.source: missing provenance (a non-empty string)"
    msg = _message(_toy(tmp_path, urdf=[('<link name="imu"/>', '<link name="st_toe"/>'),
                                        ('<child link="imu"/>', '<child link="st_toe"/>')]))
    assert msg == "biped.urdf: the URDF has a frame 'st_toe', a name the chain reserves"


# --- the G1 and Talos --------------------------------------------------------------------------------
@needs_erd
def test_g1_description():
    d = load_description(G1)
    hits = [f for f in ERD.files if str(f).endswith("robots/g1_description/urdf/g1_29dof_rev_1_0.urdf")]
    assert d.urdf == ERD.locate_file(hits[0]) and d.urdf_source.startswith(f"package example-robot-data {ERD.version}")
    assert d.legs["left"].roles == ("hip_pitch", "hip_roll", "hip_yaw", "knee", "ankle_pitch", "ankle_roll")
    assert len(d.locked) == 17 and all(p.value == 0.0 for p in d.locked.values())
    assert 20 <= len(G1.read_text().splitlines()) <= 40
    rb = load_rerooted(G1)
    assert rb.joint_names == ("toe", "st_ankle_roll", "st_ankle_pitch", "st_knee", "st_hip_yaw", "st_hip_roll",
                              "st_hip_pitch", "sw_hip_pitch", "sw_hip_roll", "sw_hip_yaw", "sw_knee", "sw_ankle_pitch",
                              "sw_ankle_roll")
    assert rb.mass == pytest.approx(33.34114202, abs=1e-9)
    assert (rb.foot_length, rb.foot_width) == pytest.approx((0.17, 0.05), abs=1e-15)
    # pitch -1, roll and yaw +1 (the Hydroid's pattern)
    np.testing.assert_array_equal(np.diag(np.fliplr(rb.relabel_matrix)), [1, -1, -1, 1, 1, -1, -1, 1, 1, -1, -1, 1])
    for name, p in rb.provenance.items():
        assert p.unit and p.source.strip(), name
    assert all(len(line) <= WIDTH for line in summary(rb).splitlines())


@needs_erd
def test_talos_description():
    d = load_description(TALOS)
    assert d.legs["right"].joints == tuple(f"leg_right_{i}_joint" for i in range(1, 7))
    assert len(d.locked) == 20
    assert 20 <= len(TALOS.read_text().splitlines()) <= 40
    rb = load_rerooted(TALOS)
    assert rb.nq == 13 and rb.mass == pytest.approx(90.272192, abs=1e-9)
    assert (rb.foot_length, rb.foot_width) == pytest.approx((0.195, 0.11), abs=1e-15)
    assert rb.asymmetry["legs.com"] == pytest.approx(4.2e-4, abs=1e-12)


@needs_erd
@pytest.mark.parametrize("path, first", [(G1, "legs.right.joints.knee: the legs are not mirror images: inertia of the "
                                               "body moved by right_knee_joint (kg.m^2) [0, 2] 4.49e-05, mirror of the "
                                               "left -4.49e-05"),
                                         (TALOS, "legs.right.joints.hip_yaw: the legs are not mirror images: centre of "
                                                 "mass of the body moved by leg_right_1_joint (m) [1]")], ids=["g1", "talos"])
def test_the_real_robots_are_refused_without_their_stated_inertia_tolerance(tmp_path, path, first):
    """The URDFs' leg inertias are not exact mirror images (see the descriptions' headers): without the
    [mirror] section the robot is refused, naming the first mismatch."""
    text, n = re.subn(r"\n\[mirror\]\n(?:[^\[\n].*\n)*", "\n", path.read_text())
    assert n == 1
    (tmp_path / path.name).write_text(text)
    assert _message(tmp_path / path.name).startswith(first)


def test_a_description_is_told_apart_from_a_parameter_file(tmp_path):
    """A description has [biped], a Hydroid parameter file [robot]: the existing robot-file tests
    (tests/test_robot_urdf.py collects the files with [robot]) do not take descriptions for them."""
    assert is_description(toy_biped.write(tmp_path))
    assert not is_description(problems_dir() / "hydroid" / "hydroid.toml")
    assert not is_description(tmp_path / "none.toml")
    for path in (G1, TALOS):
        assert is_description(path) and "\n[robot]" not in "\n" + path.read_text()


def test_bad_explicit_soles(tmp_path):
    good = 'sole = { x = [-0.07, 0.13], y = [-0.05, 0.05], z = -0.07, unit = "m", source = "test" }'
    for bad, want in ((good.replace("z = -0.07, ", ""), "legs.left.sole.z: expected a finite number (m), got None"),
                      (good.replace('unit = "m"', 'unit = "mm"'), "legs.left.sole.unit: expected 'm', got 'mm'"),
                      (good.replace(', source = "test"', ""), "legs.left.sole.source: missing provenance (a non-empty string)"),
                      (good.replace("[-0.07, 0.13]", "[0.13, -0.07]"),
                       "legs.left.sole.x: expected [min, max] in m with min < max, got [0.13, -0.07]")):
        assert _message(_toy(tmp_path, toml=[('foot = "left_foot"', 'foot = "left_foot"\n' + bad)])) == want
    rb = load_rerooted(_toy(tmp_path, toml=[(f'foot = "{s}_foot"', f'foot = "{s}_foot"\n' + good) for s in ("left", "right")]))
    assert rb.provenance["legs.left.sole.x_front"].value == 0.13 and rb.provenance["legs.left.sole.z"].source == "test"
