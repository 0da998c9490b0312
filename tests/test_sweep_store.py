"""The sweep's CSV and point files (gaitopt.sweep.store), the choice of the kept start, and the figures
and claims drawn from a CSV alone (synthetic rows; no solve)."""

import csv
import json

import pytest

from gaitopt.errors import InputError
from gaitopt.sweep.report import claims, render
from gaitopt.sweep.store import COLUMNS, SweepStore, read_csv
from gaitopt.sweep.tasks import best


def outcome(label, status, cost=1.0, viol=0.0, error=None):
    if status is None:
        return {"start": label, "result": None, "error": error, "wall_time_s": 1.0}
    res = {"gait": "A", "speed": 1.0, "status": status, "cost": cost, "step_length": 0.15, "step_width": 0.3,
           "durations": {"flat": 0.15, "toe": 0.0}, "toe_angle_deg": 0.0, "twist_deg": -5.0,
           "vertical_impulse_share": 0.1, "max_violation": viol, "failed": [] if status == "optimal" else ["torque"],
           "solver": {"return_status": "Solve_Succeeded", "stages": [{"iterations": 10}, {"iterations": 5}]}}
    return {"start": label, "result": res, "error": None, "wall_time_s": 2.5}


def test_best_keeps_the_cheapest_verified_optimum_else_the_least_violation():
    a, b, c = outcome("x", "optimal", 5.0), outcome("y", "optimal", 3.0), outcome("z", "not_converged", 1.0, 1e-2)
    assert best([a, b, c])["start"] == "y"
    d = outcome("w", "verification_failed", 9.0, 1e-4)
    assert best([c, d])["start"] == "w"
    e = outcome("e", None, error="SolveError: IK failed")
    assert best([e, c])["start"] == "z" and best([e])["start"] == "e"


def test_rows_are_written_atomically_sorted_and_merged_on_rerun(tmp_path):
    settings = {"nodes": 8}
    st = SweepStore(tmp_path, settings)
    st.put("B", 0.4, "grid", 8, outcome("cold", "optimal", 7.0), [outcome("cold", "optimal", 7.0)], {})
    kept = outcome("continuation:0.4", "not_converged", 2.0, 0.5)
    st.put("A", 0.8, "bisection", 8, kept, [outcome("cold", None, error="boom"), kept], {})
    rows = read_csv(tmp_path / "sweep.csv")
    assert [(r["gait"], r["speed"]) for r in rows] == [("A", "0.8"), ("B", "0.4")]
    assert list(rows[0]) == COLUMNS
    a = rows[0]
    assert a["status"] == "not_converged" and a["failed"] == "torque" and a["iterations"] == "15"
    assert a["starts"] == "cold=error;continuation:0.4=not_converged" and a["wall_time_s"] == "3.5"
    point = json.loads((tmp_path / a["json"]).read_text())
    assert point["sweep"]["starts"][0]["error"] == "boom" and point["status"] == "not_converged"
    assert not list(tmp_path.glob(".*.tmp"))
    # a rerun sees both points, replaces a re-solved one, keeps the other
    st2 = SweepStore(tmp_path, settings)
    assert st2.get("A", 0.80000001)["kind"] == "bisection" and st2.get("B", 0.4)["status"] == "optimal"
    st2.put("A", 0.8, "grid", 8, outcome("cold", "optimal", 4.0), [outcome("cold", "optimal", 4.0)], {})
    rows = read_csv(tmp_path / "sweep.csv")
    assert len(rows) == 2 and rows[0]["status"] == "optimal" and float(rows[0]["cost"]) == 4.0


def test_a_rerun_with_other_settings_is_refused(tmp_path):
    SweepStore(tmp_path, {"nodes": 8, "starts": 2})
    with pytest.raises(InputError, match=r"other settings \(nodes"):
        SweepStore(tmp_path, {"nodes": 20, "starts": 2})


def test_read_csv_errors(tmp_path):
    with pytest.raises(InputError, match="not found"):
        read_csv(tmp_path / "nope.csv")
    (tmp_path / "x.csv").write_text("a,b\n1,2\n")
    with pytest.raises(InputError, match="not a sweep CSV"):
        read_csv(tmp_path / "x.csv")


def synthetic(tmp_path):
    """A CSV where A = 100 v^2 + 40 and B = 60 v^2 + 64 (they cross at v = sqrt(0.6) = 0.775 m/s), A
    fails above 1.2 m/s, impactless B costs 3 % more than B, B's step length and toe angle grow."""
    rows = []
    for i in range(2, 21):
        v = round(0.1 * i, 4)
        for g, J in (("A", 100 * v * v + 40), ("B", 60 * v * v + 64), ("B-impactless", 1.03 * (60 * v * v + 64))):
            ok = not (g == "A" and v > 1.2)
            rows.append({"gait": g, "speed": repr(v), "status": "optimal" if ok else "not_converged",
                         "cost": repr(J), "step_length": repr(0.2 + 0.2 * v), "T_flat": "0.2",
                         "T_toe": "0.0" if g == "A" else repr(0.2 + (0.8 - v) * 0.1 if v < 0.8 else 0.2),
                         "toe_angle_deg": "0.0" if g == "A" else repr(10 + 10 * v)})
    path = tmp_path / "sweep.csv"
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS, restval="")
        w.writeheader()
        w.writerows(rows)
    return path


def test_claims_on_a_synthetic_sweep(tmp_path):
    cl = {c.key: c for c in claims(read_csv(synthetic(tmp_path)))}
    assert cl["crossing"].holds and cl["crossing"].value == pytest.approx(0.6 ** 0.5, abs=0.01)
    assert cl["max_speed"].holds and cl["max_speed"].value == pytest.approx(2.0 / 1.2)
    assert cl["impactless"].holds and cl["impactless"].value == pytest.approx(0.03)
    assert cl["step_length"].holds and cl["toe_angle"].holds and cl["duration"].holds
    text = render(read_csv(synthetic(tmp_path)), "sweep.csv")
    assert "| crossing |" in text and "commit" in text and "- A: 1.2 m/s (lowest failed above: 1.3 m/s)" in text


def test_claims_that_fail_say_so(tmp_path):
    path = synthetic(tmp_path)
    rows = read_csv(path)
    for r in rows:  # impactless B 30 % dearer than B
        if r["gait"] == "B-impactless":
            r["cost"] = repr(float(r["cost"]) * 1.3 / 1.03)
    assert {c.key: c for c in claims(rows)}["impactless"].holds is False
    for r in rows:  # A cheaper everywhere
        if r["gait"] == "B":
            r["cost"] = repr(float(r["cost"]) + 1000)
    assert {c.key: c for c in claims(rows)}["crossing"].holds is False
    assert claims([r for r in rows if r["gait"] == "A"])[0].holds is None


def test_plot_sweep_writes_png_and_pdf(tmp_path):
    from gaitopt.cli import main

    path = synthetic(tmp_path)
    assert main(["plot-sweep", str(path)]) == 0
    for name in ("fig9_cost", "fig10_gait_parameters"):
        for ext in ("png", "pdf"):
            assert (tmp_path / f"{name}.{ext}").stat().st_size > 1000
    assert main(["report", str(path), "--out", str(tmp_path / "REPORT.md")]) == 0
    assert "holds" in (tmp_path / "REPORT.md").read_text()


def test_a_rerun_may_add_a_seeded_gait_but_not_change_a_seed(tmp_path):
    SweepStore(tmp_path, {"nodes": 8, "seeds": {"A": "/a.json"}})
    SweepStore(tmp_path, {"nodes": 8, "seeds": {"B": "/b.json"}})
    assert json.loads((tmp_path / "sweep.json").read_text())["seeds"] == {"A": "/a.json", "B": "/b.json"}
    with pytest.raises(InputError, match="seed of A"):
        SweepStore(tmp_path, {"nodes": 8, "seeds": {"A": "/other.json"}})
