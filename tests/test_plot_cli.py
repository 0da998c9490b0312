"""``gaitopt plot`` (gaitopt.plot.cli): a non-finite or absurd value is one line naming the key and
the index, exit 2, no figure; figures are written all or none; an output directory it made is removed
on failure (issue 10)."""

import sys

import numpy as np
import pytest
from conftest import tree
from test_plot_figures import synthetic_result, write_result

from gaitopt import cli
from gaitopt.errors import InputError


@pytest.fixture(scope="module")
def limits():
    from gaitopt.robot.model import default_params_path, load_biped

    return load_biped(default_params_path()).limits


@pytest.mark.parametrize("key, index, value, shown", [
    ("tau", (3, 7), np.inf, "inf"),
    ("q", (0, 2), np.nan, "nan"),
    ("zmp", (4, 1), np.inf, "inf"),  # NaN is allowed there: the ZMP of a vanishing vertical force
    ("ground_wrench", (2, 5), -np.inf, "-inf"),
    ("t", (6,), np.nan, None),
    ("tau", (1, 1), 1e300, "1e+300"),
])
def test_non_finite_arrays_are_bad_input(tmp_path, capsys, limits, key, index, value, shown, one_line_error):
    """Before: inf in tau was a 24-line traceback after 6 of 10 figures; NaN was drawn, exit 0."""
    doc = synthetic_result(limits, n=9)
    doc["trajectory"][key][index] = value
    path = write_result(tmp_path / "r.json", doc)
    out = tmp_path / "figs"
    assert cli.main(["plot", str(path), "--out", str(out)]) == 2
    err = one_line_error()
    assert f"trajectory.{key}" in err
    if shown is not None:
        assert f"[{', '.join(map(str, index))}]" in err and shown in err
    assert not out.exists()


def _failing_figures(monkeypatch, kind):
    """The two cheap figures, then ``kind`` failing as it is drawn."""
    from gaitopt.plot import cli as plot_cli

    def broken(res, model):
        raise InputError(f"figure {kind} cannot be drawn")

    figures = {k: plot_cli.FIGURES[k] for k in ("grf", "zmp")}
    figures[kind] = ("test_plot_cli", "_broken")
    monkeypatch.setattr(plot_cli, "FIGURES", figures)
    monkeypatch.setattr(sys.modules[__name__], "_broken", broken, raising=False)


def test_figures_are_written_all_or_none(tmp_path, capsys, limits, monkeypatch, one_line_error):
    """A failure while drawing the 3rd figure leaves none of the new figures, no temporary file, and
    the figures of an earlier plot untouched. Before: the first 2 figures were written."""

    path = write_result(tmp_path / "r.json", synthetic_result(limits, n=9))
    out = tmp_path / "figs"
    out.mkdir()
    old = out / "r_grf.png"
    old.write_bytes(b"earlier figure")
    _failing_figures(monkeypatch, "torques")
    assert cli.main(["plot", str(path), "--out", str(out)]) == 2
    assert "figure torques" in one_line_error()
    assert tree(out) == ["r_grf.png"] and old.read_bytes() == b"earlier figure"


def test_plot_into_new_directory_removes_it_on_failure(tmp_path, capsys, limits, monkeypatch, one_line_error):
    path = write_result(tmp_path / "r.json", synthetic_result(limits, n=9))
    _failing_figures(monkeypatch, "angles")
    assert cli.main(["plot", str(path), "--out", str(tmp_path / "a" / "b")]) == 2
    one_line_error()
    assert tree(tmp_path) == ["r.json"]


def test_plot_out_empty_is_bad_input(tmp_path, capsys, limits, monkeypatch, one_line_error):
    """Like ``solve --out ""``: before, the figures went to the current directory."""
    path = write_result(tmp_path / "r.json", synthetic_result(limits, n=9))
    monkeypatch.chdir(tmp_path)
    assert cli.main(["plot", str(path), "--out", ""]) == 2
    assert "empty" in one_line_error()
    assert tree(tmp_path) == ["r.json"]


