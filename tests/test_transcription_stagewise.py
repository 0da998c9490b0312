"""The stage-wise NLP of gait A (:mod:`gaitopt.transcription.stagewise`) is dt's NLP in another order:
on a point whose stages are consistent, dt's collocation rows vanish and the two costs agree; Fatrop
accepts its structure."""

import casadi as ca
import numpy as np
import pytest

from gaitopt.problem.gait import problem_of
from gaitopt.problem.spec import GaitSpec
from gaitopt.solve.steps import FirstGuess
from gaitopt.transcription import stagewise
from gaitopt.transcription.blocks import integral_block
from gaitopt.transcription.hermite_simpson import HermiteSimpson
from gaitopt.transcription.nlp import J_REF, transcribe

N = 4


@pytest.fixture(scope="module")
def case():
    problem = problem_of(GaitSpec("A", 1.0))
    method = HermiteSimpson(N)
    tp = transcribe(problem, method, elastic=False)
    guess = FirstGuess().guess(problem)
    tp.start_from(guess.trajectory, guess.values)
    sw = stagewise.build(problem, N)
    x = sw.pack(tp.layout.unpack(tp.layout.initial()))
    g = ca.Function("g", [sw.nlp["x"], sw.nlp["p"]], [sw.nlp["g"], sw.nlp["f"]])
    for rows, cols in sw.gaps():  # a forward sweep: each stage's next state from its own gap
        gx = np.array(g(x, [1.0, 1.0])[0]).ravel()
        x[cols] -= gx[rows]
    return problem, method, tp, sw, g, x


def test_the_forward_sweep_closes_every_gap(case):
    *_, sw, g, x = case
    gx = np.array(g(x, [1.0, 1.0])[0]).ravel()
    assert max(np.max(np.abs(gx[rows])) for rows, _ in sw.gaps()) < 1e-12


def test_dt_collocation_rows_vanish_on_consistent_stages(case):
    problem, method, tp, sw, g, x = case
    xdt = tp.layout.pack(sw.dt_values(x))
    gdt = np.array(tp.g_fn(xdt)).ravel()
    names = ("linear_acceleration", "interpolation_q", "interpolation_v", "collocation_q", "collocation_v")
    worst = max(np.max(np.abs(gdt[b.indices()])) for n in names for b in tp.rows_of(f"flat.{n}"))
    assert worst < 1e-10


def test_the_costs_agree(case):
    problem, method, tp, sw, g, x = case
    xdt = tp.layout.pack(sw.dt_values(x))
    integral = np.array(tp.quadratures[integral_block("flat")](xdt)).ravel()
    J_dt = sum(t.weight * integral[j] for j, t in enumerate(problem.costs)) / problem.speed
    J_sw = float(g(x, [1.0, 1.0])[1]) * J_REF
    assert J_sw == pytest.approx(J_dt, rel=1e-10)


def test_pack_and_dt_values_round_trip_the_knots(case):
    *_, sw, g, x = case
    assert np.allclose(sw.pack(sw.dt_values(x)), x, rtol=0, atol=1e-12)


def test_fatrop_accepts_the_structure(case):
    sw = case[3]
    assert len(sw.nx) == len(sw.nu) == len(sw.ng) == N + 1
    assert sum(sw.nx) + sum(sw.nu) == sw.nlp["x"].numel()
    assert sum(sw.nx[1:]) + sum(sw.ng) == sw.nlp["g"].numel()
    sw.solver("fatrop")  # the interface checks the Jacobian's blocks against (nx, nu, ng) and raises


def test_a_toe_phase_is_refused():
    with pytest.raises(ValueError, match="one flat-foot phase"):
        stagewise.build(problem_of(GaitSpec("B", 1.0)), N)


def test_the_experiment_script_refuses_bad_input(capsys):
    import importlib.util

    from gaitopt.provenance import repo_root

    spec = importlib.util.spec_from_file_location("fatrop_experiment", repo_root() / "scripts" / "fatrop_experiment.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert mod.main(["--nodes", "1"]) == 2
    assert mod.main(["--guess", "/nonexistent.json"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and "--nodes must be 2 to 60" in err[0] and "no such file" in err[1]
