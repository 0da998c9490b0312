"""Tests of how ``gaitopt plot`` shows gait B's two subphases: the boundary line and the shaded toe
subphase on every time plot, and the ZMP on the toe line in the toe subphase (paper Fig. 6b)."""

import json

import numpy as np
import pytest

from test_plot_animate import GAIT_A, gait_b_from_a, write


@pytest.fixture(scope="module")
def gait_b(tmp_path_factory):
    from gaitopt.plot.kinematics import load_plot_model
    from gaitopt.plot.result import load_result

    d = tmp_path_factory.mktemp("phases")
    res = load_result(write(d / "b.json", gait_b_from_a()))
    return res, load_plot_model(res)


def test_toe_spans(gait_b, tmp_path):
    from gaitopt.plot.result import load_result

    res, _ = gait_b
    (tb,) = res.phase_boundaries()
    assert tb == pytest.approx(res.durations["flat"])
    assert res.toe_spans() == [(pytest.approx(tb), pytest.approx(res.t[-1]))]
    assert res.toe_angle_deg == 30.0 and not res.impactless
    a = load_result(write(tmp_path / "a.json", json.loads(GAIT_A.read_text())))
    assert a.toe_spans() == [] and a.phase_boundaries() == []


def _spans(ax):
    """(x0, x1) of the axis-spanning rectangles (axvspan) of an axes."""
    from matplotlib.patches import Rectangle

    out = []
    for p in ax.patches:
        if isinstance(p, Rectangle) and p.get_transform().contains_branch_seperately(ax.transData)[0]:
            x0 = p.get_x()
            out.append((x0, x0 + p.get_width()))
    return out


@pytest.mark.parametrize("module, func", [("forces", "plot_forces"), ("zmp", "plot_zmp"),
                                          ("joints", "plot_torques"), ("joints", "plot_angles")])
def test_every_time_plot_marks_the_toe_subphase(gait_b, module, func):
    import importlib

    res, model = gait_b
    fig = getattr(importlib.import_module(f"gaitopt.plot.{module}"), func)(res, model)
    (tb,) = res.phase_boundaries()
    axes = [ax for ax in fig.axes if ax.lines and ax.get_xlim()[1] <= res.t[-1] * 1.2 and ax.get_xlim()[0] < tb
            and ax.get_xlabel() != "x (mm), forward from the stance toe"]
    assert axes
    for ax in axes:
        vlines = [ln.get_xdata()[0] for ln in ax.lines
                  if len(ln.get_xdata()) == 2 and ln.get_xdata()[0] == ln.get_xdata()[1]]
        assert vlines == [pytest.approx(tb)], ax.get_title()
        spans = [s for s in _spans(ax) if s[0] == pytest.approx(tb)]
        assert spans == [(pytest.approx(tb), pytest.approx(res.t[-1]))], ax.get_title()


def test_zmp_jumps_to_the_toe_line(gait_b):
    """Fig. 6b: x_zmp vs time in the foot's extent [-L_p, 0] in the flat subphase, on the toe line x = 0
    in the toe subphase; the jump between the two is not drawn as a ramp."""
    from gaitopt.plot.zmp import PHASE_COLOR, plot_zmp

    res, model = gait_b
    fig = plot_zmp(res, model)
    axx = next(ax for ax in fig.axes if ax.get_ylabel() == "$x_{ZMP}$ (mm)")
    labels = [ln.get_label() for ln in axx.lines]
    assert "toe line x = 0" in labels
    toe_line = axx.lines[labels.index("toe line x = 0")]
    assert list(toe_line.get_ydata()) == [0.0, 0.0]
    flat = [ln for ln in axx.lines if ln.get_color() == PHASE_COLOR["flat"]]
    toe = [ln for ln in axx.lines if ln.get_color() == PHASE_COLOR["toe"]]
    assert len(flat) == 1 and len(toe) == 1
    y_flat, y_toe = np.asarray(flat[0].get_ydata()), np.asarray(toe[0].get_ydata())
    assert np.all(y_toe == 0.0) and len(y_toe) == int(np.sum(res.phase == "toe"))
    L_p = 1000 * (model.foot_x[1] - model.foot_x[0])
    assert np.all((y_flat >= -L_p - 1e-9) & (y_flat <= 0.0)) and y_flat.max() < -1.0  # within the sole
    assert np.asarray(toe[0].get_xdata())[0] > np.asarray(flat[0].get_xdata())[-1]  # separate runs
    foot = [s for s in axx.patches]
    assert any(p.get_label().startswith(f"stance foot, x in [{-L_p:.0f}, 0]") for p in foot)
