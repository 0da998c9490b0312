"""Tests for gaitopt.robot.summary (``gaitopt model``): a Hydroid parameter file, and a biped description
(the G1, which needs example-robot-data)."""


import pytest
from robots_extra import needs_erd

from gaitopt import cli
from gaitopt.provenance import problems_dir
from gaitopt.robot.params import load_params
from gaitopt.robot.summary import WIDTH
from gaitopt.robot.urdf import JOINT_NAMES

#: the robot whose numbers these tests check: the anthropometric reconstruction
ROBOT = problems_dir() / "hydroid-anthropometric" / "hydroid-anthropometric.toml"


@pytest.fixture(scope="module")
def output():
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        status = cli.main(["model", "--robot", str(ROBOT)])
    assert status == 0
    return buf.getvalue()


def test_fits_a_terminal_and_is_plain_text(output):
    lines = output.splitlines()
    assert len(lines) > 50
    assert max(len(line) for line in lines) <= WIDTH <= 110
    assert output.isascii() and "\t" not in output and "\x1b" not in output


def test_global_data(output):
    assert "Robot 'hydroid-anthropometric'" in output
    assert "40.75 kg (Pinocchio model), 40.75 kg declared" in output
    assert "9.81 m/s^2" in output and "mu = 0.75" in output
    assert "0.18 m x 0.08 m (length x width), ankle height 0.047 m" in output
    assert "hip spacing     0.16 m" in output
    assert "shank 0.295 m, thigh 0.294 m, trunk 0.346 m" in output


def test_bodies_and_joints(output):
    lines = output.splitlines()
    for body, mass in (("st_foot", "0.590875"), ("sw_shank", "1.894875"), ("st_thigh", "4.075000"),
                       ("trunk", "27.628500")):
        assert any(line.startswith(body + " ") and mass in line for line in lines), body
    rows = [line for line in lines if line[:2].strip().isdigit() and len(line.split()) == 10]
    assert [r.split()[1] for r in rows] == list(JOINT_NAMES)
    assert rows[0].split()[2] == "y" and rows[0].endswith("passive")
    assert all(r.endswith("actuated") for r in rows[1:])
    knee = next(r for r in rows if r.split()[1] == "sw_knee").split()
    assert knee[3:7] == ["0.0000", "2.0000", "0.00", "114.59"]


def test_every_parameter_with_its_source(output):
    lines = output.splitlines()
    for name, prm in load_params(ROBOT).all_params():
        line = next((ln for ln in lines if ln.startswith(name + " ")), None)
        assert line is not None, name
        assert f"{prm.value:.10g}" in line and prm.source.split()[0] in line, name


def test_print_summary_directly(capsys):
    import argparse

    from gaitopt.robot.summary import print_summary

    print_summary(argparse.Namespace(robot=str(ROBOT)))
    assert "Parameters and their provenance" in capsys.readouterr().out


# --- a biped description (any flat-footed URDF robot): the re-rooted chain ------------------------------


@needs_erd
def test_model_of_the_g1_prints_its_chain(capsys):
    """``gaitopt model --robot problems/g1/g1.toml``: the re-rooted chain, its 13 joints in order with the
    URDF joint each stands for, and the provenance of the description's numbers; exit 0."""
    import re

    from gaitopt.robot.model import load_biped

    g1 = problems_dir() / "g1" / "g1.toml"
    assert cli.main(["model", "--robot", str(g1)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("Robot 'g1' (re-rooted URDF)") and "13 coordinates (toe + 12 actuated)" in " ".join(out.split())
    names = load_biped(g1).joint_names
    assert len(names) == 13
    rows = [ln.split() for ln in out.splitlines() if re.match(r"^\s*\d+ (toe|st_|sw_)\S*\s+(\(passive|\S+_joint)", ln)]
    assert [r[1] for r in rows] == list(names)
    assert rows[3][2] == "right_knee_joint" and rows[10][2] == "left_knee_joint"
    assert "Values and their provenance (g1.toml)" in out and "friction" in out
    assert max(len(ln) for ln in out.splitlines()) <= WIDTH


@pytest.mark.parametrize("text, needle", [
    ('[biped]\nname = "x"\n', "biped.urdf"),
    ('[biped]\nname = "x"\nurdf = "missing.urdf"\n', "missing.urdf"),
    ("[robot\n", "TOML"),
])
def test_model_of_a_bad_robot_file_is_one_line(tmp_path, capsys, one_line_error, text, needle):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    assert cli.main(["model", "--robot", str(path)]) == 2
    assert needle in one_line_error()
    assert capsys.readouterr().out == ""
