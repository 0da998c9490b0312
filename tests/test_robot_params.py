"""Tests for gaitopt.robot.params: the Hydroid parameter file and the validation of bad files."""

import re
import shutil

import pytest

from gaitopt import cli
from gaitopt.cli import main
from gaitopt.errors import InputError
from gaitopt.provenance import problems_dir
from gaitopt.robot.params import BODY_KINDS, JOINT_KINDS, load_params

#: the calibrated Hydroid (the users' default robot; the suite's default is the anthropometric one)
HYDROID = problems_dir() / "hydroid" / "hydroid.toml"


def test_hydroid_loads_and_masses_sum_to_paper_total():
    p = load_params(HYDROID)
    assert p.name == "hydroid"
    assert set(p.bodies) == set(BODY_KINDS) and set(p.joints) == set(JOINT_KINDS)
    b = p.bodies
    total = 2 * (b["foot"].mass.value + b["shank"].mass.value + b["thigh"].mass.value) + b["trunk"].mass.value
    assert total == pytest.approx(40.75, abs=1e-9)
    assert p.total_mass == pytest.approx(40.75, abs=1e-9)
    assert p.robot["total_mass"].value == 40.75
    assert p.gravity == 9.81 and p.friction == 0.75
    assert not p.joints["toe"].actuated
    assert all(p.joints[j].actuated for j in JOINT_KINDS[1:])


def test_every_number_has_a_unit_and_a_source():
    p = load_params(HYDROID)
    entries = list(p.all_params())
    # 4 robot + 4 foot + 1 pelvis + 3 segments + (3 foot + 3 x 4 others) body + 8 joints x 4
    assert len(entries) == 12 + 15 + 32
    for name, prm in entries:
        assert prm.source.strip(), name
        assert prm.unit.strip(), name
        assert re.match(r"(paper text|anthropometric|assumed|calibrated)", prm.source), (name, prm.source)


def _copy(tmp_path):
    dst = tmp_path / "robot.toml"
    shutil.copy(HYDROID, dst)
    return dst


def _edit(path, pattern, repl, count=1):
    text = path.read_text()
    new, n = re.subn(pattern, repl, text, count=count, flags=re.MULTILINE)
    assert n == count, f"pattern {pattern!r} not found"
    path.write_text(new)


def _message(path) -> str:
    with pytest.raises(InputError) as exc:
        load_params(path)
    msg = str(exc.value)
    assert "\n" not in msg, msg
    return msg


@pytest.mark.parametrize("body", BODY_KINDS)
def test_missing_body_mass_names_the_field(tmp_path, body):
    path = _copy(tmp_path)
    _edit(path, rf"(\[bodies\.{body}\]\n)mass = .*\n", r"\1")
    assert f"bodies.{body}.mass" in _message(path)


def test_negative_mass_names_the_field(tmp_path):
    path = _copy(tmp_path)
    _edit(path, r"(\[bodies\.thigh\]\nmass = \{ value = )([0-9.]+)", r"\g<1>-\g<2>")
    msg = _message(path)
    assert "bodies.thigh.mass" in msg and "> 0" in msg


def test_unknown_joint_names_it(tmp_path):
    path = _copy(tmp_path)
    path.write_text(path.read_text() + '\n[joints.elbow]\naxis = "y"\n'
                    'lower = { value = -1.0, unit = "rad", source = "assumed" }\n')
    msg = _message(path)
    assert "joints.elbow" in msg


def test_masses_not_summing_to_total_is_reported(tmp_path):
    path = _copy(tmp_path)
    _edit(path, r"(total_mass = \{ value = )40\.75", r"\g<1>41.75")
    msg = _message(path)
    assert "robot.total_mass" in msg and "40.7500" in msg


def test_missing_provenance_names_the_field(tmp_path):
    path = _copy(tmp_path)
    _edit(path, r'(\[joints\.knee\]\n(?:.*\n)*?torque = \{ value = 157\.0, unit = "N\.m"), source = "[^"]*"',
          r"\1")
    assert "joints.knee.torque.source" in _message(path)


def test_bad_toml_and_missing_file(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[robot\nname = 1\n")
    assert "invalid TOML" in _message(path)
    assert "cannot read" in _message(tmp_path / "absent.toml")


def test_cli_model_bad_file_exits_2_with_one_line(tmp_path, capsys):
    path = _copy(tmp_path)
    _edit(path, r"(\[bodies\.shank\]\n)mass = .*\n", r"\1")
    assert cli.main(["model", "--robot", str(path)]) == 2
    cap = capsys.readouterr()
    assert cap.err.count("\n") == 1 and cap.err.startswith("gaitopt: error: ")
    assert "bodies.shank.mass" in cap.err
    assert cap.out == ""


def test_cli_model_valid_params_without_urdf_exits_2(tmp_path, capsys):
    path = _copy(tmp_path)  # valid parameters, but no generated URDF beside them
    assert cli.main(["model", "--robot", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "robot.urdf missing" in err


# --- issue 18, cause 2: physically impossible robots are refused when the file is loaded ---------------

def _with_urdf(path):
    """Write the URDF beside ``path`` if its parameters load (as scripts/generate_urdf.py would): the
    commands then fail on the parameters themselves, not on a missing URDF."""
    from gaitopt.robot.urdf import generate_urdf

    try:
        path.with_suffix(".urdf").write_text(generate_urdf(load_params(path)))
    except InputError:
        pass
    return path


#: (edits of the calibrated Hydroid's file, keys one of which the message must name)
IMPOSSIBLE = {
    "shank of 1e300 m": ([(r"(shank_length = \{ value = )[0-9.]+", r"\g<1>1e300")], ["segments.shank_length"]),
    "trunk of 1e308 kg": ([(r"(\[bodies\.trunk\]\nmass = \{ value = )[0-9.]+", r"\g<1>1e308"),
                           (r"(total_mass = \{ value = )[0-9.]+", r"\g<1>1e308")],
                          ["bodies.trunk.mass", "robot.total_mass"]),
    "I_zz > I_xx + I_yy": ([(r"(\[bodies\.trunk\]\n(?:.*\n)*?gyration_longitudinal = \{ value = )[0-9.]+", r"\g<1>0.75")],
                           ["bodies.trunk.gyration_longitudinal"]),
    "I_xx > I_yy + I_zz (foot)": ([(r"(\[bodies\.foot\]\n(?:.*\n)*?gyration_longitudinal = \{ value = )[0-9.]+",
                                    r"\g<1>0.68")], ["bodies.foot.gyration_longitudinal"]),
    "friction 1e6": ([(r"(friction = \{ value = )[0-9.]+", r"\g<1>1e6")], ["robot.friction"]),
    "knee torque 1e30 N.m": ([(r"(\[joints\.knee\]\n(?:.*\n)*?torque = \{ value = )[0-9.]+", r"\g<1>1e30")],
                             ["joints.knee.torque"]),
    "hip spacing 1e-9 m": ([(r"(hip_spacing = \{ value = )[0-9.]+", r"\g<1>1e-9")], ["pelvis.hip_spacing"]),
    "gravity 1e10": ([(r"(gravity = \{ value = )[0-9.]+", r"\g<1>1e10")], ["robot.gravity"]),
}


@pytest.mark.parametrize("case", IMPOSSIBLE)
def test_physically_impossible_robot_is_refused_on_load(tmp_path, capsys, monkeypatch, case):
    """Before: a 1e300 m shank loaded (then an OverflowError traceback from `gaitopt model`), a 1e308 kg
    trunk loaded (m g = inf N, a CasADi traceback in the solve), a trunk with I_zz > I_xx + I_yy loaded and
    solved "optimal"."""
    import gaitopt.solve.pipeline as pipeline

    edits, keys = IMPOSSIBLE[case]
    path = _copy(tmp_path)
    for pattern, repl in edits:
        _edit(path, pattern, repl)
    _with_urdf(path)
    msg = _message(path)
    assert any(k in msg for k in keys), msg
    monkeypatch.setattr(pipeline, "solve_gait", lambda *a, **k: pytest.fail("the solve started"))
    for argv in (["model", "--robot", str(path)],
                 ["solve", "--robot", str(path), "--speed", "1.0", "--out", str(tmp_path / "r.json")]):
        assert cli.main(argv) == 2
        err = capsys.readouterr().err
        assert err.startswith("gaitopt: error: ") and err.count("\n") == 1 and any(k in err for k in keys), err
    assert not (tmp_path / "r.json").exists()


def test_inertia_on_the_triangle_inequality_is_accepted(tmp_path):
    """The bound itself is physical: a body whose longitudinal radius of gyration is sqrt(2) times the
    transverse one (I_zz = I_xx + I_yy, a flat disc) loads; 0.1 % more does not."""
    import math

    path = _copy(tmp_path)
    trunk = r"(\[bodies\.trunk\]\n(?:.*\n)*?gyration_{} = \{{ value = )[0-9.]+"
    _edit(path, trunk.format("transverse"), r"\g<1>0.5")
    _edit(path, trunk.format("longitudinal"), rf"\g<1>{math.sqrt(2) * 0.5!r}")
    p = load_params(path)
    ixx, iyy, izz = p.principal_moments("trunk")
    assert izz == pytest.approx(ixx + iyy, rel=1e-12)
    _edit(path, trunk.format("longitudinal"), rf"\g<1>{math.sqrt(2) * 0.5 * 1.001!r}")
    assert "triangle inequality" in _message(path)


def test_principal_moments_are_the_urdf_inertias():
    """The moments checked on load are the ones the URDF carries (Pinocchio reads them back)."""
    import numpy as np

    from gaitopt.robot.model import load_biped

    biped = load_biped(HYDROID)
    p = biped.params
    for joint, kind in (("toe", "foot"), ("st_ankle_pitch", "shank"), ("st_knee", "thigh"), ("st_hip_yaw", "trunk")):
        inertia = np.asarray(biped.chain.inertias[biped.chain.getJointId(joint)].inertia)
        assert np.allclose(np.diag(inertia), p.principal_moments(kind), rtol=1e-10, atol=0), kind


def _params_copy(tmp_path, old=None, new=None):
    from gaitopt.robot.model import default_params_path

    text = default_params_path().read_text(encoding="utf-8")
    if old is not None:
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    path = tmp_path / "robot.toml"
    path.write_text(text, encoding="utf-8")
    return path


def test_non_utf8_parameter_file_is_bad_input(tmp_path, capsys, one_line_error):
    """Before: a UnicodeDecodeError traceback (exit 1) from load_params and from ``gaitopt model``."""
    from gaitopt.robot.params import load_params

    path = _params_copy(tmp_path)
    path.write_bytes(path.read_bytes().replace("Winter".encode(), "W\xe9nter".encode("latin-1"), 1))
    with pytest.raises(InputError, match="not a UTF-8 text file") as err:
        load_params(path)
    assert "\n" not in str(err.value)
    assert main(["model", "--robot", str(path)]) == 2
    assert "not a UTF-8 text file" in one_line_error()


@pytest.mark.parametrize("old, new, needle", [
    ("com_fraction = { value = 0.626,", "com_fraction = { value = 5.0,", "bodies.trunk.com_fraction"),
    ("com_fraction = { value = 0.626,", "com_fraction = { value = -0.1,", "bodies.trunk.com_fraction"),
    ("gyration_transverse = { value = 0.323,", "gyration_transverse = { value = 3.23,",
     "bodies.thigh.gyration_transverse"),
    ("ankle_to_heel = { value = 0.045,", "ankle_to_heel = { value = 0.2,", "foot.ankle_to_heel"),
    ('lower = { value = -0.10, unit = "rad", source = "assumed: +-5.7 deg; the paper',
     'lower = { value = -10.0, unit = "rad", source = "assumed: +-5.7 deg; the paper', "joints.ankle_twist.lower"),
    ("[joints.ankle_twist]\naxis = \"z\"", "[joints.ankle_twist]\naxis = [\"z\"]", "joints.ankle_twist.axis"),
    ("total_mass = { value = 40.75,", "total_mass = { value = 1" + "0" * 400 + ",", "robot.total_mass"),
    ('name = "hydroid-anthropometric"', 'name = "<hydroid>"', "robot.name"),
])
def test_physical_ranges_and_types(tmp_path, old, new, needle):
    """Before: a com_fraction of 5.0 was accepted; an axis of ["z"] and an integer beyond the float
    range were TypeError and OverflowError tracebacks; a "<" in the name broke the URDF."""
    from gaitopt.robot.params import load_params

    with pytest.raises(InputError) as err:
        load_params(_params_copy(tmp_path, old, new))
    msg = str(err.value)
    assert needle in msg and "\n" not in msg and len(msg) < 300, msg
