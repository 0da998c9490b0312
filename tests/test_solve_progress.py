"""gaitopt.solve.progress.ProgressPrinter: on a terminal one line rewritten in place, elsewhere a line every
``every`` seconds, a line per finished stage, nothing when quiet. A fake clock, no solve."""

import io
from types import SimpleNamespace

import pytest

from gaitopt.solve import progress
from gaitopt.solve.outcome import StartKind
from gaitopt.transcription.methods import MethodSpec
from gaitopt.transcription.nlp import J_REF


class Clock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


@pytest.fixture
def clock(monkeypatch):
    c = Clock()
    monkeypatch.setattr(progress.time, "perf_counter", c)
    return c


def stage():
    result = SimpleNamespace(status="Solve_Succeeded", iterations=73, wall_time=12.6, cost=2314.9)
    return SimpleNamespace(gait="A", method=MethodSpec("dt", 20), start=StartKind.PREVIOUS, result=result,
                           build_time=0.3, elastic_scale=1.0)


def test_a_pipe_gets_a_line_every_period_and_one_per_stage(clock):
    out = io.StringIO()
    p = progress.ProgressPrinter(out, every=10.0, tty=False)
    for it in range(30):  # one iteration a second
        p.live("A dt", it, 2.0 / J_REF, 1e-3)
        clock.t += 1.0
    lines = out.getvalue().splitlines()
    # the label's first iteration restarts the clock; then a line at 10 and 20 s
    assert [line.split(",")[0].strip() for line in lines] == ["A dt: iteration   10", "A dt: iteration   20"]
    assert "cost        2.0" in lines[0] and "violation  1.0e-03" in lines[0] and lines[0].endswith("10.0 s")
    p.stage_done(stage())
    last = out.getvalue().splitlines()[-1]
    assert last == ("  stage A dt (N = 20) from previous: Solve_Succeeded, 73 iterations, 12.6 s (build 0.3 s), "
                    "cost 2314.9")


def test_a_terminal_rewrites_one_line_and_clears_it_for_the_stage(clock):
    out = io.StringIO()
    p = progress.ProgressPrinter(out, tty=True)
    p.live("B dt", 0, 1.0, 0.5)
    clock.t += 0.5
    p.live("B dt", 1, 1.0, 0.25)
    text = out.getvalue()
    assert "\n" not in text and text.count("\r") == 2 and "iteration    1" in text.split("\r")[-1]
    p.stage_done(stage())
    text = out.getvalue()
    # the running line is blanked (\r, spaces, \r) before the stage's line, which ends with a newline
    assert text.endswith("cost 2314.9\n") and "\r" + " " * len(text.split("\r")[2].rstrip()) in text


def test_quiet_prints_nothing(clock):
    out = io.StringIO()
    p = progress.ProgressPrinter(out, quiet=True, every=0.0, tty=False)
    for it in range(3):
        p.live("A dt", it, 1.0, 0.1)
        clock.t += 20.0
    p.stage_done(stage())
    assert out.getvalue() == ""
