"""``gaitopt plot`` and ``gaitopt animate`` of any robot: a synthetic 13-joint G1 result (its joints set by
role, :func:`test_plot_figures.synthetic_step`) is drawn like the Hydroid's, from its robot file
``model.params`` (never from ``model.urdf``); the joint figures have a row per leg role (6 for the G1,
7 for the Hydroid); a result naming a file outside ``problems/`` is drawn from its robot file or
refused, and /etc/passwd is never opened. No solve. The G1 needs example-robot-data."""

import os
import sys

import numpy as np
import pytest
from robots_extra import needs_erd
from test_plot_figures import MAGIC, synthetic_result, synthetic_step, write_result

from gaitopt import cli
from gaitopt.provenance import problems_dir, repo_root

G1 = "problems/g1/g1.toml"
HYDROID = "problems/hydroid-anthropometric/hydroid-anthropometric.toml"
KINDS = ("stick", "grf", "zmp", "torques", "angles")
G1_ROLES = ("ankle_roll", "ankle_pitch", "knee", "hip_yaw", "hip_roll", "hip_pitch")
HYDROID_ROLES = ("ankle_twist", "ankle_roll", "ankle_pitch", "knee", "hip_pitch", "hip_roll", "hip_yaw")
SECRET = "/etc/passwd"


@pytest.fixture(scope="module")
def hydroid_limits():
    from gaitopt.robot.model import load_biped

    return load_biped(repo_root() / HYDROID).limits


@pytest.fixture(scope="module")
def g1():
    from gaitopt.robot.model import load_biped

    return load_biped(problems_dir() / "g1" / "g1.toml")


def g1_result(biped, urdf="any string: informational only", n=41, **kw) -> dict:
    """A plausible step of gait B of the G1 (13 chain coordinates), as a result document."""
    return synthetic_step(biped.joint_names, biped.limits, {"urdf": urdf, "params": G1, "mass": biped.mass},
                          n=n, **kw)


@pytest.fixture
def opened(monkeypatch):
    """The paths opened while the test runs: by Python (the "open" audit event) and given to Pinocchio's
    URDF parser (which opens them in C++)."""
    import pinocchio as pin

    seen: list[str] = []
    _AUDIT.append(seen)
    build = pin.buildModelFromUrdf

    def recorded(path, *args, **kwargs):
        seen.append(str(path))
        return build(path, *args, **kwargs)

    monkeypatch.setattr(pin, "buildModelFromUrdf", recorded)
    yield seen
    _AUDIT.remove(seen)


_AUDIT: list[list[str]] = []  #: the lists of the running ``opened`` fixtures


def _audit(event, args):
    if event == "open" and _AUDIT and isinstance(args[0], (str, bytes, os.PathLike)):
        for seen in _AUDIT:
            seen.append(os.fsdecode(args[0]))


sys.addaudithook(_audit)  # an audit hook cannot be removed: it records only while a test asks (_AUDIT)


def _never_read_secret(seen) -> None:
    assert seen, "nothing recorded: the recorder is broken"
    assert not any(os.path.realpath(p) == SECRET or p.endswith("passwd") for p in seen), seen


def _one_line_exit_2(capsys, argv, tmp_path) -> str:
    before = sorted(p.name for p in tmp_path.iterdir())
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("gaitopt: error: ") and err.count("\n") == 1, err
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # nothing written
    return err


def _rows(fig) -> int:
    return fig.axes[0].get_gridspec().nrows


def _titles(fig) -> list[str]:
    return [ax.get_title(loc="left") for ax in fig.axes if ax.axison]


# --- every figure and the animation of the G1 ------------------------------------------------------
@needs_erd
def test_g1_every_figure_and_a_gif(g1, tmp_path, capsys, opened):
    path = write_result(tmp_path / "g1.json", g1_result(g1, urdf=SECRET))
    out = tmp_path / "figs"
    assert cli.main(["plot", str(path), "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == sorted(f"g1_{k}.{e}" for k in KINDS for e in MAGIC)
    for p in out.iterdir():
        data = p.read_bytes()
        assert data.startswith(MAGIC[p.suffix[1:]]) and len(data) > 1000, p
    gif = tmp_path / "walk.gif"
    assert cli.main(["animate", str(path), "--steps", "2", "--fps", "4", "--out", str(gif)]) == 0
    from PIL import Image

    with Image.open(gif) as im:
        assert im.format == "GIF" and im.n_frames == 2 * 2 * 4 + 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figs", "g1.json", "walk.gif"]  # no temporary file
    assert any(p.endswith("g1_29dof_rev_1_0.urdf") for p in opened)  # the robot file's URDF, not model.urdf
    _never_read_secret(opened)


@needs_erd
def test_g1_plot_model_is_the_biped(g1):
    from gaitopt.plot.kinematics import PlotModel

    m = PlotModel.of(g1)
    assert m.joint_names == g1.joint_names and len(m.joint_names) == 13 and m.roles == G1_ROLES
    assert m.mass == pytest.approx(g1.mass) and m.gravity == g1.gravity and m.friction == g1.friction
    np.testing.assert_array_equal(m.torque, g1.limits.torque)
    np.testing.assert_array_equal(m.lower, g1.limits.lower)
    np.testing.assert_array_equal(m.upper, g1.limits.upper)
    assert m.foot_x == pytest.approx((-g1.foot_length, 0.0)) and m.foot_y[1] - m.foot_y[0] == pytest.approx(g1.foot_width)
    p = m.points(np.zeros(13))
    assert p["trunk_top"] == pytest.approx(p["trunk_center"] + [0, 0, g1.trunk_length])
    assert p["st_ankle_pitch"][2] < p["st_knee"][2] < p["st_hip_pitch"][2] < p["trunk_center"][2]


# --- one row per leg role ----------------------------------------------------------------------------
@pytest.mark.parametrize("robot", [pytest.param("g1", marks=needs_erd), "hydroid"])
def test_joint_figures_have_a_row_per_leg_role(robot, tmp_path, request, hydroid_limits):
    from gaitopt.plot.joints import plot_angles, plot_torques
    from gaitopt.plot.kinematics import load_plot_model
    from gaitopt.plot.result import load_result

    if robot == "g1":
        doc, roles = g1_result(request.getfixturevalue("g1"), n=9), G1_ROLES
    else:
        doc, roles = synthetic_result(hydroid_limits, n=9), HYDROID_ROLES
    res = load_result(write_result(tmp_path / "r.json", doc))
    model = load_plot_model(res)
    assert model.roles == roles
    torques, angles = plot_torques(res, model), plot_angles(res, model)
    assert _rows(torques) == len(roles) and _rows(angles) == len(roles) + 1
    want = [f"{leg} {r.replace('_', ' ')}" for r in roles for leg in ("stance", "swing")]
    assert [t.split(" ", 1)[1] for t in _titles(torques)] == want
    assert [t.split(" ", 1)[1] for t in _titles(angles)] == [*want, "toe (passive)"]
    names = model.joint_names
    assert _titles(torques)[0] == f"$\\tau_{{{names.index('st_' + roles[0])}}}$ stance {roles[0].replace('_', ' ')}"
    assert torques.get_size_inches()[1] == pytest.approx(13.0 * len(roles) / 7)  # the Hydroid's: 13 in


@needs_erd
def test_g1_overlays(g1, tmp_path, capsys, hydroid_limits):
    """Two G1 results overlaid (files written, 6 rows); a G1 and a Hydroid result on the same axes: every
    role of either robot, each result in its own joint's panel, no limits, titles without an index."""
    from gaitopt.plot.compare import plot_torques_compare
    from gaitopt.plot.kinematics import load_plot_model
    from gaitopt.plot.result import load_result

    a = write_result(tmp_path / "a.json", g1_result(g1, n=9))
    doc = g1_result(g1, n=9, T=0.6, t_flat=0.4)
    doc["speed"] = 0.8
    b = write_result(tmp_path / "b.json", doc)
    out = tmp_path / "figs"
    assert cli.main(["plot", str(a), str(b), "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == sorted(f"a_vs_b_{k}.{e}" for k in ("torques", "angles")
                                                           for e in MAGIC)
    capsys.readouterr()

    h = write_result(tmp_path / "h.json", synthetic_result(hydroid_limits, n=9))
    results = [load_result(a), load_result(h)]
    fig = plot_torques_compare(results, [load_plot_model(r) for r in results])
    assert _rows(fig) == 7  # the G1's 6 roles, then the Hydroid's ankle twist
    titles = _titles(fig)
    assert titles[:2] == ["stance ankle roll", "swing ankle roll"] and titles[-2:] == ["stance ankle twist",
                                                                                      "swing ankle twist"]

    def curves(title):
        ax = next(ax for ax in fig.axes if ax.get_title(loc="left") == title)
        return [ln for ln in ax.lines if len(ln.get_xdata()) > 2]  # not the phase boundaries

    knee = curves("stance knee")
    np.testing.assert_array_equal(knee[0].get_ydata(), results[0].tau[:, 3])  # the G1's st_knee
    np.testing.assert_array_equal(knee[1].get_ydata(), results[1].tau[:, 4])  # the Hydroid's
    twist = curves("stance ankle twist")
    assert [ln.get_color() for ln in twist] == ["tab:red"]  # the Hydroid's only, in its colour
    assert "no limits drawn" in fig.get_suptitle()


# --- untrusted paths in a result ---------------------------------------------------------------------
def test_the_recorder_sees_what_is_opened(opened):
    """The check below is not vacuous: a Python open, and a URDF given to Pinocchio, are recorded."""
    with open(os.devnull, "rb"):
        pass
    assert opened == [os.devnull]


def test_model_urdf_is_never_opened(tmp_path, capsys, opened, hydroid_limits, monkeypatch):
    """model.urdf "/etc/passwd" in a Hydroid result: drawn from its robot file (model.params) and the URDF
    beside it (the G1's: test_g1_every_figure_and_a_gif). One figure: the robot is loaded before any."""
    from gaitopt.plot import cli as plot_cli

    monkeypatch.setattr(plot_cli, "FIGURES", {"stick": plot_cli.FIGURES["stick"]})
    doc = synthetic_result(hydroid_limits, n=9)
    doc["model"]["urdf"] = SECRET
    path = write_result(tmp_path / "r.json", doc)
    assert cli.main(["plot", str(path), "--out", str(tmp_path / "figs")]) == 0
    assert sorted(p.name for p in (tmp_path / "figs").iterdir()) == ["r_stick.pdf", "r_stick.png"]
    assert any(p.endswith("hydroid-anthropometric.urdf") for p in opened)
    _never_read_secret(opened)


@pytest.mark.parametrize("params", [SECRET, "../../../../etc/passwd", "problems/../../../../etc/passwd",
                                    "problems/g1/../../../../../etc/passwd", ""])
@pytest.mark.parametrize("command", ["plot", "animate"])
def test_model_params_outside_problems_is_refused(params, command, tmp_path, capsys, opened, hydroid_limits):
    doc = synthetic_result(hydroid_limits, n=9)
    doc["model"].update(params=params, urdf=SECRET)
    path = write_result(tmp_path / "r.json", doc)
    out = ["--out", str(tmp_path / ("figs" if command == "plot" else "w.gif"))]
    err = _one_line_exit_2(capsys, [command, str(path), *out], tmp_path)
    assert "'model.params'" in err
    _never_read_secret(opened)


@pytest.mark.parametrize("command", ["plot", "animate"])
@pytest.mark.parametrize("change", ["robot", "order"])
@needs_erd
def test_joint_names_not_the_robot_files_are_refused(g1, command, change, tmp_path, capsys):
    """A G1 result naming the Hydroid's robot file, or its joints in another order: one line, exit 2."""
    doc = g1_result(g1, n=9)
    if change == "robot":
        doc["model"]["params"] = HYDROID
    else:
        doc["model"]["joint_names"] = doc["model"]["joint_names"][::-1]
    path = write_result(tmp_path / "r.json", doc)
    out = ["--out", str(tmp_path / ("figs" if command == "plot" else "w.gif"))]
    assert "'model.joint_names' do not match" in _one_line_exit_2(capsys, [command, str(path), *out], tmp_path)
