"""Tests for ``gaitopt animate`` (gaitopt/plot/walk.py, gaitopt/plot/animate.py): the chaining of steps
in the world frame, a short GIF, and bad input.

Gait B behaviour is tested on a synthetic two-phase result made from the committed gait A result
(:func:`gait_b_from_a`); no test solves.
"""

import json

import numpy as np
import pytest

from gaitopt import cli
from gaitopt.provenance import repo_root

GAIT_A = repo_root() / "results" / "gait_A_1.00.json"
TOL = 1e-9


def gait_b_from_a(toe_deg: float = 30.0, impactless: bool = False) -> dict:
    """Gait A's result with its second half relabeled "toe": q0 ramps from 0 to ``toe_deg`` and the
    ZMP sits on the toe line. Kinematic only (not a dynamic optimum), and not periodic."""
    doc = json.loads(GAIT_A.read_text())
    tr = doc["trajectory"]
    t = np.array(tr["t"])
    n = len(t)
    h = n // 2
    q = np.array(tr["q"])
    q[h:, 0] = np.linspace(0.0, np.radians(toe_deg), n - h)
    zmp = np.array(tr["zmp"])
    zmp[h:, 0] = 0.0
    tr.update(q=q.tolist(), zmp=zmp.tolist(), phase=["flat"] * h + ["toe"] * (n - h))
    t_flat = 0.5 * (t[h - 1] + t[h])
    doc.update(gait="B", toe_angle_deg=toe_deg, durations={"flat": t_flat, "toe": t[-1] - t_flat})
    if "spec" in doc:  # a version-2 result file
        doc["spec"].update(gait="B", impactless=impactless, toe_angle_range=[5.0, 45.0])
        doc["label"] = "B-impactless" if impactless else "B"
        doc["mesh"] = {"name": "dt", "nodes": 10, "grade": 0, "mesh": {"flat": [0.1] * 10, "toe": [0.1] * 10}}
    else:
        doc["options"]["impactless"] = impactless
    return doc


def write(path, doc):
    path.write_text(json.dumps(doc))
    return path


def _walk(doc, tmp_path, steps=3):
    from gaitopt.plot.result import load_result
    from gaitopt.plot.walk import Walk, load_model

    res = load_result(write(tmp_path / "r.json", doc))
    return Walk(res, load_model(res), steps)


CORNERS = ("toe", "heel", "sole", "sole_fl", "sole_fr", "sole_bl", "sole_br")
#: twin under the relabeling and mirror (st <-> sw, left <-> right corners)
TWIN_CORNER = {"sole_fl": "sole_fr", "sole_fr": "sole_fl", "sole_bl": "sole_br", "sole_br": "sole_bl"}


@pytest.mark.parametrize("kind", ["A", "B"])
def test_landing_foot_becomes_the_next_stance_foot(tmp_path, kind):
    """At each impact the stance toe of step k+1 (start) is the swing toe of step k (landing), in the
    world, and so is the whole landing foot (each sole corner, mirrored left <-> right)."""
    doc = json.loads(GAIT_A.read_text()) if kind == "A" else gait_b_from_a()
    w = _walk(doc, tmp_path)
    q_start, q_end = w.res.q[0], w.res.q[-1]
    assert q_start[0] == 0.0  # every step starts flat-footed
    for k in range(w.steps - 1):
        land, nxt = w.world_points(k, q_end), w.world_points(k + 1, q_start)
        assert np.abs(nxt["st_toe"] - land["sw_toe"]).max() < TOL
        for c in CORNERS:
            assert np.abs(nxt[f"st_{c}"] - land[f"sw_{TWIN_CORNER.get(c, c)}"]).max() < TOL, c
        if kind == "A":  # a real result lands flat on the ground (the synthetic B, tilted by q0, does not)
            assert abs(nxt["st_sole"][2]) < TOL
    # the maps alternate improper (mirrored) and proper rigid transforms
    for k, M in enumerate(w.maps):
        assert np.allclose(M[:3, :3].T @ M[:3, :3], np.eye(3), atol=1e-12)
        assert np.linalg.det(M[:3, :3]) == pytest.approx(-1.0 if k % 2 else 1.0, abs=1e-12)


def test_gait_a_walk_has_no_jump_between_steps(tmp_path):
    """Gait A is periodic (trajectory.q[0] = relabel(q[-1])): the whole robot at the end of step k is
    the robot at the start of step k+1 with the legs' roles swapped, point by point (no jump)."""
    from gaitopt.plot.walk import POINTS

    w = _walk(json.loads(GAIT_A.read_text()), tmp_path)
    assert np.abs(w.biped.relabel(w.res.q[-1]) - w.res.q[0]).max() < 1e-12
    end, start = w.world_points(0, w.res.q[-1]), w.world_points(1, w.res.q[0])

    def twin(n):
        if n == "trunk_center":
            return n
        side, rest = n[:2], n[3:]
        return {"st": "sw", "sw": "st"}[side] + "_" + TWIN_CORNER.get(rest, rest)

    worst = max(float(np.abs(start[n] - end[twin(n)]).max()) for n in POINTS)
    assert worst < TOL
    assert np.abs(w.world_com(1, w.res.q[0]) - w.world_com(0, w.res.q[-1])).max() < TOL
    # and the swing toe moves forward over the walk (the steps accumulate; they do not restart at 0)
    toes = [w.world_points(k, w.res.q[0])["st_toe"] for k in range(w.steps)]
    assert all(b[0] > a[0] + 0.05 for a, b in zip(toes[:-2], toes[2:]))


@pytest.mark.parametrize("kind", ["A", "B"])
def test_footprints_are_the_landings(tmp_path, kind):
    w = _walk(json.loads(GAIT_A.read_text()) if kind == "A" else gait_b_from_a(), tmp_path)
    fps = w.footprints()
    assert len(fps) == w.steps + 1
    for k in range(w.steps):
        land = w.world_points(k, w.res.q[-1])
        np.testing.assert_allclose(fps[k + 1][0], land["sw_sole_fr"], atol=TOL)  # mirrored: fl = fr
        np.testing.assert_allclose(fps[k + 1][2], land["sw_sole_bl"], atol=TOL)
    if kind == "A":
        assert np.abs(np.array(fps)[:, :, 2]).max() < TOL  # on the ground


def test_locate_and_frame_times(tmp_path):
    from gaitopt.plot.animate import frame_times

    w = _walk(gait_b_from_a(), tmp_path, steps=2)
    T = w.step_duration
    assert w.locate(0.0) == (0, 0.0)
    assert w.locate(T) == (1, 0.0) and w.locate(2 * T) == (1, pytest.approx(T))
    times, slowdown = frame_times(w, fps=5.0, slowdown=None)
    assert slowdown == pytest.approx(2.0 / T) and len(times) == 2 * 2 * 5 + 1
    assert times[0] == 0.0 and times[-1] == pytest.approx(2 * T)
    assert w.phase_at(0.01 * T) == "flat" and w.phase_at(0.99 * T) == "toe"
    np.testing.assert_allclose(w.q_at(T), w.res.q[-1], atol=1e-12)


def test_animate_writes_a_gif(tmp_path, capsys):
    from PIL import Image

    path = write(tmp_path / "b.json", gait_b_from_a(impactless=True))
    out = tmp_path / "walk.gif"
    assert cli.main(["animate", str(path), "--steps", "2", "--fps", "4", "--out", str(out)]) == 0
    assert capsys.readouterr().out.strip() == str(out)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b.json", "walk.gif"]  # no temporary file left
    with Image.open(out) as im:
        assert im.format == "GIF"
        assert im.n_frames == 2 * 2 * 4 + 1  # 2 steps, each played in 2 s, at 4 fps, + the final frame
        assert im.info["duration"] == 250
    assert out.stat().st_size < 3e6


def _bad(tmp_path, capsys, argv, needle):
    before = sorted(p.name for p in tmp_path.iterdir())
    assert cli.main(["animate", *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("gaitopt: error:") and err.count("\n") == 1, err
    assert needle in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # nothing written
    return err


@pytest.mark.parametrize("extra, needle", [
    (["--steps", "0"], "--steps"),
    (["--fps", "0"], "--fps"),
    (["--fps", "nan"], "--fps"),
    (["--slowdown", "-1"], "--slowdown"),
    (["--out", "walk.avi"], ".gif or .mp4"),
    (["--fps", "50", "--slowdown", "1000"], "frames"),
])
def test_bad_options(tmp_path, capsys, extra, needle):
    path = write(tmp_path / "a.json", json.loads(GAIT_A.read_text()))
    argv = [str(path), *extra]
    if "--out" not in extra:
        argv += ["--out", str(tmp_path / "w.gif")]
    else:
        argv[argv.index("--out") + 1] = str(tmp_path / "walk.avi")
    _bad(tmp_path, capsys, argv, needle)


def test_bad_result_files(tmp_path, capsys):
    _bad(tmp_path, capsys, [str(tmp_path / "nope.json"), "--out", str(tmp_path / "w.gif")], "not found")
    doc = json.loads(GAIT_A.read_text())
    doc["trajectory"]["q"][3][2] = float("nan")
    path = tmp_path / "nan.json"
    path.write_text(json.dumps(doc).replace("NaN", "NaN"))
    _bad(tmp_path, capsys, [str(path), "--out", str(tmp_path / "w.gif")], "trajectory.q[3, 2]")
    doc = json.loads(GAIT_A.read_text())
    del doc["model"]["params"]
    _bad(tmp_path, capsys, [str(write(tmp_path / "np.json", doc)), "--out", str(tmp_path / "w.gif")],
         "model.params")
    _bad(tmp_path, capsys, [str(GAIT_A), "--out", str(tmp_path / "no" / "w.gif")], "does not exist")


def test_mp4_without_ffmpeg_is_one_line(tmp_path, capsys, monkeypatch):
    from matplotlib import animation

    monkeypatch.setattr(animation.writers, "is_available", lambda name: False)
    _bad(tmp_path, capsys, [str(GAIT_A), "--out", str(tmp_path / "walk.mp4")], "ffmpeg")


def test_interrupt_while_rendering_leaves_no_file(tmp_path, capsys, monkeypatch):
    """An interrupt (Ctrl-C) at the 4th frame: exit 130, no GIF, no temporary file."""
    from gaitopt.plot import animate

    draw = animate._Scene.draw

    def interrupted(self, i):
        if i == 3:
            raise KeyboardInterrupt
        draw(self, i)

    monkeypatch.setattr(animate._Scene, "draw", interrupted)
    path = write(tmp_path / "a.json", json.loads(GAIT_A.read_text()))
    assert cli.main(["animate", str(path), "--steps", "1", "--fps", "4", "--out", str(tmp_path / "w.gif")]) == 130
    assert capsys.readouterr().err.strip() == "gaitopt: interrupted by SIGINT"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json"]


@pytest.mark.skipif(__import__("shutil").which("ffmpeg") is None, reason="ffmpeg not installed")
def test_animate_writes_an_mp4_with_ffmpeg(tmp_path, capsys):
    path = write(tmp_path / "a.json", json.loads(GAIT_A.read_text()))
    out = tmp_path / "walk.mp4"
    assert cli.main(["animate", str(path), "--steps", "1", "--fps", "4", "--out", str(out)]) == 0
    data = out.read_bytes()
    assert data[4:8] == b"ftyp" and len(data) > 1000  # an ISO media file
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json", "walk.mp4"]
