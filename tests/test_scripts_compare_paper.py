"""Tests for scripts/compare_paper.py: the table of the paper's gaits against each robot's committed
optima (no solve), and its one-line errors."""

from dataclasses import replace

import numpy as np
import pytest

from gaitopt.provenance import repo_root
from gaitopt.result import ResultFile

BASE = repo_root() / "results" / "hydroid-anthropometric"


@pytest.fixture(scope="module")
def compare(script):
    return script("compare_paper")


def result(cost, flat, toe=0.0, params=None, status="optimal"):
    """A valid result file with the given figures: the committed gait A or B result, its times scaled so
    that the phases last ``flat`` and ``toe`` s."""
    rf = ResultFile.load(BASE / ("gait_B_1.00.json" if toe else "gait_A_1.00.json"))
    tr = rf.trajectory
    old = rf.durations
    t0 = float(tr.t[0])
    split = t0 + old["flat"]
    t = np.where(tr.t <= split, t0 + (tr.t - t0) * flat / old["flat"],
                 t0 + flat + (tr.t - split) * (toe / old["toe"] if toe else 0.0))
    model = rf.model if params is None else replace(rf.model, params=params)
    return replace(rf, cost=cost, durations={"flat": flat, "toe": toe}, step_length=flat + toe, step_width=-0.2,
                   twist_deg=6.0, toe_angle_deg=36.0 if toe else 0.0, vertical_impulse_share=0.01, model=model,
                   trajectory=replace(tr, t=t), status=type(rf.status)(status))


def write(path, rf):
    rf.save(path)
    return path


def test_table_has_the_paper_and_each_robot(compare, tmp_path, capsys):
    write(tmp_path / "gait_A_1.00.json", result(7000.0, 0.39))
    write(tmp_path / "gait_B_1.00.json", result(3300.0, 0.18, 0.24))
    out = tmp_path / "cmp.md"
    assert compare.main(["--robot", f"mine={tmp_path}", "--out", str(out)]) == 0
    text = out.read_text()
    header = next(line for line in text.splitlines() if line.startswith("| | paper A"))
    assert header.split("|")[2:-1] == [" paper A ", " mine A ", " paper B ", " mine B "]
    assert "| J_B / J_A |  |  | 0.47 | 0.471 |" in text
    assert "6/6: T, step, twist, impulse, narrow, J" in text  # a gait A like the paper's meets every target
    assert "0.180 + 0.240" in text


@pytest.mark.parametrize("make,needle", [
    (lambda d: None, "no gait_A_1.00.json"),
    (lambda d: write(d / "gait_A_1.00.json", result(1.0, 0.4, status="verification_failed")),
     "not a verified optimum"),
    (lambda d: [write(d / "gait_A_1.00.json", result(1.0, 0.4)),
                write(d / "gait_B_1.00.json", result(1.0, 0.2, 0.2, params="other.toml"))],
     "gait B was solved on other.toml"),
])
def test_bad_input_exits_2_with_one_line(compare, tmp_path, capsys, make, needle):
    make(tmp_path)
    out = tmp_path / "cmp.md"
    assert compare.main(["--robot", f"x={tmp_path}", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0], err
    assert not out.exists()


def test_label_without_directory(compare, capsys):
    assert compare.main(["--robot", "nolabel"]) == 2
    assert "LABEL=DIR" in capsys.readouterr().err


def test_spline_results_of_a_directory(compare, tmp_path):
    """``LABEL=DIR@spline`` reads the ``_spline`` results beside the dt ones: one column each."""
    write(tmp_path / "gait_A_1.00.json", result(2300.0, 0.39))
    write(tmp_path / "gait_A_1.00_spline.json", result(3300.0, 0.35))
    out = tmp_path / "cmp.md"
    assert compare.main(["--robot", f"sp={tmp_path}@spline", "--robot", f"dt={tmp_path}", "--out", str(out)]) == 0
    text = out.read_text()
    assert "| J N^2.m.s | 7090 | 3300.0 | 2300.0 |" in text
    assert compare.main(["--robot", f"x={tmp_path}@splines"]) == 2
