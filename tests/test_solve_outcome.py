"""One rule to keep one of several candidates (gaitopt.solve.outcome.select_best), on anything with a
status, a cost and a violation: outcomes, result files, a sweep's starts."""

from dataclasses import dataclass
import math

import pytest

from gaitopt.solve.outcome import StartKind, Status, select_best


@dataclass
class C:
    status: str
    cost: float = math.nan
    max_violation: float = math.inf


def test_verified_of_least_cost_first_then_converged_of_least_violation():
    a, b = C("optimal", 3.0, 0.0), C("optimal", 2.0, 0.0)
    f1, f2 = C("verification_failed", 1.0, 1e-2), C("verification_failed", 0.5, 1e-3)
    n1, e = C("not_converged", 0.1, 1e-6), C("error")
    assert select_best([f1, a, n1, b, e]) is b
    assert select_best([f1, n1, f2, e]) is f2  # converged beats not converged; then the least violation
    assert select_best([e, n1]) is n1
    assert select_best([e]) is e
    assert select_best([C("optimal", 2.0), C("optimal", 2.0)]).cost == 2.0  # ties keep the earlier
    t1, t2 = C("optimal", 2.0), C("optimal", 2.0)
    assert select_best([t1, t2]) is t1
    assert select_best([C("optimal", math.nan), b]) is b  # an undefined cost ranks last among optima
    with pytest.raises(ValueError):
        select_best([])


def test_status_and_start_kinds():
    assert [s.value for s in Status] == ["optimal", "verification_failed", "not_converged", "error"]
    assert Status("optimal") is Status.OPTIMAL and Status.OPTIMAL == "optimal"
    assert not StartKind.FIRST_GUESS.warm and StartKind.PREVIOUS.warm and StartKind.OTHER_GAIT.warm
