"""The pipeline's steps compose (gaitopt.solve.steps): histories thread through, MultiStart keeps the
best by select_best with the others' stages before it, FirstUsable and WhenUsable fall back, Retime and
FromGait hand a related problem's optimum over. No NLP is solved: the steps are composed with fake
ones, as a user's own step would be."""

from dataclasses import dataclass, field

import pytest

from gaitopt.errors import InputError
from gaitopt.solve.outcome import Status
from gaitopt.solve.stage import SolveContext
from gaitopt.solve.steps import FirstUsable, FromGait, MultiStart, Retime, Sequence, WhenUsable, converged, usable


@dataclass
class FakeResult:
    success: bool = True
    max_scaled_violation: float = 0.0


@dataclass
class FakeStage:
    name: str
    result: FakeResult = field(default_factory=FakeResult)


@dataclass
class FakeOutcome:
    stages: list
    status: Status = Status.OPTIMAL
    cost: float = 1.0
    max_violation: float = 0.0
    problem: object = None

    @property
    def final(self):
        return self.stages[-1]


@dataclass(frozen=True)
class Fake:
    """A step that appends one stage named ``name`` to the previous history, with a given verdict."""

    name: str
    status: Status = Status.OPTIMAL
    cost: float = 1.0
    violation: float = 0.0
    converged: bool = True

    def run(self, problem, previous, ctx):
        history = list(previous.stages) if previous is not None else []
        stage = FakeStage(self.name, FakeResult(self.converged, self.violation))
        return FakeOutcome(history + [stage], self.status, self.cost, self.violation, problem)


def names(out):
    return [s.name for s in out.stages]


CTX = SolveContext()


def test_sequence_threads_the_history():
    out = Sequence((Fake("a"), Fake("b"), Fake("c"))).run("P", None, CTX)
    assert names(out) == ["a", "b", "c"] and out.problem == "P"


def test_multistart_keeps_the_cheapest_verified_and_puts_it_last():
    start = Fake("spline").run("P", None, CTX)
    ms = MultiStart((Fake("warm", cost=3.0), Fake("cold", cost=2.0), Fake("bad", Status.VERIFICATION_FAILED, 0.5)))
    out = ms.run("P", start, CTX)
    assert out.cost == 2.0
    assert names(out) == ["spline", "warm", "bad", "cold"]  # the others' stages first, the kept one last


def test_multistart_without_a_verified_optimum_keeps_the_least_violation():
    ms = MultiStart((Fake("x", Status.NOT_CONVERGED, 9.0, 1e-3, False),
                     Fake("y", Status.VERIFICATION_FAILED, 9.0, 5e-2),
                     Fake("z", Status.VERIFICATION_FAILED, 9.0, 1e-2)))
    assert names(ms.run("P", None, CTX))[-1] == "z"  # converged beats not converged, then the least violation


def test_when_usable_falls_back_and_multistart_skips_a_skipped_branch():
    bad = Fake("spline", converged=False, violation=1.0).run("P", None, CTX)
    assert not usable(bad)
    out = WhenUsable(Fake("warm"), Fake("cold")).run("P", bad, CTX)
    assert names(out) == ["spline", "cold"]
    out = MultiStart((WhenUsable(Fake("warm")), Fake("cold"))).run("P", bad, CTX)
    assert names(out) == ["spline", "cold"]
    nearly = Fake("spline", converged=False, violation=1e-6).run("P", None, CTX)  # capped but nearly feasible
    assert usable(nearly) and names(WhenUsable(Fake("warm"), Fake("cold")).run("P", nearly, CTX))[-1] == "warm"
    with pytest.raises(InputError):
        MultiStart((WhenUsable(Fake("warm")),)).run("P", bad, CTX)


def test_first_usable_stops_at_the_first_usable_branch():
    out = FirstUsable((Fake("a", converged=False, violation=1.0), Fake("b"), Fake("c"))).run("P", None, CTX)
    assert names(out) == ["a", "b"]


def test_first_usable_with_converged_passes_over_a_nearly_feasible_stop():
    """A stop at the iteration cap with every constraint nearly satisfied is usable as a warm start, but
    ``accept=converged`` asks for Ipopt's convergence: the next branch runs (a toe gait's graded mesh,
    then the uniform one)."""
    capped = Fake("graded", converged=False, violation=1e-6)
    assert usable(capped.run("P", None, CTX))
    assert names(FirstUsable((capped, Fake("uniform"))).run("P", None, CTX)) == ["graded"]
    assert names(FirstUsable((capped, Fake("uniform")), accept=converged).run("P", None, CTX)) == ["graded", "uniform"]


def test_from_gait_solves_the_related_problem_first_and_hands_its_optimum_over():
    seen = {}

    def transform(problem, other):
        seen["other"] = other.problem
        return other

    out = FromGait(lambda p: p + "-flat", Fake("A"), transform, Sequence((Fake("B coarse"), Fake("B fine")))).run(
        "B", None, CTX)
    assert seen["other"] == "B-flat" and out.problem == "B"
    assert names(out) == ["A", "B coarse", "B fine"]


def test_retime_needs_a_previous_optimum():
    with pytest.raises(InputError):
        Retime(lambda p, o: o).run("P", None, CTX)
