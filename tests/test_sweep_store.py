"""The sweep's CSV and point files (gaitopt.sweep.store), the choice of the kept start, and the figures
and claims drawn from a CSV alone (synthetic rows; no solve)."""

import json

import pytest

from gaitopt.errors import InputError
from gaitopt.solve.outcome import select_best
from gaitopt.sweep.figures import series
from gaitopt.sweep.report import claims, impactless_ratios, render
from gaitopt.sweep.store import COLUMNS, SweepStore, read_csv
from gaitopt.sweep.tasks import StartResult
from sweep_fakes import fake_result


def outcome(label, status, cost=1.0, viol=0.0, error=None, speed=1.0):
    if status is None:
        return StartResult(label, 1.0, None, error)
    return StartResult(label, 2.5, fake_result("A", speed, status, cost, 0.15, viol=viol, iterations=15))


def test_best_keeps_the_cheapest_verified_optimum_else_the_least_violation():
    """The sweep keeps a point's start by the library's one rule (select_best) on its StartResults."""
    a, b, c = outcome("x", "optimal", 5.0), outcome("y", "optimal", 3.0), outcome("z", "not_converged", 1.0, 1e-2)
    assert select_best([a, b, c]).start == "y"
    d = outcome("w", "verification_failed", 9.0, 1e-4)
    assert select_best([c, d]).start == "w"
    e = outcome("e", None, error="SolveError: IK failed")
    assert select_best([e, c]).start == "z" and select_best([e]).start == "e"


def test_rows_are_written_atomically_sorted_and_merged_on_rerun(tmp_path):
    settings = {"nodes": 8}
    with SweepStore(tmp_path, settings) as st:
        kept = outcome("cold", "optimal", 7.0, speed=0.4)
        st.put("B", 0.4, "grid", 8, kept, [kept], {})
        kept = outcome("continuation:0.4", "not_converged", 2.0, 0.5, speed=0.8)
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
    with SweepStore(tmp_path, settings) as st2:
        assert st2.get("A", 0.80000001)["kind"] == "bisection" and st2.get("B", 0.4)["status"] == "optimal"
        kept = outcome("cold", "optimal", 4.0, speed=0.8)
        st2.put("A", 0.8, "grid", 8, kept, [kept], {})
    rows = read_csv(tmp_path / "sweep.csv")
    assert len(rows) == 2 and rows[0]["status"] == "optimal" and float(rows[0]["cost"]) == 4.0


def test_a_rerun_with_other_settings_is_refused(tmp_path):
    SweepStore(tmp_path, {"nodes": 8, "starts": 2}).close()
    with pytest.raises(InputError, match=r"other settings \(nodes"):
        SweepStore(tmp_path, {"nodes": 20, "starts": 2})


def test_read_csv_errors(tmp_path):
    with pytest.raises(InputError, match="not found"):
        read_csv(tmp_path / "nope.csv")
    (tmp_path / "x.csv").write_text("a,b\n1,2\n")
    with pytest.raises(InputError, match="not a sweep CSV"):
        read_csv(tmp_path / "x.csv")


def point(gait, v, status, cost, step_length, t_toe, toe_angle):
    """The outcome of one start of a synthetic point."""
    return StartResult("cold", 1.0, fake_result(gait, v, status, cost, step_length, t_toe, toe_angle))


def synthetic(tmp_path):
    """A sweep store where A = 100 v^2 + 40 and B = 60 v^2 + 64 (they cross at v = sqrt(0.6) = 0.775 m/s),
    A fails above 1.2 m/s, impactless B costs 3 % more than B, B's step length and toe angle grow; its CSV."""
    with SweepStore(tmp_path, {"nodes": 8}) as st:
        for i in range(2, 21):
            v = round(0.1 * i, 4)
            for g, J in (("A", 100 * v * v + 40), ("B", 60 * v * v + 64), ("B-impactless", 1.03 * (60 * v * v + 64))):
                ok = not (g == "A" and v > 1.2)
                kept = point(g, v, "optimal" if ok else "not_converged", J, 0.2 + 0.2 * v,
                             0.0 if g == "A" else (0.2 + (0.8 - v) * 0.1 if v < 0.8 else 0.2),
                             0.0 if g == "A" else 10 + 10 * v)
                st.put(g, v, "grid", 8, kept, [kept], {})
    return tmp_path / "sweep.csv"


def test_claims_on_a_synthetic_sweep(tmp_path):
    cl = {c.key: c for c in claims(read_csv(synthetic(tmp_path)))}
    assert cl["crossing"].holds and cl["crossing"].value == pytest.approx(0.6 ** 0.5, abs=0.01)
    assert cl["max_speed"].holds and cl["max_speed"].value == pytest.approx(2.0 / 1.2)
    assert cl["impactless"].holds and cl["impactless"].value == pytest.approx(0.03)
    assert cl["step_length"].holds and cl["toe_angle"].holds and cl["duration"].holds
    text = render(read_csv(synthetic(tmp_path)), "sweep.csv")
    assert "| crossing |" in text and "commit" in text and "- A: 1.2 m/s (lowest failed above: 1.3 m/s)" in text
    # impactless B against B at every common speed: 1.03 by construction, 0.2 to 2.0 m/s
    ratios = impactless_ratios(series(read_csv(synthetic(tmp_path))))
    assert [round(v, 4) for v, *_ in ratios] == [round(0.1 * i, 4) for i in range(2, 21)]
    assert all(r == pytest.approx(1.03, rel=1e-9) and ji == pytest.approx(1.03 * jb) for _, jb, ji, r in ratios)
    assert "| 1.00 | 124.0 | 127.7 | 1.030 |" in text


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
    SweepStore(tmp_path, {"nodes": 8, "seeds": {"A": "/a.json"}}).close()
    SweepStore(tmp_path, {"nodes": 8, "seeds": {"B": "/b.json"}}).close()
    assert json.loads((tmp_path / "sweep.json").read_text())["seeds"] == {"A": "/a.json", "B": "/b.json"}
    with pytest.raises(InputError, match="seed of A"):
        SweepStore(tmp_path, {"nodes": 8, "seeds": {"A": "/other.json"}})


# --- issue 18, cause 4: a damaged store is detected on open ----------------------------------------

#: a small real store, made by `gaitopt sweep` with the fake start runner (tests/sweep_fakes.py): gaits A
#: and B-impactless at 0.8, 1.2 (optimal) and 1.6 m/s (not_converged); CSV lines 2-4 are A's, 5-7 B-impactless's
SWEEP = ["sweep", "--gaits", "A", "B-impactless", "--speeds", "0.8,1.2,1.6", "--starts", "1", "--nodes", "6",
         "--stop-after", "1", "--tol", "0.5", "--workers", "1"]


def _stable(rows):
    from gaitopt.sweep.store import VOLATILE

    return [{k: v for k, v in r.items() if k not in VOLATILE} for r in rows]


@pytest.fixture(scope="module")
def base_store(tmp_path_factory):
    import sweep_fakes
    from gaitopt.cli import main

    out = tmp_path_factory.mktemp("store") / "sweep"
    with pytest.MonkeyPatch.context() as mp:
        sweep_fakes.install(mp)
        assert main([*SWEEP, "--out", str(out)]) == 0
    assert [(r["gait"], r["speed"], r["status"]) for r in read_csv(out / "sweep.csv")] == [
        ("A", "0.8", "optimal"), ("A", "1.2", "optimal"), ("A", "1.6", "not_converged"),
        ("B-impactless", "0.8", "optimal"), ("B-impactless", "1.2", "optimal"),
        ("B-impactless", "1.6", "not_converged")]
    return out


def _replace_in_line(path, number, old: bytes, new: bytes):
    lines = path.read_bytes().split(b"\n")
    assert old in lines[number - 1], (old, lines[number - 1])
    lines[number - 1] = lines[number - 1].replace(old, new, 1)
    path.write_bytes(b"\n".join(lines))


def _truncate(path, keep):
    data = path.read_bytes()
    path.write_bytes(data[:keep(len(data))])


#: damage -> (make it, the line of the damaged row or None (damage of the store itself), text of the message)
DAMAGES = {
    "\\xff bytes in a row": (lambda d: _replace_in_line(d / "sweep.csv", 3, b"optimal", b"opt\xff\xfeal"), 3,
                             "not UTF-8"),
    "a speed 'fast'": (lambda d: _replace_in_line(d / "sweep.csv", 3, b"A,1.2,", b"A,fast,"), 3, "speed 'fast'"),
    "last row cut short": (lambda d: _truncate(d / "sweep.csv", lambda n: n - 12), 7, "json"),
    "truncated point": (lambda d: _truncate(d / "points" / "A_0.8000.json", lambda n: n // 2), 2, "invalid JSON"),
    "deleted point": (lambda d: (d / "points" / "B-impactless_1.2000.json").unlink(), 6, "not found"),
    "point of another row": (lambda d: (d / "points" / "A_1.6000.json").write_bytes(
        (d / "points" / "A_1.2000.json").read_bytes()), 4, "speed"),
    "truncated sweep.json": (lambda d: _truncate(d / "sweep.json", lambda n: n // 2), None, "sweep.json is damaged"),
}


def _one_line(text):
    assert text.startswith("gaitopt: error: ") and text.count("\n") == 1, text
    return text


@pytest.mark.parametrize("case", DAMAGES)
def test_a_damaged_store_is_detected_refused_by_readers_and_repaired_by_the_sweep(
        base_store, tmp_path, capsys, monkeypatch, case):
    """Before: tracebacks from the rerun, `report` and `plot-sweep` (UnicodeDecodeError, ValueError,
    JSONDecodeError), a row cut short reported "already done" and left corrupt, a damaged point drawn.
    Now the readers refuse the store naming the row; the sweep drops the row (saying so) and solves its
    point again, or refuses a store whose settings it cannot read; nothing else is changed."""
    import shutil

    import sweep_fakes
    from gaitopt.cli import main

    damage, line, needle = DAMAGES[case]
    out = tmp_path / "sweep"
    shutil.copytree(base_store, out)
    damage(out)
    where = f"sweep.csv line {line}" if line else "sweep.json"
    with pytest.raises(InputError) as err:
        read_csv(out / "sweep.csv")
    assert where in str(err.value) and needle in str(err.value) and "\n" not in str(err.value), str(err.value)
    before = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert main(["report", str(out / "sweep.csv"), "--out", str(tmp_path / "REPORT.md")]) == 2
    assert where in _one_line(capsys.readouterr().err)
    assert main(["plot-sweep", str(out / "sweep.csv")]) == 2
    assert where in _one_line(capsys.readouterr().err)
    assert not (tmp_path / "REPORT.md").exists() and {p.relative_to(out): p.read_bytes() for p in out.rglob("*")
                                                        if p.is_file()} == before  # the readers change nothing
    sweep_fakes.install(monkeypatch)
    status = main([*SWEEP, "--out", str(out)])
    err = capsys.readouterr().err
    if line is None:  # the store's settings are unknown: refused, untouched
        assert status == 2 and where in _one_line(err.splitlines(keepends=True)[-1])
        assert {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()} == before
        return
    assert status == 0, err
    warnings = [ln for ln in err.splitlines() if ln.startswith("gaitopt: warning: ")]
    assert len(warnings) == 1 and f"line {line}" in warnings[0] and "solved again" in warnings[0], err
    assert "5 already done" in err  # only the damaged point was computed again
    assert _stable(read_csv(out / "sweep.csv")) == _stable(read_csv(base_store / "sweep.csv"))


def test_a_fifo_in_the_store_does_not_hang(base_store, tmp_path, capsys):
    import os
    import shutil

    out = tmp_path / "sweep"
    shutil.copytree(base_store, out)
    (out / "points" / "A_1.2000.json").unlink()
    os.mkfifo(out / "points" / "A_1.2000.json")
    with pytest.raises(InputError, match="line 3.*FIFO"):
        read_csv(out / "sweep.csv")


# --- property: any mutation of a valid store gives a valid store or a one-line InputError ---------------

pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, event, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

_json_values = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(-(10 ** 400), 10 ** 400), st.floats(allow_nan=True),
              st.text(max_size=8), st.sampled_from(["A", "B-impactless", "optimal", "error", 0.8, 1.2, 110.0, 112.0])),
    lambda inner: st.one_of(st.lists(inner, max_size=3), st.dictionaries(st.text(max_size=5), inner, max_size=3)),
    max_leaves=5)
_cells = st.one_of(st.text(max_size=12), st.sampled_from(["", "fast", "nan", "inf", "-1", "1e308", "0.8", "1.2",
                                                          "optimal", "A", "B", '"', ",", "points/A_0.8000.json"]))


@st.composite
def mutation(draw):
    """A function mutating a copy of the store: the bytes of any of its files (flipped, inserted, deleted,
    truncated), a CSV cell, a value or key of a point's or the settings' JSON, a file deleted."""
    kind = draw(st.sampled_from(["bytes", "truncate", "cell", "json-value", "json-delete", "delete"]))
    target = draw(st.sampled_from(["sweep.csv", "sweep.json", "points/A_0.8000.json", "points/A_1.6000.json",
                                   "points/B-impactless_1.2000.json"]))
    if kind == "bytes":
        ops = draw(st.lists(st.tuples(st.floats(0, 1, exclude_max=True), st.sampled_from(["flip", "insert", "delete"]),
                                      st.integers(0, 255)), min_size=1, max_size=4))

        def apply(d):
            data = bytearray((d / target).read_bytes())
            for where, op, b in ops:
                i = int(where * len(data))
                if op == "insert":
                    data.insert(i, b)
                elif data:
                    if op == "flip":
                        data[i] = b
                    else:
                        del data[i]
            (d / target).write_bytes(bytes(data))
    elif kind == "truncate":
        keep = draw(st.floats(0, 1))

        def apply(d):
            data = (d / target).read_bytes()
            (d / target).write_bytes(data[:int(keep * len(data))])
    elif kind == "cell":
        line, column, value = draw(st.integers(0, 6)), draw(st.integers(0, len(COLUMNS) - 1)), draw(_cells)

        def apply(d):
            import csv
            import io

            rows = list(csv.reader(io.StringIO((d / "sweep.csv").read_text(), newline="")))
            rows[line][column] = value
            buf = io.StringIO()
            csv.writer(buf, lineterminator="\n").writerows(rows)
            (d / "sweep.csv").write_text(buf.getvalue())
    elif kind in ("json-value", "json-delete"):
        json_target = target if target != "sweep.csv" else "points/A_0.8000.json"
        key = draw(st.sampled_from(["gait", "speed", "status", "cost", "sweep", "sweep.gait", "nodes", "seeds", "x"]))
        value = draw(_json_values)

        def apply(d):
            doc = json.loads((d / json_target).read_text())
            holder, k = (doc.get("sweep"), "gait") if key == "sweep.gait" else (doc, key)
            if isinstance(holder, dict):
                if kind == "json-delete":
                    holder.pop(k, None)
                else:
                    holder[k] = value
            (d / json_target).write_text(json.dumps(doc))
    else:
        def apply(d):
            (d / target).unlink()
    return apply


@settings(max_examples=200, derandomize=True, database=None, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(mutate=mutation())
def test_any_mutation_gives_a_valid_store_or_a_one_line_input_error(base_store, mutate):
    import io as _io
    import shutil
    import tempfile
    from pathlib import Path

    from gaitopt.sweep.integrity import scan

    settings_ = json.loads((base_store / "sweep.json").read_text())
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "sweep"
        shutil.copytree(base_store, out)
        mutate(out)
        try:  # a reader: the rows of a valid store, or a one-line InputError
            rows = read_csv(out / "sweep.csv")
            assert scan(out).damaged == [] and len(rows) == len(scan(out).rows)
        except InputError as e:
            assert str(e) and "\n" not in str(e) and "\r" not in str(e), repr(str(e))
        stream = _io.StringIO()
        try:  # the writer: refuses in one line, or repairs into a valid store, saying which rows it dropped
            with SweepStore(out, settings_, stream) as store:
                kept = len(store.rows)
        except InputError as e:
            assert str(e) and "\n" not in str(e) and "\r" not in str(e), repr(str(e))
            event("the sweep refuses the store")
            return
        event(f"the sweep keeps {kept} of 6 rows")
        assert all(ln.startswith("gaitopt: warning: damaged sweep store: ") for ln in stream.getvalue().splitlines())
        if not (out / "sweep.csv").exists():  # deleted: a store without rows (its points are solved again)
            assert kept == 0
            return
        found = scan(out)
        assert found.damaged == [] and len(found.rows) == kept
        assert len(read_csv(out / "sweep.csv")) == kept
