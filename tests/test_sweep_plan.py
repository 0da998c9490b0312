"""The order of a sweep's points (gaitopt.sweep.plan): grid, stop rule, bisection, starts; no solve."""

import pytest

from gaitopt.errors import InputError
from gaitopt.sweep.plan import Request, gait_plan, parse_speeds, starts_for


def replay(speeds, feasible, **kw):
    """Drive a plan with rows that are optimal iff feasible(speed); return the requests and the result."""
    plan, reqs = gait_plan(speeds, **kw), []
    try:
        req = next(plan)
        while True:
            reqs.append(req)
            req = plan.send({"status": "optimal" if feasible(req.speed) else "not_converged"})
    except StopIteration as stop:
        return reqs, stop.value


def test_parse_speeds_range_includes_the_top_and_rounds():
    assert parse_speeds("0.2:2.4:0.1") == [round(0.2 + 0.1 * i, 4) for i in range(23)]
    assert parse_speeds("0.4:1.6:0.4") == [0.4, 0.8, 1.2, 1.6]
    assert parse_speeds("1.2, 0.4,0.8") == [0.4, 0.8, 1.2]
    assert parse_speeds("0.2:0.4:0.1,0.3,1.5") == [0.2, 0.3, 0.4, 1.5]


@pytest.mark.parametrize("text", ["a:b:c", "0.2:1:0", "-1,2", "", "0.5:0.2:0.1"])
def test_parse_speeds_rejects_bad_input(text):
    with pytest.raises(InputError, match="--speeds"):
        parse_speeds(text)


def test_grid_continues_from_the_nearest_optimum_and_stops_after_two_failures():
    speeds = [0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.4]
    reqs, (vmax, vfail) = replay(speeds, lambda v: v <= 0.65 and v != 0.4, tol=0.0125)
    grid = [r for r in reqs if r.kind == "grid"]
    assert [r.speed for r in grid] == [0.2, 0.4, 0.6, 0.8, 1.0]  # 0.8 and 1.0 fail: stop
    assert [r.continue_from for r in grid] == [None, 0.2, 0.2, 0.6, 0.6]  # 0.4 failed: skipped as source
    bis = [r for r in reqs if r.kind == "bisection"]
    assert [r.speed for r in bis] == [0.7, 0.65, 0.675, 0.6625]
    assert [r.continue_from for r in bis] == [0.6, 0.6, 0.65, 0.65]
    assert vmax == 0.65 and vfail == 0.6625 and vfail - vmax <= 0.0125


def test_failures_before_the_first_optimum_do_not_stop_the_grid():
    reqs, (vmax, vfail) = replay([0.2, 0.4, 0.6, 0.8], lambda v: v >= 0.6)
    assert [r.speed for r in reqs] == [0.2, 0.4, 0.6, 0.8]
    assert reqs[-1].continue_from == 0.6 and vmax == 0.8 and vfail is None  # the grid's top: a lower bound


def test_nothing_feasible():
    reqs, result = replay([0.2, 0.4], lambda v: False)
    assert [r.kind for r in reqs] == ["grid", "grid"] and result == (None, None)


def test_starts_in_order_of_preference():
    first = Request(0.2, "grid", None)
    later = Request(0.4, "grid", 0.2)
    labels = lambda starts: [s.label for s in starts]  # noqa: E731
    assert labels(starts_for("A", first, 2, [])) == ["cold", "cold-step:0.6"]
    assert labels(starts_for("A", first, 1, [], seed="/x/gait_A_1.00.json")) == ["seed:gait_A_1.00.json"]
    assert labels(starts_for("A", later, 1, [])) == ["continuation:0.2"]
    assert labels(starts_for("A", later, 2, [])) == ["continuation:0.2", "cold"]
    assert labels(starts_for("B-impactless", later, 4, ["B", "A"])) == ["continuation:0.2", "cold", "cross:B", "cross:A"]


def test_a_plan_started_mid_grid_goes_up_bisects_then_comes_down():
    reqs, (vmax, vfail) = replay([0.2, 0.4, 0.6, 0.8, 1.0], lambda v: v <= 0.7, start=0.6, stop_after=1, tol=0.1)
    assert [(r.speed, r.kind, r.continue_from) for r in reqs] == [
        (0.6, "grid", None), (0.8, "grid", 0.6), (0.7, "bisection", 0.6), (0.4, "grid", 0.6), (0.2, "grid", 0.4)]
    assert (vmax, vfail) == (0.7, 0.8)


@pytest.mark.parametrize("text, needle", [
    ("0.2:inf:0.1", "not a walking speed"),  # before: OverflowError traceback
    ("inf", "not a walking speed"),  # before: accepted, then points/A_inf.json and a ValueError traceback
    ("0.1:1e9:1e-9", "not a walking speed"),  # before: hung, building 1e18 speeds
    ("0.2:2.4:0.0002", "more than 1000 speeds"),  # before: 11001 points accepted
    ("0.2:2.4:0.00001", "STEP >= 0.0001"),  # finer than the store's 0.1 mm/s: speeds repeated
    ("nan", "not a walking speed"),
    ("1e308", "not a walking speed"),
    ("0.2:5.1:0.1", "not a walking speed"),
    ("0.005", "not a walking speed"),
    ("1:2", "LO:HI:STEP"),
    (",".join(f"{0.01 + 0.001 * i:.3f}" for i in range(1001)), "more than 1000 speeds"),
])
def test_parse_speeds_bounds(text, needle):
    with pytest.raises(InputError) as err:
        parse_speeds(text)
    msg = str(err.value)
    assert needle in msg and "--speeds" in msg and "\n" not in msg and len(msg) < 200, msg


def test_parse_speeds_accepts_its_bounds():
    from gaitopt.solve.cli import MAX_SPEED, MIN_SPEED
    from gaitopt.sweep.plan import MAX_SPEEDS

    assert parse_speeds(f"{MIN_SPEED},{MAX_SPEED}") == [MIN_SPEED, MAX_SPEED]
    speeds = parse_speeds("0.01:1.008:0.001,1.009")  # 999 + 1
    assert len(speeds) == MAX_SPEEDS == 1000 and speeds[-1] == 1.009
    assert len(parse_speeds("0.2:0.2001:0.0001")) == 2
