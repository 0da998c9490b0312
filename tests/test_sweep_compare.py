"""Two sweeps compared claim by claim and point by point (gaitopt.sweep.compare, `gaitopt report --against`),
on synthetic stores (no solve)."""

import pytest

from gaitopt.sweep.compare import compare_sweeps, method_label
from gaitopt.sweep.store import SweepStore, read_csv
from gaitopt.sweep.tasks import StartResult
from sweep_fakes import fake_result


def store(path, settings, scale_a=1.0, scale_b=1.0, impactless=1.03, a_at_1=None):
    """A = scale_a (100 v^2 + 40), B = scale_b (60 v^2 + 64), impactless B = impactless x B, 0.2-1.2 m/s
    (A at 1 m/s replaced by ``a_at_1``); B's step length and toe angle grow. Its CSV."""
    with SweepStore(path, settings) as st:
        for i in range(2, 13):
            v = round(0.1 * i, 4)
            b = scale_b * (60 * v * v + 64)
            a = a_at_1 if (a_at_1 is not None and v == 1.0) else scale_a * (100 * v * v + 40)
            for g, J in (("A", a), ("B", b), ("B-impactless", impactless * b)):
                r = fake_result(g, v, "optimal", J, 0.2 + 0.2 * v, 0.0 if g == "A" else 0.2,
                                0.0 if g == "A" else 10 + 10 * v)
                kept = StartResult("cold", 1.0, r)
                st.put(g, v, "grid", 8, kept, [kept], {})
    return path / "sweep.csv"


@pytest.fixture
def two(tmp_path):
    dt = store(tmp_path / "dt", {"nodes": 8}, a_at_1=500.0)
    spline = store(tmp_path / "spline", {"nodes": 8, "method": "spline"}, 1.5, 1.5, impactless=1.3)
    return dt, spline


def test_verdicts_say_which_transcription_a_claim_holds_for(two):
    dt, spline = two
    assert (method_label(dt), method_label(spline)) == ("dt", "spline")
    cmp = compare_sweeps(read_csv(dt), read_csv(spline), ("dt", "spline"))
    assert cmp.holds_for("crossing") == "both"  # A and B scaled alike: the same crossing, sqrt(0.6)
    assert cmp.verdicts["crossing"][1].value == pytest.approx(0.6 ** 0.5, abs=0.01)
    assert cmp.holds_for("impactless") == "dt"  # +3 % against +30 %
    assert cmp.holds_for("duration") == "both"
    assert set(cmp.verdicts) == {"crossing", "max_speed", "impactless", "step_length", "toe_angle", "duration"}


def test_points_verified_in_both_and_those_above(two):
    dt, spline = two
    cmp = compare_sweeps(read_csv(dt), read_csv(spline), ("dt", "spline"))
    assert len(cmp.pairs) == 3 * 11
    # dt costs 1/1.5 of the splines (impactless B 1.03 / (1.5 x 1.3)) everywhere but at A 1 m/s, where
    # 500 > 1.5 x 140 = 210
    assert cmp.above() == [("A", 1.0, 500.0, pytest.approx(210.0))]
    expected = {"A": 1 / 1.5, "B": 1 / 1.5, "B-impactless": 1.03 / (1.5 * 1.3)}
    for g, v, j1, j2 in cmp.pairs:
        if (g, v) != ("A", 1.0):
            assert j1 / j2 == pytest.approx(expected[g], rel=1e-9), (g, v)


def test_report_against_writes_both_columns(two, tmp_path):
    from gaitopt.cli import main

    dt, spline = two
    out = tmp_path / "REPORT.md"
    assert main(["report", str(dt), "--against", str(spline), "--out", str(out)]) == 0
    text = out.read_text()
    assert "## Against the spline sweep" in text and "| claim | dt | spline | holds for |" in text
    assert "| impactless | holds:" in text and text.count("| both |") >= 3
    assert "33 points; dt above spline at 1." in text and "| A | 1 | 500.0 | 210.0 | 2.381 |" in text
    # without --against: no comparison section
    assert main(["report", str(dt), "--out", str(out)]) == 0 and "Against" not in out.read_text()
