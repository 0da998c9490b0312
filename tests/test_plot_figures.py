"""Tests for ``gaitopt plot``: figures of a synthetic result file, and bad-input handling."""

import json

import numpy as np
import pytest

from gaitopt import cli
from gaitopt.errors import InputError
from gaitopt.robot.urdf import JOINT_NAMES

KINDS = ("stick", "grf", "zmp", "torques", "angles")
MAGIC = {"png": b"\x89PNG\r\n\x1a\n", "pdf": b"%PDF-"}
#: the anthropometric robot's model: the numbers below are its (the suite's default robot, conftest.py)
URDF = "problems/hydroid-anthropometric/hydroid-anthropometric.urdf"


@pytest.fixture(scope="module")
def limits():
    from gaitopt.robot.model import default_params_path, load_biped

    return load_biped(default_params_path()).limits


def synthetic_result(limits, n=41, T=0.5, t_flat=0.35):
    """A plausible step of gait B of the suite's robot (the anthropometric Hydroid): :func:`synthetic_step`."""
    model = {"urdf": URDF, "params": URDF.replace(".urdf", ".toml"), "mass": 40.75}
    return synthetic_step(JOINT_NAMES, limits, model, n=n, T=T, t_flat=t_flat)


def synthetic_step(joint_names, limits, model, n=41, T=0.5, t_flat=0.35):
    """A plausible (kinematic, not dynamic) step of gait B of any biped, its joints set by role (the
    roles of ``joint_names``: st_<role>, sw_<role>; a role not listed below stays at 0): the stance leg
    rolls forward, the swing leg swings from behind to the front, the heel rises after ``t_flat``.
    ``model``: the document's ``model`` (urdf, params, mass); its joint_names are ``joint_names``."""
    t = np.linspace(0.0, T, n)
    s = t / T
    toe = t > t_flat + 1e-12
    nq = len(joint_names)
    q0 = np.where(toe, 0.3 * ((t - t_flat) / (T - t_flat)) ** 2, 0.0)
    st = {"ankle_twist": 0.1 * (s - 0.5), "ankle_roll": 0.05 * np.sin(2 * np.pi * s),
          "ankle_pitch": -0.25 + 0.5 * s - q0, "knee": -0.15 - 0.1 * np.sin(np.pi * s)}
    st["hip_pitch"] = -(q0 + st["ankle_pitch"] + st["knee"])  # trunk upright
    st.update(hip_roll=-0.05 * np.sin(2 * np.pi * s), hip_yaw=-0.1 * (s - 0.5))
    sw = {"hip_yaw": 0.05 * (s - 0.5), "hip_roll": 0.05 * np.sin(2 * np.pi * s), "hip_pitch": 0.35 - 0.7 * s,
          "knee": 0.05 + 0.8 * np.sin(np.pi * s)}
    sw["ankle_pitch"] = -(sw["hip_pitch"] + sw["knee"])  # swing foot about parallel to the ground
    sw.update(ankle_roll=-sw["hip_roll"], ankle_twist=-0.05 * (s - 0.5))
    q = np.zeros((n, nq))
    q[:, 0] = q0
    for k, name in enumerate(joint_names[1:], start=1):
        q[:, k] = {"st": st, "sw": sw}[name[:2]].get(name[3:], 0.0)
    q = np.clip(q, 0.95 * limits.lower, 0.95 * limits.upper)
    v = np.gradient(q, t, axis=0)
    a = np.gradient(v, t, axis=0)
    tau = 0.3 * limits.torque * np.sin(2 * np.pi * s[:, None] + np.arange(nq))
    fz = 400.0 + 60.0 * np.sin(2 * np.pi * s)
    fx, fy = -40.0 * np.cos(np.pi * s), 15.0 * np.sin(2 * np.pi * s)
    zmp = np.stack([np.where(toe, 0.0, -0.14 + 0.13 * s / (t_flat / T)),
                    np.where(toe, 0.0, 0.012 * np.sin(2 * np.pi * s))], axis=1)
    wrench = np.stack([fx, fy, fz, zmp[:, 1] * fz, -zmp[:, 0] * fz, np.zeros(n)], axis=1)
    return {
        "gait": "B", "speed": 1.0, "method": "dt", "status": "optimal", "cost": 7090.0,
        "step_length": 0.5, "step_width": 0.16, "durations": {"flat": t_flat, "toe": T - t_flat},
        "twist_deg": 6.5, "toe_angle_deg": float(np.degrees(q[-1, 0])), "mean_vertical_grf": float(fz.mean()),
        "max_violation": 0.0, "solver": {},
        "trajectory": {"t": t, "phase": ["toe" if x else "flat" for x in toe], "q": q, "v": v, "a": a,
                       "tau": tau, "ground_wrench": wrench, "zmp": zmp},
        "impact": {"impulse": np.zeros(6), "v_minus": np.zeros(nq), "v_plus": np.zeros(nq)},
        "model": {**model, "joint_names": list(joint_names)},
        "gaitopt_version": "test", "git_commit": "unknown", "created": "2024-01-01T00:00:00+00:00",
    }


def write_result(path, doc):
    def conv(o):
        return o.tolist() if isinstance(o, np.ndarray) else o
    path.write_text(json.dumps(doc, default=conv))
    return path


def expected_files(out, stem):
    return sorted(f"{stem}_{k}.{ext}" for k in KINDS for ext in MAGIC)


@pytest.fixture(scope="module")
def plotted(tmp_path_factory, limits):
    root = tmp_path_factory.mktemp("plot")
    path = write_result(root / "gaitB.json", synthetic_result(limits))
    out = root / "figs"
    status = cli.main(["plot", str(path), "--out", str(out)])
    return status, out


def test_plot_writes_ten_figures(plotted):
    status, out = plotted
    assert status == 0
    assert sorted(p.name for p in out.iterdir()) == expected_files(out, "gaitB")  # no temp files left
    for p in out.iterdir():
        data = p.read_bytes()
        assert len(data) > 1000, p
        assert data.startswith(MAGIC[p.suffix[1:]]), p


def test_default_out_is_the_result_directory(tmp_path, capsys, monkeypatch, limits):
    """Gait A (no toe phase), without --out; only the cheap GRF figure to keep the test fast."""
    from gaitopt.plot import cli as plot_cli

    monkeypatch.setattr(plot_cli, "FIGURES", {"grf": plot_cli.FIGURES["grf"]})
    doc = synthetic_result(limits, n=9)
    doc["gait"], doc["durations"] = "A", {"flat": 0.5, "toe": 0.0}
    doc["trajectory"]["phase"] = ["flat"] * 9
    doc["trajectory"]["q"][:, 0] = 0.0
    path = write_result(tmp_path / "a.json", doc)
    assert cli.main(["plot", str(path)]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json", "a_grf.pdf", "a_grf.png"]
    assert capsys.readouterr().out.split() == [str(tmp_path / "a_grf.png"), str(tmp_path / "a_grf.pdf")]


def _bad(tmp_path, capsys, argv):
    out = tmp_path / "out"
    assert cli.main(["plot", *argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("gaitopt: error:") and err.count("\n") == 1, err
    assert not out.exists()
    assert sorted(p.suffix for p in tmp_path.iterdir()) in ([], [".json"])  # nothing written
    return err


def test_missing_file(tmp_path, capsys):
    assert "not found" in _bad(tmp_path, capsys, [str(tmp_path / "nope.json")])


def test_missing_trajectory(tmp_path, capsys, limits):
    doc = synthetic_result(limits, n=5)
    del doc["trajectory"]
    err = _bad(tmp_path, capsys, [str(write_result(tmp_path / "r.json", doc))])
    assert "'trajectory'" in err


@pytest.mark.parametrize("mutate, message", [
    (lambda d: d["trajectory"].pop("zmp"), "'trajectory.zmp'"),
    (lambda d: d["model"].pop("urdf"), "'model.urdf'"),
    (lambda d: d["model"].update(params="problems/none/none.toml"), "robot parameter file not found"),
    (lambda d: d["model"].update(params="/etc/passwd"), "'model.params'"),
    (lambda d: d["trajectory"].update(q=np.zeros((5, 14))), "shape (5, 14)"),
    (lambda d: d["trajectory"].update(phase=["flat"] * 4 + ["heel"]), "heel"),
    (lambda d: d["model"].update(joint_names=list(JOINT_NAMES[::-1])), "joint_names"),
])
def test_bad_content(tmp_path, capsys, mutate, message, limits):
    doc = synthetic_result(limits, n=5)
    mutate(doc)
    assert message in _bad(tmp_path, capsys, [str(write_result(tmp_path / "r.json", doc))])


def test_bad_json(tmp_path, capsys):
    path = tmp_path / "r.json"
    path.write_text('{"gait": "A",')
    assert "invalid JSON" in _bad(tmp_path, capsys, [str(path)])


def test_phase_boundary_uses_flat_duration(tmp_path, limits):
    from gaitopt.plot.result import load_result

    res = load_result(write_result(tmp_path / "r.json", synthetic_result(limits, n=41, T=0.5, t_flat=0.34)))
    assert res.phase_boundaries() == [pytest.approx(0.34)]
    doc = synthetic_result(limits, n=5)
    doc["durations"] = {}  # not stored: taken from the samples, the boundary at the last flat sample
    doc["trajectory"]["phase"] = ["flat", "flat", "toe", "toe", "toe"]
    res = load_result(write_result(tmp_path / "s.json", doc))
    assert res.durations == {"flat": pytest.approx(0.125), "toe": pytest.approx(0.25)}
    assert res.phase_boundaries() == [pytest.approx(0.125)]
    with pytest.raises(InputError):
        load_result(tmp_path / "missing.json")


def test_plot_model_matches_biped(limits):
    from gaitopt.plot.kinematics import PlotModel
    from gaitopt.robot.model import default_params_path, load_biped

    m = PlotModel.of(load_biped(default_params_path()))
    assert m.mass == pytest.approx(40.75) and m.gravity == 9.81 and m.friction == 0.75
    assert m.foot_x == pytest.approx((-0.18, 0.0)) and m.foot_y == pytest.approx((-0.04, 0.04))
    assert np.allclose(m.torque, limits.torque)
    assert np.allclose(m.lower, limits.lower) and np.allclose(m.upper, limits.upper)
    assert m.roles == ("ankle_twist", "ankle_roll", "ankle_pitch", "knee", "hip_pitch", "hip_roll", "hip_yaw")
    p = m.points(np.zeros(15))
    assert p["trunk_top"] == pytest.approx(p["trunk_center"] + [0, 0, 0.346])
    assert p["sw_toe"] == pytest.approx([0, 0.16, 0], abs=1e-12)


def test_plot_cli_is_cheap_to_import():
    import subprocess
    import sys

    code = ("import sys, gaitopt.plot.cli; "
            "bad = [m for m in ('matplotlib', 'pinocchio', 'casadi') if m in sys.modules]; "
            "sys.exit(', '.join(bad) or None)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


@pytest.mark.parametrize("make_out", [
    lambda d: d / "/".join(["c" * 200] * 22),  # 4400 characters: longer than PATH_MAX
    lambda d: d / ("n" * 300) / "figs",  # one component longer than NAME_MAX
    lambda d: d / "ok",  # a directory that can be made, but a figure's name too long (stem below)
])
def test_plot_out_too_long_is_one_line(tmp_path, capsys, limits, make_out):
    """Before: `gaitopt plot A.json --out` with 22 components of 200 characters was an ENAMETOOLONG
    traceback. Now one line, exit 2, nothing created (no directory, no figure)."""
    stem = "r" if make_out(tmp_path).name != "ok" else "s" * 245  # s..._stick.png fits (255 bytes), _torques.png not
    path = write_result(tmp_path / f"{stem}.json", synthetic_result(limits, n=5))
    before = sorted(p.name for p in tmp_path.iterdir())
    assert cli.main(["plot", str(path), "--out", str(make_out(tmp_path))]) == 2
    err = capsys.readouterr().err
    assert err.startswith("gaitopt: error: ") and err.count("\n") == 1 and len(err) < 400, err
    assert sorted(p.name for p in tmp_path.iterdir()) == before
