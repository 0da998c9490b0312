"""Robots as files: ``--robot PATH`` takes any parameter file, and a bad one (missing, a negative mass, an
unknown joint, a URDF that is not the file's generation) is refused with exit 2, one line, and no file
written. Tests use temporary copies of problems/hydroid/."""

import shutil

import pytest

from gaitopt import cli
from gaitopt.errors import InputError
from gaitopt.robot.model import default_params_path, load_biped, urdf_path_for
from gaitopt.robot.params import load_params
from gaitopt.robot.urdf import generate_urdf


@pytest.fixture
def robot_copy(tmp_path):
    """A copy of problems/hydroid/ (parameter file + URDF) in a temp dir; returns the .toml path."""
    src = default_params_path()
    dst = tmp_path / "robot" / src.name
    dst.parent.mkdir()
    shutil.copy(src, dst)
    shutil.copy(urdf_path_for(src), urdf_path_for(dst))
    return dst


def edit(path, old, new):
    text = path.read_text()
    assert text.count(old) == 1, old
    path.write_text(text.replace(old, new))


def run_solve(robot, tmp_path, capsys):
    out = tmp_path / "out.json"
    code = cli.main(["solve", "--gait", "A", "--speed", "1.0", "--nodes", "4", "--robot", str(robot),
                     "--out", str(out)])
    err = capsys.readouterr().err
    assert not out.exists(), "no result file on bad input"
    assert list(tmp_path.glob("*.json*")) == [] and list(tmp_path.glob(".out.json*")) == []
    return code, err


def assert_one_line_error(err, *words):
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("gaitopt: error: ")
    for w in words:
        assert w in lines[0], (w, lines[0])


def test_copy_loads(robot_copy):
    assert load_biped(robot_copy).mass == pytest.approx(40.75, abs=1e-9)


def test_missing_file(tmp_path, capsys):
    code, err = run_solve(tmp_path / "nope.toml", tmp_path, capsys)
    assert code == 2
    assert_one_line_error(err, "nope.toml")


def test_negative_mass(robot_copy, tmp_path, capsys):
    edit(robot_copy, 'mass = { value = 4.075,', 'mass = { value = -4.075,')
    code, err = run_solve(robot_copy, tmp_path, capsys)
    assert code == 2
    assert_one_line_error(err, "bodies.thigh.mass", "> 0")


def test_unknown_joint(robot_copy, tmp_path, capsys):
    with robot_copy.open("a") as f:
        f.write('\n[joints.elbow]\naxis = "y"\n')
    code, err = run_solve(robot_copy, tmp_path, capsys)
    assert code == 2
    assert_one_line_error(err, "joints.elbow", "unknown joint")


@pytest.mark.parametrize("old,new", [
    # the two cases: total mass edited (the URDF keeps 40.75 kg) and a segment length edited
    ('total_mass = { value = 40.75,', 'total_mass = { value = 50.75,'),
    ('shank_length = { value = 0.295,', 'shank_length = { value = 0.5,'),
], ids=["mass", "shank"])
def test_stale_urdf(robot_copy, tmp_path, capsys, old, new):
    edit(robot_copy, old, new)
    if "total_mass" in old:
        edit(robot_copy, 'mass = { value = 27.6285,', 'mass = { value = 37.6285,')
    load_params(robot_copy)  # the parameter file itself is valid
    code, err = run_solve(robot_copy, tmp_path, capsys)
    assert code == 2
    urdf = urdf_path_for(robot_copy)
    assert_one_line_error(err, str(urdf), str(robot_copy), "stale", "python scripts/generate_urdf.py")
    # the model command refuses it too
    assert cli.main(["model", "--robot", str(robot_copy)]) == 2
    assert_one_line_error(capsys.readouterr().err, "stale")
    # regenerating fixes it, and the model then has the edited values
    urdf.write_text(generate_urdf(load_params(robot_copy)))
    biped = load_biped(robot_copy)
    expected = 50.75 if "total_mass" in old else 40.75
    assert biped.mass == pytest.approx(expected, abs=1e-9)


def test_missing_urdf(robot_copy):
    urdf_path_for(robot_copy).unlink()
    with pytest.raises(InputError, match="missing: run `python scripts/generate_urdf.py"):
        load_biped(robot_copy)


def test_hand_edited_urdf_is_refused(robot_copy):
    urdf = urdf_path_for(robot_copy)
    urdf.write_text(urdf.read_text().replace('<mass value="4.075"/>', '<mass value="4.5"/>'))
    with pytest.raises(InputError, match="stale URDF"):
        load_biped(robot_copy)
