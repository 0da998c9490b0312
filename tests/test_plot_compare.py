"""Tests for ``gaitopt plot A.json B.json``: several results overlaid (gaitopt/plot/compare.py), and
bad input among them. Gait B is the synthetic two-phase result of test_plot_animate (no solve)."""

import json

import numpy as np
import pytest

from gaitopt import cli
from test_plot_animate import GAIT_A, gait_b_from_a, write

MAGIC = {"png": b"\x89PNG\r\n\x1a\n", "pdf": b"%PDF-"}


@pytest.fixture(scope="module")
def pair(tmp_path_factory):
    d = tmp_path_factory.mktemp("cmp")
    a = write(d / "gait_A_1.00.json", json.loads(GAIT_A.read_text()))
    b = write(d / "gait_B-impactless_1.00.json", gait_b_from_a(impactless=True))
    return d, a, b


def test_overlay_writes_torques_and_angles(pair, capsys):
    d, a, b = pair
    out = d / "figs"
    assert cli.main(["plot", str(a), str(b), "--out", str(out)]) == 0
    stem = "gait_A_1.00_vs_gait_B-impactless_1.00"
    want = sorted(f"{stem}_{k}.{e}" for k in ("torques", "angles") for e in MAGIC)
    assert sorted(p.name for p in out.iterdir()) == want  # nothing else, no temporary file
    assert capsys.readouterr().out.split() == [str(out / n) for n in
                                               (f"{stem}_torques.png", f"{stem}_torques.pdf",
                                                f"{stem}_angles.png", f"{stem}_angles.pdf")]
    for p in out.iterdir():
        data = p.read_bytes()
        assert data.startswith(MAGIC[p.suffix[1:]]) and len(data) > 10_000, p


def test_overlay_curves_legend_and_boundary(pair):
    """Every panel has one curve per result against t / T in [0, 1]; the legend names gait, variant and
    speed; gait B's flat -> toe boundary is marked at T_f / T in its colour."""
    from gaitopt.plot.compare import COLORS, plot_torques_compare
    from gaitopt.plot.kinematics import load_plot_model
    from gaitopt.plot.result import load_result

    _, a, b = pair
    results = [load_result(a), load_result(b)]
    models = [load_plot_model(r) for r in results]
    fig = plot_torques_compare(results, models)
    labels = [t.get_text() for t in fig.legends[0].texts]
    assert labels[:2] == ["gait A, 1.00 m/s", "gait B impactless, 1.00 m/s"]
    assert "limits (where in range)" in labels
    T_b = results[1].t[-1] - results[1].t[0]
    s_b = results[1].durations["flat"] / T_b
    panels = [ax for ax in fig.axes if ax.lines]
    assert len(panels) == 14
    for ax in panels:
        curves = [ln for ln in ax.lines if len(ln.get_xdata()) > 2]
        assert [ln.get_color() for ln in curves] == list(COLORS[:2])
        for ln, res in zip(curves, results):
            x = np.asarray(ln.get_xdata())
            assert x[0] == 0.0 and x[-1] == pytest.approx(1.0) and len(x) == res.n
        vlines = [ln for ln in ax.lines if len(ln.get_xdata()) == 2 and ln.get_xdata()[0] == ln.get_xdata()[1]]
        assert [(ln.get_color(), ln.get_xdata()[0]) for ln in vlines] == [(COLORS[1], pytest.approx(s_b))]
    # the torque curve of B in the stance-knee panel is B's torque
    knee = next(ax for ax in panels if "stance knee" in ax.get_title(loc="left"))
    np.testing.assert_array_equal(knee.lines[1].get_ydata(), results[1].tau[:, 4])


def _bad(tmp_path, capsys, argv):
    out = tmp_path / "out"
    before = sorted(p.name for p in tmp_path.iterdir())
    assert cli.main(["plot", *argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("gaitopt: error:") and err.count("\n") == 1, err
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # no figure written
    return err


def test_overlay_missing_second_file(tmp_path, capsys):
    a = write(tmp_path / "a.json", json.loads(GAIT_A.read_text()))
    assert "not found" in _bad(tmp_path, capsys, [str(a), str(tmp_path / "b.json")])


@pytest.mark.parametrize("mutate, needle", [
    (lambda tr: tr.update(tau=np.zeros((len(tr["t"]), 14)).tolist()), "'trajectory.tau' has shape"),
    (lambda tr: tr["q"][5].__setitem__(3, float("inf")), "trajectory.q[5, 3]"),
    (lambda tr: tr["zmp"][0].__setitem__(1, 1e300), "trajectory.zmp[0, 1]"),  # NaN is fine: f_z = 0
])
def test_overlay_bad_second_file(tmp_path, capsys, mutate, needle):
    a = write(tmp_path / "a.json", json.loads(GAIT_A.read_text()))
    doc = gait_b_from_a()
    mutate(doc["trajectory"])
    b = write(tmp_path / "b.json", doc)
    assert needle in _bad(tmp_path, capsys, [str(a), str(b)])
