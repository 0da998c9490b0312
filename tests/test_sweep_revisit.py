"""The sweep's revisits (``gaitopt sweep --revisit``; gaitopt.sweep.plan, SweepStore.revisit): every point
restarted from the neighbours' optima it did not start from, the better kept, every start recorded; a
rerun adds them to a sweep made without them, and ends with the CSV of a sweep made with them. No solve:
the fake start runner of tests/sweep_fakes.py, with a cost that depends on the side it starts from."""

import json

import pytest

from gaitopt.sweep.plan import gait_plan, started_from
from gaitopt.sweep.store import VOLATILE, read_csv


def replay(speeds, feasible, **kw):
    """Drive a plan with rows that record their starts (continuation from the request's source); a
    revisit of a point is feasible if ``feasible(speed, source)``."""
    plan, reqs, rows = gait_plan(speeds, **kw), [], {}
    try:
        req = next(plan)
        while True:
            reqs.append(req)
            label = f"continuation:{req.continue_from:g}" if req.continue_from is not None else "cold"
            old = rows.get(req.speed)
            ok = feasible(req.speed, req.continue_from) or (old is not None and old["status"] == "optimal")
            starts = (old["starts"] + ";" if old else "") + f"{label}={'optimal' if ok else 'not_converged'}"
            rows[req.speed] = {"status": "optimal" if ok else "not_converged", "starts": starts}
            req = plan.send(rows[req.speed])
    except StopIteration as stop:
        return reqs, stop.value


def test_revisits_start_each_point_from_the_side_it_did_not_and_fill_a_hole():
    # 0.4 fails from 0.6 (its continuation on the way down) and verifies from 0.2 (its revisit)
    feasible = lambda v, src: not (v == 0.4 and src == 0.6)  # noqa: E731
    reqs, (vmax, vfail) = replay([0.2, 0.4, 0.6, 0.8, 1.0], feasible, start=0.6, revisit=True)
    assert [(r.speed, r.continue_from) for r in reqs if r.kind == "grid"] == [
        (0.6, None), (0.8, 0.6), (1.0, 0.8), (0.4, 0.6), (0.2, 0.6)]
    assert [(r.speed, r.continue_from) for r in reqs if r.kind == "revisit"] == [
        (0.4, 0.2), (0.6, 0.4), (0.6, 0.8), (0.8, 1.0)]
    assert (vmax, vfail) == (1.0, None)
    reqs, _ = replay([0.2, 0.4, 0.6], feasible, start=0.6)
    assert not [r for r in reqs if r.kind == "revisit"]  # off by default


def test_started_from_reads_the_starts_column():
    assert started_from({"starts": "continuation:1=optimal;cold=verification_failed"}) == {"continuation:1", "cold"}
    assert started_from({"starts": ""}) == set() and started_from(None) == set()


def _fake_run_start(task):
    """The fake runner's result, 20 cheaper when a point starts from a faster neighbour."""
    import sweep_fakes

    from gaitopt.sweep.tasks import StartResult

    src = task.start.source_speed
    cost = 100.0 + 10.0 * task.speed - (20.0 if src is not None and src > task.speed else 0.0)
    return StartResult(task.start.label, 0.01, sweep_fakes.fake_result(task.gait, task.speed, "optimal", cost))


ARGS = ["sweep", "--gaits", "A", "--speeds", "0.8,1.0,1.2", "--starts", "1", "--nodes", "6", "--workers", "1",
        "--seed", "A={seed}"]


@pytest.fixture
def fake(monkeypatch):
    import gaitopt.sweep.runner as runner

    monkeypatch.setattr(runner, "run_start", _fake_run_start)


def _stable(path):
    return [{k: v for k, v in r.items() if k not in VOLATILE} for r in read_csv(path)]


def test_a_revisit_keeps_the_better_start_and_records_both(fake, tmp_path, capsys):
    from gaitopt.cli import main
    from gaitopt.provenance import repo_root

    seed = repo_root() / "results" / "hydroid-anthropometric" / "gait_A_1.00.json"
    args = [a.format(seed=seed) for a in ARGS]
    assert main([*args, "--out", str(tmp_path / "plain")]) == 0
    capsys.readouterr()
    assert main([*args, "--revisit", "--out", str(tmp_path / "plain")]) == 0  # a rerun adds the revisits
    assert "0 points computed (3 already done), 2 revisits, 0 not optimal" in capsys.readouterr().err
    assert main([*args, "--revisit", "--out", str(tmp_path / "fresh")]) == 0
    rows = {float(r["speed"]): r for r in read_csv(tmp_path / "fresh" / "sweep.csv")}
    # 1.0 (the seed's point) and 0.8 (continued from 1.0 on the way down) start from 1.2 and from 1.0 again:
    # the seed's point is now 20 cheaper, kept from its revisit; both starts are in its row and JSON
    one = rows[1.0]
    assert one["start"] == "continuation:1.2" and float(one["cost"]) == pytest.approx(90.0)
    assert started_from(one) == {f"seed:{seed.name}", "continuation:0.8", "continuation:1.2"}
    sweep = json.loads((tmp_path / "fresh" / one["json"]).read_text())["sweep"]
    assert [s["start"] for s in sweep["starts"]] == [f"seed:{seed.name}", "continuation:0.8", "continuation:1.2"]
    assert sweep["revisits"] == ["continuation:0.8", "continuation:1.2"] and sweep["start"] == "continuation:1.2"
    assert rows[1.2]["start"] == "continuation:1" and float(rows[1.2]["cost"]) == pytest.approx(112.0)
    assert _stable(tmp_path / "plain" / "sweep.csv") == _stable(tmp_path / "fresh" / "sweep.csv")
    before = (tmp_path / "fresh" / "sweep.csv").read_text()
    capsys.readouterr()
    assert main([*args, "--revisit", "--out", str(tmp_path / "fresh")]) == 0  # nothing left to do
    assert "0 points computed (3 already done), 0 revisits" in capsys.readouterr().err
    assert (tmp_path / "fresh" / "sweep.csv").read_text() == before


def test_cross_revisits_start_a_gait_from_each_restricting_gaits_optimum_once():
    from gaitopt.sweep.plan import RESTRICTS, cross_revisits, restricting

    assert RESTRICTS == {"B-impactless": ("B",)}  # every impactless gait B is a gait B
    assert restricting("B", ["A", "B", "B-impactless"]) == ["B-impactless"]
    assert restricting("A", ["A", "B", "B-impactless"]) == [] == restricting("B-impactless", ["B", "B-impactless"])
    own = {0.4: {"status": "optimal", "starts": "cold=optimal"},
           0.8: {"status": "not_converged", "starts": "cold=not_converged"},
           1.2: {"status": "optimal", "starts": "cold=optimal;cross:B-impactless=optimal"}}
    src = {0.4: {"status": "optimal"}, 0.8: {"status": "optimal"}, 1.2: {"status": "optimal"}}
    reqs = cross_revisits("B", own, {"B-impactless": src})
    # 1.2 started from it already; a failed point is revisited too (the source may repair it)
    assert [(r.speed, r.kind, r.source_gait, r.start().label) for r in reqs] == [
        (0.4, "revisit", "B-impactless", "cross:B-impactless"), (0.8, "revisit", "B-impactless", "cross:B-impactless")]
    src[0.8] = {"status": "verification_failed"}
    assert [r.speed for r in cross_revisits("B", own, {"B-impactless": src})] == [0.4]  # only from an optimum


def _fake_cross_start(task):
    """The fake runner's result: gait B 30 cheaper when it starts from impactless B's optimum."""
    import sweep_fakes

    from gaitopt.sweep.tasks import StartResult

    cost = 100.0 + 10.0 * task.speed - (30.0 if task.start.label == "cross:B-impactless" else 0.0)
    return StartResult(task.start.label, 0.01, sweep_fakes.fake_result(task.gait, task.speed, "optimal", cost))


def test_a_sweep_revisits_gait_b_from_impactless_b_and_a_rerun_reproduces_it(monkeypatch, tmp_path, capsys):
    import gaitopt.sweep.runner as runner
    from gaitopt.cli import main

    monkeypatch.setattr(runner, "run_start", _fake_cross_start)
    args = ["sweep", "--gaits", "B", "B-impactless", "--speeds", "0.8,1.0", "--starts", "1", "--nodes", "6",
            "--workers", "1"]
    assert main([*args, "--out", str(tmp_path / "plain")]) == 0
    assert not any("cross:" in r["starts"] for r in read_csv(tmp_path / "plain" / "sweep.csv"))  # off by default
    capsys.readouterr()
    assert main([*args, "--revisit", "--out", str(tmp_path / "plain")]) == 0  # a rerun adds them
    assert "0 points computed (4 already done), 4 revisits" in capsys.readouterr().err  # 2 neighbours + 2 cross
    rows = {(r["gait"], float(r["speed"])): r for r in read_csv(tmp_path / "plain" / "sweep.csv")}
    for v in (0.8, 1.0):
        b = rows[("B", v)]
        assert b["start"] == "cross:B-impactless" and float(b["cost"]) == pytest.approx(70.0 + 10.0 * v)
        assert "cross:B-impactless" in started_from(b)
        assert not any(s.startswith("cross:") for s in started_from(rows[("B-impactless", v)]))
    assert main([*args, "--revisit", "--out", str(tmp_path / "fresh")]) == 0
    assert _stable(tmp_path / "plain" / "sweep.csv") == _stable(tmp_path / "fresh" / "sweep.csv")
    capsys.readouterr()
    assert main([*args, "--revisit", "--out", str(tmp_path / "fresh")]) == 0  # nothing left to do
    assert "0 points computed (4 already done), 0 revisits" in capsys.readouterr().err


def _fake_bisection_start(task):
    """The fake runner's result: gait A fails from 1.6 m/s up, and at 1.5 m/s when it continues from 1.4."""
    import sweep_fakes

    from gaitopt.sweep.tasks import StartResult

    ok = task.speed < 1.6 - 1e-9 and not (task.speed == 1.5 and task.start.source_speed == 1.4)
    res = sweep_fakes.fake_result(task.gait, task.speed, "optimal" if ok else "not_converged", 100.0 + task.speed,
                                  viol=0.0 if ok else 0.5)
    return StartResult(task.start.label, 0.01, res)


def test_a_rerun_replays_the_bisection_as_it_ran_when_a_revisit_repaired_one_of_its_points(
        monkeypatch, tmp_path, capsys):
    """The bisection fails at 1.5 m/s (from 1.4), stops at 1.45 (TOL 0.05); the revisit repairs 1.5 (from
    1.45). A rerun must send the plan 1.5's first-pass status (SweepStore.as_of), not bisect 1.5-1.6 anew."""
    import gaitopt.sweep.runner as runner
    from gaitopt.cli import main

    monkeypatch.setattr(runner, "run_start", _fake_bisection_start)
    args = ["sweep", "--gaits", "A", "--speeds", "1.4,1.6,1.8", "--starts", "1", "--nodes", "6", "--workers", "1",
            "--tol", "0.05", "--revisit", "--out", str(tmp_path / "s")]
    assert main(args) == 0
    rows = {float(r["speed"]): r for r in read_csv(tmp_path / "s" / "sweep.csv")}
    assert sorted(rows) == [1.4, 1.45, 1.5, 1.6, 1.8]
    assert rows[1.5]["status"] == "optimal" and rows[1.5]["start"] == "continuation:1.45"
    before = (tmp_path / "s" / "sweep.csv").read_text()
    capsys.readouterr()
    assert main(args) == 0
    assert "0 points computed (5 already done), 0 revisits" in capsys.readouterr().err
    assert (tmp_path / "s" / "sweep.csv").read_text() == before


def test_as_of_gives_the_status_a_point_had_after_a_start(tmp_path):
    from gaitopt.sweep.store import SweepStore

    (tmp_path / "p.json").write_text(json.dumps({"sweep": {"revisits": ["continuation:1.45"]}}))
    store = SweepStore.__new__(SweepStore)
    store.out = tmp_path
    row = {"status": "optimal", "json": "p.json",
           "starts": "continuation:1.4=not_converged;continuation:1.45=optimal;cross:B-impactless=optimal"}
    first = store.as_of(row)  # its first pass
    assert (first["status"], first["starts"]) == ("not_converged", "continuation:1.4=not_converged")
    assert store.as_of(row, "continuation:1.4") == first
    after = store.as_of(row, "continuation:1.45")
    assert (after["status"], after["starts"]) == ("optimal", "continuation:1.4=not_converged;continuation:1.45=optimal")
    assert store.as_of(row, "cross:B-impactless") is row


def test_cross_revisits_in_parallel_workers_give_the_serial_csv(tmp_path):
    """The cross revisits of a gait run all at once (one chain each): on 2 worker processes the CSV is
    the one of 1 worker, every point of B revisited from impactless B (the fake runner of sweep_fakes)."""
    import os
    import subprocess
    import sys

    import sweep_fakes

    args = ["sweep", "--gaits", "B", "B-impactless", "--speeds", "0.8,1.0,1.2", "--starts", "1", "--nodes", "6",
            "--revisit"]
    env = {**os.environ, "FAKE_START_S": "0.2"}
    for w in ("1", "2"):
        done = subprocess.run([sys.executable, "-c", sweep_fakes.DRIVER, *args, "--workers", w, "--out",
                               str(tmp_path / w)], env=env, capture_output=True, text=True, timeout=120)
        assert done.returncode == 0, done.stderr[-2000:]
    rows = read_csv(tmp_path / "2" / "sweep.csv")
    assert all("cross:B-impactless" in started_from(r) for r in rows if r["gait"] == "B")
    assert _stable(tmp_path / "1" / "sweep.csv") == _stable(tmp_path / "2" / "sweep.csv")
