"""Compiled per-point Functions: equal to the interpreted ones to the last bit, cached, built in the
background in AUTO mode (and an NLPCache then rebuilding its NLP with them), and a clear error without a
compiler."""

import shutil
import time

import casadi as ca
import numpy as np
import pytest

import gaitopt.transcription.compiled as compiled
from gaitopt.errors import SolveError
from gaitopt.problem import gait_a
from gaitopt.transcription.nlp import node_function

#: a background build (gcc -O1 on the small Function, niced) should be done well within this (s)
BUILD_WAIT_S = 120.0


def _wait_for(path, timeout=BUILD_WAIT_S):
    t0 = time.monotonic()
    while not path.exists() and time.monotonic() - t0 < timeout:
        time.sleep(0.2)
    return path.exists()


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
        # to the last bit (-ffp-contract=off): compiled or not changes the speed, never Ipopt's iterates
        assert np.array_equal(np.array(a), np.array(b))


def test_auto_builds_in_the_background_once_then_uses_the_library(tmp_path, monkeypatch):
    f = _small()
    fns, pending = compiled.cached_or_background([f], cache=tmp_path)
    assert fns == [f] and pending is not None and pending.parent == tmp_path  # interpreted now
    started = []
    monkeypatch.setattr(compiled, "_build", lambda *a: started.append(a))
    again, pending2 = compiled.cached_or_background([f], cache=tmp_path)  # while it builds: no second build
    assert again == [f] and pending2 == pending
    assert _wait_for(pending), "the background build did not finish"
    (fc,), none = compiled.cached_or_background([f], cache=tmp_path)
    assert none is None and started == []
    x, y = np.array([0.3, -1.2, 2.0]), 0.7
    for a, b in zip(f(x, y), fc(x, y)):
        assert np.array_equal(np.array(a), np.array(b))
    # no source, claim or partial file once the (niced, so perhaps slow) shell has cleaned up
    t0 = time.monotonic()
    while len(list(tmp_path.iterdir())) > 1 and time.monotonic() - t0 < BUILD_WAIT_S:
        time.sleep(0.2)
    assert sorted(p.name for p in tmp_path.iterdir()) == [pending.name]


def test_auto_after_a_failed_build_stays_interpreted(tmp_path, monkeypatch):
    monkeypatch.setenv("CC", "false")  # a compiler that always fails
    f = _small()
    _, pending = compiled.cached_or_background([f], cache=tmp_path)
    failed = pending.with_name(pending.name + ".failed")
    assert _wait_for(failed)
    fns, none = compiled.cached_or_background([f], cache=tmp_path)
    assert fns == [f] and none is None and not pending.exists()
    t0 = time.monotonic()
    while len(list(tmp_path.iterdir())) > 1 and time.monotonic() - t0 < BUILD_WAIT_S:
        time.sleep(0.2)
    assert sorted(p.name for p in tmp_path.iterdir()) == [failed.name]  # the claim and the source removed


def test_resolve_mode(monkeypatch, tmp_path):
    monkeypatch.setenv("GAITOPT_CACHE", str(tmp_path))
    monkeypatch.setenv("GAITOPT_COMPILE", "1")
    assert compiled.resolve_mode(compiled.AUTO) == compiled.AUTO
    assert compiled.resolve_mode(True) is True and compiled.resolve_mode(False) is False
    monkeypatch.setenv("GAITOPT_COMPILE", "0")
    assert compiled.resolve_mode(compiled.AUTO) is False
    monkeypatch.setenv("GAITOPT_COMPILE", "1")
    monkeypatch.setenv("CC", str(tmp_path / "no-such-cc"))
    assert compiled.resolve_mode(compiled.AUTO) is False


def test_nlp_cache_rebuilds_once_the_library_appears(compiled_cache, tmp_path, monkeypatch):
    """AUTO in an empty cache: the NLP is built interpreted and awaits its library; reused while it is
    missing, built again (compiled) once it is there, and the two take Ipopt's same iterates to the last
    bit. The library is the one the gait A test above compiled (the same per-point Functions)."""
    from gaitopt.solve.reuse import NLPCache
    from gaitopt.transcription.hermite_simpson import HermiteSimpson
    from gaitopt.transcription.guess import swing_trajectory
    from gaitopt.transcription.ipopt import solve

    monkeypatch.setenv("GAITOPT_CACHE", str(compiled_cache))
    node_function(gait_a(1.0), "flat", compile=True)  # the library, cached (built here if this test runs alone)
    monkeypatch.setenv("GAITOPT_CACHE", str(tmp_path))
    monkeypatch.setattr(compiled, "start_background_build", lambda *a: True)  # "building", never done
    cache, prob, method, opts = NLPCache(), gait_a(1.0), HermiteSimpson(4), {"ipopt.max_iter": 3}
    tp1, reused = cache.get(prob, method, opts, compiled.AUTO)
    assert not reused and not tp1.compiled and len(tp1.awaiting) == 1
    assert cache.get(prob, method, opts, compiled.AUTO) == (tp1, True)  # still missing: reused
    lib = tp1.awaiting[0]
    shutil.copy(compiled_cache / lib.name, lib)  # the library appears
    tp2, reused = cache.get(prob, method, opts, compiled.AUTO)
    assert not reused and tp2 is not tp1 and tp2.compiled and tp2.awaiting == ()
    monkeypatch.setenv("CC", str(tmp_path / "no-such-cc"))  # AUTO where it cannot compile: interpreted, said so
    tp3, _ = NLPCache().get(prob, method, opts, compiled.AUTO)
    assert not tp3.compiled and tp3.awaiting == ()
    traj = swing_trajectory(prob)
    xs = []
    for tp in (tp1, tp2):
        tp.start_from(traj, {})
        xs.append(solve(tp).x)
    assert np.array_equal(xs[0], xs[1])


def test_node_functions_are_built_once_per_problem_structure(compiled_cache, tmp_path, monkeypatch):
    """node_function keeps its Functions by problem structure and phase: another speed of the same problem
    gets the same ones, another structure new ones. With AUTO, an awaited library is reported on every
    call while it is missing, and the Functions are built again (compiled) once it is there."""
    from gaitopt.transcription.hermite_simpson import HermiteSimpson
    from gaitopt.transcription.nlp import transcribe

    monkeypatch.setenv("GAITOPT_CACHE", str(compiled_cache))
    node_function(gait_a(1.0), "flat", compile=True)  # the library, cached (built here if this test runs alone)
    monkeypatch.setenv("GAITOPT_CACHE", str(tmp_path))
    monkeypatch.setattr(compiled, "start_background_build", lambda *a: True)  # "building", never done
    a = gait_a(1.0)
    faster = gait_a(1.3, biped=a.biped, dyn=a.dyn)
    other = gait_a(1.0, trunk_roll_zero=True, biped=a.biped, dyn=a.dyn)
    F, (J, H), *_ = node_function(a, "flat")
    F2, (J2, H2), *_ = node_function(faster, "flat")
    assert F2 is F and J2 is J and H2 is H
    assert node_function(other, "flat")[0] is not F
    t1, t2 = transcribe(a, HermiteSimpson(4)), transcribe(faster, HermiteSimpson(6))  # other meshes, one build
    assert t1.layout.size != t2.layout.size and not t1.compiled and not t2.compiled
    seen = [[], []]
    auto = [node_function(a, "flat", compiled.AUTO, w) for w in seen]
    assert auto[1][1][1] is auto[0][1][1] and not auto[0][1][1].is_a("External")
    assert len(seen[0]) == 1 and seen[0] == seen[1]
    shutil.copy(compiled_cache / seen[0][0].name, seen[0][0])  # the library appears
    after: list = []
    _, (_, Hc), *_ = node_function(a, "flat", compiled.AUTO, after)
    assert Hc.is_a("External") and after == []
