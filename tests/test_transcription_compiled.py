"""Compiled per-point Functions: equal to the interpreted ones, cached, and a clear error without a
compiler."""

import casadi as ca
import numpy as np
import pytest

import gaitopt.transcription.compiled as compiled
from gaitopt.errors import SolveError
from gaitopt.problem import gait_a
from gaitopt.transcription.nlp import node_function


def _small():
    x, y = ca.SX.sym("x", 3), ca.SX.sym("y")
    e = ca.sin(x) * y + ca.sumsqr(x) * ca.exp(-y)
    return ca.Function("small_hess", [x, y], [ca.hessian(ca.sum1(e), x)[0], ca.jacobian(e, x)])


def test_compiled_equals_interpreted_and_is_cached(tmp_path, monkeypatch):
    f = _small()
    (fc,) = compiled.compile_functions([f], cache=tmp_path)
    rng = np.random.default_rng(3)
    for _ in range(5):
        x, y = rng.normal(size=3), rng.normal()
        for a, b in zip(f(x, y), fc(x, y)):
            np.testing.assert_allclose(np.array(b), np.array(a), rtol=1e-13, atol=1e-13)
    assert len(list(tmp_path.glob("nodes_*.so"))) == 1

    def no_compiler(*args, **kwargs):
        raise AssertionError("compiled again although cached")

    monkeypatch.setattr(compiled.subprocess, "run", no_compiler)
    (again,) = compiled.compile_functions([f], cache=tmp_path)
    np.testing.assert_allclose(np.array(again(np.ones(3), 0.5)[0]), np.array(f(np.ones(3), 0.5)[0]), rtol=1e-13)


def test_missing_compiler_is_a_one_line_error(tmp_path, monkeypatch):
    monkeypatch.setenv("CC", str(tmp_path / "no-such-cc"))
    with pytest.raises(SolveError) as err:
        compiled.compile_functions([_small()], cache=tmp_path)
    msg = str(err.value)
    assert "not found" in msg and "\n" not in msg
    assert list(tmp_path.glob("nodes_*.so")) == []


@pytest.mark.parametrize("rate", [None, 0.02], ids=["", "torque-rate"])
def test_gait_a_node_derivatives_compiled_equal_interpreted(compiled_cache, monkeypatch, rate):
    """The real per-point Jacobian and Hessian of gait A (~30 s of gcc each, once per session), without and
    with the torque-rate term (its outputs y and multipliers rho)."""
    monkeypatch.setenv("GAITOPT_CACHE", str(compiled_cache))
    prob = gait_a(1.0, torque_rate=rate)
    _, (Jf, Hf), *_, rates = node_function(prob, "flat")
    _, (Jc, Hc), *_, rates_c = node_function(prob, "flat", compile=True)
    assert (rates is None) == (rate is None)
    rng = np.random.default_rng(11)
    z = 0.3 * rng.normal(size=Hf.size1_in(0))
    lam, nu, rho = (rng.normal(size=Hf.size1_in(k)) for k in (3, 4, 5))
    args = (z, 0.4, 0.4)
    extra, extra_c = ([*rates[0](*args)], [*rates_c[0](*args)]) if rates else ([], [])
    for a, b in zip([*Jf(*args), Hf(*args, lam, nu, rho), *extra], [*Jc(*args), Hc(*args, lam, nu, rho), *extra_c]):
        a, b = np.array(a), np.array(b)
        assert np.max(np.abs(a - b)) <= 1e-12 * max(1.0, np.max(np.abs(a)))
