"""The result file (gaitopt/result/): what these tests prove, without a solve.

* Round trip: a version-1 result (tests/data/legacy_v1: no ``schema_version``, an ``options`` dict) reads, writes back
  as a version-2 file of standard JSON (no NaN/Infinity tokens), and that reads back to equal fields --
  arrays bit for bit, spec, method, status, durations, everything; a second save is byte-identical.
* ``problem()`` rebuilds the problem the result was solved for (gait, speed, every spec option) on the
  result's own robot; ``warm_start(dyn)`` reproduces the stored q, v, a samples (1e-12) and the stored
  impulse through the impact map (1e-9), with V+ of shape (nq + 5, 1).
* A path named inside a result (``model.params``, and ``model.urdf`` for the plots) cannot make gaitopt
  read a file outside the repository's ``problems/``: it is refused in one line naming the key.
* Every probe of issue 18 section 1 ("Result files are trusted as they come") is an ``InputError`` of one
  line naming the key -- what the CLI turns into exit status 2 (checked through ``gaitopt plot`` too) --
  never a traceback, never a result silently accepted; a FIFO is refused without hanging.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import threading
from pathlib import Path

import numpy as np
import pytest

from gaitopt.errors import InputError
from gaitopt.provenance import problems_dir, repo_root
from gaitopt.result import SCHEMA_VERSION, ResultFile
from gaitopt.result import schema
from gaitopt.solve.outcome import Status

ROOT = repo_root()
#: version-1 results as an earlier gaitopt wrote them (the committed gait_A/B_1.00 on the calibrated Hydroid
#: at 7cacf43 and 83870ed, gait A on the anthropometric one at 7cacf43; copied from git, never edited)
LEGACY_DIR = ROOT / "tests" / "data" / "legacy_v1"
LEGACY = {
    "A": LEGACY_DIR / "gait_A_1.00.json",
    "B": LEGACY_DIR / "gait_B_1.00.json",
    "A-anthro": LEGACY_DIR / "hydroid-anthropometric_gait_A_1.00.json",
}
CALIBRATED = problems_dir() / "hydroid" / "hydroid.toml"
ANTHROPOMETRIC = problems_dir() / "hydroid-anthropometric" / "hydroid-anthropometric.toml"


# --- helpers ------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def v2(tmp_path_factory) -> dict[str, Path]:
    """Each legacy result loaded and saved: version-2 files."""
    d = tmp_path_factory.mktemp("v2")
    return {k: ResultFile.load(p).save(d / f"{k}.json") for k, p in LEGACY.items()}


@pytest.fixture(scope="module")
def texts(v2) -> dict[tuple[int, str], str]:
    """(version, name) -> the file's text, to build fresh documents to mutate."""
    out = {(1, k): p.read_text() for k, p in LEGACY.items()}
    out.update({(2, k): p.read_text() for k, p in v2.items()})
    return out


@pytest.fixture(scope="module")
def anthro():
    from gaitopt.robot.model import load_biped

    return load_biped(ANTHROPOMETRIC)


def one_line(msg: str) -> str:
    assert msg and len(msg.splitlines()) == 1 and "\n" not in msg and "\r" not in msg, f"not one line: {msg!r}"
    assert "Traceback" not in msg
    return msg


def refused(path, *words, biped=None) -> str:
    """The one-line InputError of ``ResultFile.load(path)``, which names every one of ``words``."""
    with pytest.raises(InputError) as e:
        ResultFile.load(path, biped=biped)
    msg = one_line(str(e.value))
    for w in words:
        assert w in msg, f"{w!r} not in {msg!r}"
    return msg


def write(tmp_path, doc=None, text=None, name="probe.json") -> Path:
    p = tmp_path / name
    p.write_text(text if text is not None else json.dumps(doc))
    return p


def same(a, b) -> bool:
    """Equal values, NaN equal to NaN, arrays element for element with equal shapes and dtypes."""
    if dataclasses.is_dataclass(a) and not isinstance(a, type):
        return type(a) is type(b) and all(same(getattr(a, f.name), getattr(b, f.name)) for f in dataclasses.fields(a))
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return (isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and a.shape == b.shape
                and a.dtype == b.dtype and np.array_equal(a, b, equal_nan=True))
    if isinstance(a, dict):
        return isinstance(b, dict) and list(a) == list(b) and all(same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return type(a) is type(b) and len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return type(a) is type(b) and a == b


def no_constant(name):
    raise AssertionError(f"non-standard JSON token {name}")


# --- round trip ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(LEGACY))
def test_legacy_file_round_trips_to_version_2_with_equal_fields(name, v2):
    """legacy -> ResultFile -> save -> load: every field equal (arrays exactly); the file is version 2."""
    old, new = ResultFile.load(LEGACY[name]), ResultFile.load(v2[name])
    for f in dataclasses.fields(ResultFile):
        if f.name != "path":
            assert same(getattr(old, f.name), getattr(new, f.name)), f"field {f.name} changed in the round trip"
    # the named ones explicitly (the loop above covers them; this says what matters)
    assert new.spec == old.spec and new.method == old.method and new.status is old.status is Status.OPTIMAL
    assert new.durations == old.durations and new.model == old.model
    for k in ("t", "q", "v", "a", "tau", "ground_wrench", "zmp"):
        a, b = getattr(old.trajectory, k), getattr(new.trajectory, k)
        assert a.dtype == b.dtype == np.float64 and np.array_equal(a, b, equal_nan=True), k
    for k in ("impulse", "v_minus", "v_plus"):
        assert np.array_equal(getattr(old.impact, k), getattr(new.impact, k)), k
    assert new.path == v2[name] and old.path == LEGACY[name]


@pytest.mark.parametrize("name", sorted(LEGACY))
def test_legacy_file_is_read_faithfully(name):
    """The loaded values are the file's: arrays bit for bit, the v1 options and method as spec and mesh."""
    raw = json.loads(LEGACY[name].read_text())
    rf = ResultFile.load(LEGACY[name])
    for k in ("t", "q", "v", "a", "tau", "ground_wrench"):
        assert np.array_equal(getattr(rf.trajectory, k), np.asarray(raw["trajectory"][k], dtype=float)), k
    zmp = np.array([[math.nan if x is None else x for x in row] for row in raw["trajectory"]["zmp"]])
    assert np.array_equal(rf.trajectory.zmp, zmp, equal_nan=True)
    assert rf.trajectory.phase == tuple(raw["trajectory"]["phase"])
    assert np.array_equal(rf.impact.v_minus, np.asarray(raw["impact"]["v_minus"], dtype=float))
    assert rf.gait == raw["gait"] and rf.speed == raw["speed"] and rf.cost == raw["cost"]
    assert rf.durations == raw["durations"] and rf.status.value == raw["status"]
    assert rf.method.name == raw["method"] and rf.method.nodes == raw["solver"]["nodes"]
    opts = {k: v for k, v in raw["options"].items() if v is not None}
    for k, v in opts.items():
        want = getattr(rf.spec, k)
        assert (tuple(v) if isinstance(v, list) else v) == want, k
    assert rf.model.joint_names == tuple(raw["model"]["joint_names"])
    assert rf.iterations == sum(s["iterations"] for s in raw["solver"]["stages"])
    assert abs(rf.T - (raw["trajectory"]["t"][-1] - raw["trajectory"]["t"][0])) <= 1e-12


@pytest.mark.parametrize("name", sorted(LEGACY))
def test_saved_file_is_standard_json_of_version_2(name, v2):
    text = v2[name].read_text()
    doc = json.loads(text, parse_constant=no_constant)
    assert doc["schema_version"] == SCHEMA_VERSION == 2
    assert "options" not in doc
    rf = ResultFile.load(v2[name])
    assert doc["spec"] == rf.spec.to_dict() and doc["mesh"] == rf.method.to_dict() and doc["method"] == rf.method.name
    assert doc["gait"] == rf.gait and doc["label"] == rf.label and doc["speed"] == rf.speed


def test_non_finite_values_are_written_as_null_and_read_back_as_nan(v2, tmp_path):
    """NaN and infinities are never written as NaN/Infinity tokens: null, read back as NaN."""
    rf = ResultFile.load(v2["B"])
    zmp = rf.trajectory.zmp.copy()
    zmp[3] = math.nan
    rf = dataclasses.replace(rf, cost_optimiser=math.nan, step_width=math.inf, twist_deg=-math.inf,
                             trajectory=dataclasses.replace(rf.trajectory, zmp=zmp))
    p = rf.save(tmp_path / "nan.json")
    doc = json.loads(p.read_text(), parse_constant=no_constant)
    assert doc["cost_optimiser"] is None and doc["step_width"] is None and doc["trajectory"]["zmp"][3] == [None, None]
    back = ResultFile.load(p)
    assert math.isnan(back.cost_optimiser) and math.isnan(back.step_width) and math.isnan(back.twist_deg)
    assert np.all(np.isnan(back.trajectory.zmp[3])) and np.array_equal(back.trajectory.zmp, zmp, equal_nan=True)


@pytest.mark.parametrize("name", ["A", "B"])
def test_second_save_is_byte_identical(name, v2, tmp_path):
    """load(save(x)) saves to the same bytes: nothing is lost or regenerated (provenance included)."""
    again = ResultFile.load(v2[name]).save(tmp_path / "again.json")
    assert again.read_bytes() == v2[name].read_bytes()


def test_spec_options_and_mesh_round_trip(v2, tmp_path):
    """Every GaitSpec option and an explicit graded mesh survive save and load exactly."""
    from gaitopt.transcription.mesh import Mesh
    from gaitopt.transcription.methods import MethodSpec

    rf = ResultFile.load(v2["B"])
    spec = rf.spec.replace(clearance=0.035, trunk_roll_zero=True, max_step_width=0.31, toe_angle_range=(7.5, 40.0),
                           max_impulse_share=0.125)
    method = MethodSpec("dt", mesh=Mesh.uniform(("flat", "toe"), {"flat": 12, "toe": 5}, grade=2))
    p = dataclasses.replace(rf, spec=spec, method=method).save(tmp_path / "opts.json")
    back = ResultFile.load(p)
    assert back.spec == spec and back.method == method
    assert back.method.mesh.fractions("toe").tolist() == list(method.mesh.fractions("toe"))


def test_version_1_options_are_read_as_the_spec(texts, tmp_path):
    doc = json.loads(texts[(1, "B")])
    doc["options"].update(clearance=0.04, max_step_width=0.3, toe_angle_range=[10, 30], trunk_roll_zero=True)
    rf = ResultFile.load(write(tmp_path, doc))
    assert (rf.spec.clearance, rf.spec.max_step_width, rf.spec.toe_angle_range, rf.spec.trunk_roll_zero) == \
        (0.04, 0.3, (10.0, 30.0), True)


@pytest.mark.parametrize("version", [0, 3, "2", True, None, 2.5])
def test_unknown_schema_version_is_refused(version, texts, tmp_path):
    doc = json.loads(texts[(2, "A")])
    doc["schema_version"] = version
    refused(write(tmp_path, doc), "'schema_version'")


def test_error_point_round_trips_without_trajectory(v2, tmp_path):
    """A sweep point whose every start failed (status error) has no trajectory, and still reads back."""
    rf = ResultFile.load(v2["A"])
    pt = ResultFile.error_point(rf.spec, rf.model, "RuntimeError: boom").with_sweep({"speed": 1.0, "start": 2})
    back = ResultFile.load(pt.save(tmp_path / "err.json"))
    assert back.status is Status.ERROR and back.trajectory is None and back.impact is None
    assert back.failed == ("RuntimeError: boom",) and back.sweep == {"speed": 1.0, "start": 2}
    assert math.isnan(back.cost) and back.spec == rf.spec
    with pytest.raises(InputError) as e:
        back.warm_start(None)
    one_line(str(e.value))
    # an optimal result without its trajectory is not an error point: refused
    doc = json.loads((tmp_path / "err.json").read_text())
    doc["status"] = "optimal"
    refused(write(tmp_path, doc), "'trajectory'")


# --- problem() and warm_start() ----------------------------------------------------------------------

@pytest.mark.parametrize("name", ["A", "B"])
def test_problem_is_rebuilt_on_the_results_robot(name, v2):
    rf = ResultFile.load(v2[name])
    prob = rf.problem()
    assert Path(prob.biped.params.path).resolve() == CALIBRATED.resolve()
    assert prob.spec == rf.spec and prob.name == rf.gait and prob.speed == rf.speed == 1.0
    assert [ph.name for ph in prob.phases] == list(rf.trajectory.durations())


def test_problem_of_an_impactless_result_is_impactless(tmp_path):
    """The spec's options reach the problem: the impactless landing drops the impact's terms (see
    gaitopt.problem.gait.problem_of), which the default spec of the same gait keeps."""
    rf = ResultFile.load(ResultFile.load(ROOT / "results" / "gait_B-impactless_1.00.json").save(tmp_path / "i.json"))
    assert rf.spec.impactless and rf.label == "B-impactless"
    prob = rf.problem()
    assert prob.spec == rf.spec and prob.spec.impactless
    plain = rf.spec.replace(impactless=False).problem(prob.biped, prob.dyn)
    assert prob.events.names() == rf.spec.problem(prob.biped, prob.dyn).events.names() != plain.events.names()


def test_problem_carries_every_spec_option(v2, tmp_path):
    rf = ResultFile.load(v2["B"])
    spec = rf.spec.replace(clearance=0.03, trunk_roll_zero=True, max_step_width=0.3, toe_angle_range=(6.0, 40.0),
                           max_impulse_share=0.2, speed=1.0, max_trunk_tilt=20.0,
                           torque_rate=0.01, leg_gap=0.1, torque_rate_between=True)
    back = ResultFile.load(dataclasses.replace(rf, spec=spec).save(tmp_path / "opts.json"))
    prob = back.problem()
    assert prob.spec == spec
    assert prob.spec.toe_angle_range == (6.0, 40.0) and prob.spec.max_impulse_share == 0.2
    assert prob.path["trunk_tilt"].params == {"max_deg": 20.0}
    assert prob.path["leg_gap"].params == {"gap": 0.1} and prob.path["leg_gap"].lb == 0.1
    assert rf.problem().path["leg_gap"].params == {"gap": prob.biped.foot_width}  # the default
    assert prob.rates.names() == ["torque_rate"] and prob.rates["torque_rate"].weight == pytest.approx(1e-4)
    assert prob.rates["torque_rate"].between and not rf.problem().rates.names()


def test_problem_on_another_robot_of_the_same_joints(v2, anthro):
    rf = ResultFile.load(v2["A"], biped=anthro)
    prob = rf.problem(anthro)
    assert prob.biped is anthro and prob.spec == rf.spec


@pytest.mark.parametrize("name", ["A", "B"])
def test_warm_start_reproduces_the_stored_samples_and_impulse(name, v2):
    from gaitopt.transcription.blocks import IMPULSE, V_PLUS

    rf = ResultFile.load(v2[name])
    prob = rf.problem()
    ws = rf.warm_start(prob.dyn)
    tr = rf.trajectory
    nq = len(rf.model.joint_names)
    # at a time stored twice (a phase junction) the later sample holds from that time on: compare with it
    keep = np.concatenate([np.diff(tr.t) > 1e-12, [True]])
    assert keep.sum() >= len(tr.t) - 1
    q, v, a = ws.trajectory.sample(tr.t[keep])
    assert q.shape == (keep.sum(), nq)
    np.testing.assert_allclose(q, tr.q[keep], rtol=0, atol=1e-12)
    np.testing.assert_allclose(v, tr.v[keep], rtol=0, atol=1e-12)
    np.testing.assert_allclose(a, tr.a[keep], rtol=0, atol=1e-12)
    # ...and between the samples it interpolates (a sampler that ignored its data would not)
    mid = 0.5 * (tr.t[:-1] + tr.t[1:])[np.diff(tr.t) > 1e-12]
    qm = ws.trajectory.sample(mid)[0]
    assert np.max(np.abs(qm - 0.5 * (tr.q[:-1] + tr.q[1:])[np.diff(tr.t) > 1e-12])) < 1e-2
    assert ws.trajectory.durations == pytest.approx(tr.durations(), abs=1e-12)
    assert list(ws.trajectory.durations) == [ph.name for ph in prob.phases]
    np.testing.assert_allclose(ws.values[IMPULSE].ravel(), rf.impact.impulse, rtol=0, atol=1e-9)
    assert ws.values[IMPULSE].shape == (6, 1)
    assert ws.values[V_PLUS].shape == (nq + 5, 1) and np.all(np.isfinite(ws.values[V_PLUS]))
    assert (ws.label, ws.speed, ws.cost, ws.source) == (rf.label, rf.speed, rf.cost, str(v2[name]))
    assert ws.stages == []


def test_warm_start_of_a_result_for_another_chain_is_refused(texts, tmp_path, anthro):
    """Joint names reversed: refused by load(biped=...), by problem(), by warm_start(dyn) -- never mapped."""
    doc = json.loads(texts[(2, "A-anthro")])
    doc["model"]["joint_names"] = doc["model"]["joint_names"][::-1]
    p = write(tmp_path, doc)
    refused(p, "'model.joint_names'", biped=anthro)
    rf = ResultFile.load(p)  # no robot given: the names alone are a valid list
    prob = ResultFile.load(write(tmp_path, json.loads(texts[(2, "A-anthro")]), name="good.json")).problem(anthro)
    for call in (lambda: rf.warm_start(prob.dyn), lambda: rf.problem(anthro), lambda: rf.problem()):
        with pytest.raises(InputError) as e:
            call()
        assert "'model.joint_names'" in one_line(str(e.value))


def test_guess_of_the_solve_command_refuses_reversed_joints(texts, tmp_path, anthro):
    """``gaitopt solve --guess`` (gaitopt.solve.cli.load_guess) goes through the same checks."""
    from gaitopt.solve.cli import load_guess

    good = ResultFile.load(write(tmp_path, json.loads(texts[(2, "A-anthro")]), name="good.json"))
    prob = good.spec.problem(anthro)
    assert list(load_guess(str(good.path), prob).trajectory.durations) == ["flat"]
    doc = json.loads(texts[(2, "A-anthro")])
    doc["model"]["joint_names"] = doc["model"]["joint_names"][::-1]
    with pytest.raises(InputError) as e:
        load_guess(str(write(tmp_path, doc)), prob)
    assert "'model.joint_names'" in one_line(str(e.value))


# --- paths named inside a result ----------------------------------------------------------------------

def test_robot_path_of_a_committed_result_is_its_robot(v2):
    rf = ResultFile.load(v2["B"])
    assert rf.robot_path().resolve() == CALIBRATED.resolve()
    absolute = dataclasses.replace(rf, model=dataclasses.replace(rf.model, params=str(CALIBRATED)))
    assert absolute.robot_path().resolve() == CALIBRATED.resolve()


@pytest.fixture
def outside_robot(tmp_path) -> Path:
    """A valid robot (the calibrated one, copied) outside problems/: loadable, yet it must not be read."""
    d = tmp_path / "elsewhere"
    d.mkdir()
    for f in CALIBRATED.parent.iterdir():
        (d / f.name).write_bytes(f.read_bytes())
    return d / CALIBRATED.name


@pytest.mark.parametrize("params", ["/etc/passwd", "../../../../etc/passwd", "problems/../../../../etc/passwd",
                                    "problems/../results/gait_A_1.00.json", "", "OUTSIDE", "OUTSIDE-relative"])
def test_robot_path_outside_problems_is_refused_in_one_line(params, v2, outside_robot):
    if params == "OUTSIDE":
        params = str(outside_robot)
    elif params == "OUTSIDE-relative":
        params = os.path.relpath(outside_robot, ROOT)
    rf = ResultFile.load(v2["A"])
    rf = dataclasses.replace(rf, model=dataclasses.replace(rf.model, params=params))
    for call in (rf.robot_path, rf.biped, rf.problem):
        with pytest.raises(InputError) as e:
            call()
        msg = one_line(str(e.value))
        assert "'model.params'" in msg and "is not inside" in msg


def test_robot_path_inside_problems_that_does_not_exist_is_refused(v2):
    """...nor a name too long for the file system (an OSError, not a traceback), nor a NUL byte."""
    rf = ResultFile.load(v2["A"])
    for params in ("problems/hydroid/nope.toml", "problems/hydroid", "problems/hydroid/hydroid.toml/x",
                   "problems/" + "a" * 300, "problems/" + "a/" * 3000, "problems/hydroid/hydroid.toml\x00"):
        bad = dataclasses.replace(rf, model=dataclasses.replace(rf.model, params=params))
        with pytest.raises(InputError) as e:
            bad.robot_path()
        msg = one_line(str(e.value))
        assert "'model.params'" in msg and ("not found" in msg or "not inside" in msg) and len(msg) < 600


@pytest.mark.parametrize("value", ["/etc/passwd", "../../../../etc/passwd", "problems/../../../../etc/passwd"])
def test_plot_loader_refuses_a_robot_file_outside_problems(value, texts, tmp_path):
    """The robot is rebuilt from ``model.params`` (inside problems/ only); ``model.urdf`` is provenance
    and never opened (tests/test_plot_robots.py), so a result pointing it elsewhere still loads."""
    from gaitopt.plot.result import load_result

    doc = json.loads(texts[(2, "A")])
    assert load_result(write(tmp_path, doc, name="good.json")).urdf == doc["model"]["urdf"]
    doc["model"]["urdf"] = value
    assert load_result(write(tmp_path, doc, name="urdf.json")).urdf == value
    doc["model"]["params"] = value
    with pytest.raises(InputError) as e:
        load_result(write(tmp_path, doc))
    assert "'model.params'" in one_line(str(e.value))


# --- the probes of issue 18, section 1 ----------------------------------------------------------------

def mutated(texts, version, name, change) -> dict:
    doc = json.loads(texts[(version, name)])
    change(doc)
    return doc


def _q(doc):
    return doc["trajectory"]["q"]


#: (id, versions, change of the document, words the message must contain)
PROBES = [
    ("model-x", (1, 2), lambda d: d.update(model="x"), ["'model'"]),
    ("options-list", (1,), lambda d: d.update(options=[1]), ["'options'"]),
    ("spec-list", (2,), lambda d: d.update(spec=[1]), ["'spec'"]),
    ("options-empty-list", (1,), lambda d: d.update(options=[]), ["'options'"]),
    ("options-zero", (1,), lambda d: d.update(options=0), ["'options'"]),
    ("options-number-as-string", (1,), lambda d: d["options"].update(clearance="0.03"), ["'options.clearance'"]),
    ("spec-number-as-string", (2,), lambda d: d["spec"].update(clearance="0.03"), ["'spec.clearance'"]),
    ("spec-flag-as-int", (2,), lambda d: d["spec"].update(impactless=1), ["'spec.impactless'"]),
    ("spec-unknown-key", (2,), lambda d: d["spec"].update(cheap=True), ["'spec'", "cheap"]),
    ("spec-speed-mismatch", (2,), lambda d: d["spec"].update(speed=1.5), ["'spec'"]),
    ("mesh-nodes-no-phase", (2,), lambda d: d["mesh"].update(nodes={}), ["'mesh.nodes'"]),
    ("mesh-nodes-float", (2,), lambda d: d["mesh"].update(nodes=20.0), ["'mesh'"]),
    ("cost-cheap", (1, 2), lambda d: d.update(cost="cheap"), ["'cost'"]),
    ("v_minus-3", (1, 2), lambda d: d["impact"].update(v_minus=[0.1, 0.2, 0.3]), ["'impact.v_minus'"]),
    ("q-null-every-row", (1, 2), lambda d: [row.__setitem__(0, None) for row in _q(d)], ["'trajectory.q"]),
    ("q-one-null", (1, 2), lambda d: _q(d)[5].__setitem__(3, None), ["'trajectory.q[5, 3]'"]),
    ("q-strings", (1, 2), lambda d: d["trajectory"].update(q=[[str(x) for x in row] for row in _q(d)]),
     ["'trajectory.q"]),
    ("q-one-string", (1, 2), lambda d: _q(d)[2].__setitem__(1, "0.5"), ["'trajectory.q"]),
    ("q-bools", (1, 2), lambda d: _q(d)[0].__setitem__(0, True), ["'trajectory.q"]),
    ("gait-Z", (1, 2), lambda d: d.update(gait="Z"), ["'gait'"]),
    ("speed-negative", (1, 2), lambda d: d.update(speed=-3), ["'speed'"]),
    ("speed-1e308", (1, 2), lambda d: d.update(speed=1e308), ["'speed'"]),
    ("speed-zero", (1, 2), lambda d: d.update(speed=0), ["'speed'"]),
    ("speed-string", (1, 2), lambda d: d.update(speed="fast"), ["'speed'"]),
    ("speed-bool", (1, 2), lambda d: d.update(speed=True), ["'speed'"]),
    ("durations-flat-negative", (1, 2), lambda d: d["durations"].update(flat=-5), ["'durations.flat'"]),
    ("t-all-equal", (1, 2), lambda d: d["trajectory"].update(t=[0.2] * len(d["trajectory"]["t"])),
     ["'trajectory.t'"]),
    ("t-decreasing", (1, 2), lambda d: d["trajectory"].update(t=d["trajectory"]["t"][::-1]), ["'trajectory.t'"]),
    ("phase-all-toe", (1, 2), lambda d: d["trajectory"].update(phase=["toe"] * len(d["trajectory"]["phase"])),
     ["'trajectory.phase'"]),
    ("q-short-row", (1, 2), lambda d: _q(d)[4].pop(), ["'trajectory.q'"]),
    ("q-missing", (1, 2), lambda d: d["trajectory"].pop("q"), ["'trajectory.q'"]),
    ("joint-names-short", (1, 2), lambda d: d["model"]["joint_names"].pop(), ["'trajectory.q'"]),
    ("status-unknown", (1, 2), lambda d: d.update(status="great"), ["'status'"]),
    ("model-mass-negative", (1, 2), lambda d: d["model"].update(mass=-40.0), ["'model.mass'"]),
    ("durations-mismatch", (1, 2), lambda d: d["durations"].update(flat=d["durations"]["flat"] * 2),
     ["'durations'"]),
    ("empty-object", (1, 2), lambda d: d.clear(), ["'gait'"]),
]


@pytest.mark.parametrize("version,change,words", [pytest.param(v, change, words, id=f"{pid}-v{v}")
                                                   for pid, versions, change, words in PROBES for v in versions])
def test_issue18_probe_is_one_line_input_error(version, change, words, texts, tmp_path):
    refused(write(tmp_path, mutated(texts, version, "A-anthro", change)), str(tmp_path / "probe.json"), *words)


def test_issue18_gait_B_probes_too(texts, tmp_path):
    """Gait B's phases: flat then toe, in that order, each with its duration."""
    n = len(json.loads(texts[(2, "B")])["trajectory"]["phase"])
    for change, key in [(lambda d: d["trajectory"].update(phase=["flat"] * n), "'trajectory.phase'"),
                        (lambda d: d["trajectory"].update(phase=d["trajectory"]["phase"][::-1]), "'trajectory.phase'"),
                        (lambda d: d["durations"].update(toe=0.0), "'durations.toe'"),
                        (lambda d: d["trajectory"].update(phase=["heel"] + d["trajectory"]["phase"][1:]),
                         "'trajectory.phase'")]:
        refused(write(tmp_path, mutated(texts, 2, "B", change)), key)


@pytest.mark.parametrize("version", [1, 2])
def test_nan_token_in_q_is_refused(version, texts, tmp_path):
    """json.loads reads a NaN or Infinity token as a float: it is refused like null."""
    doc = json.loads(texts[(version, "A-anthro")])
    doc["trajectory"]["q"][7][2] = math.nan
    doc["trajectory"]["v"][1][1] = math.inf
    text = json.dumps(doc)
    assert "NaN" in text
    refused(write(tmp_path, text=text), "'trajectory.q[7, 2]'")


@pytest.mark.parametrize("version", [1, 2])
def test_reversed_joint_names_are_refused_against_the_robot(version, texts, tmp_path, anthro):
    doc = mutated(texts, version, "A-anthro", lambda d: d["model"].update(joint_names=d["model"]["joint_names"][::-1]))
    refused(write(tmp_path, doc), "'model.joint_names'", biped=anthro)
    assert ResultFile.load(LEGACY["A-anthro"], biped=anthro).model.joint_names == tuple(anthro.joint_names)


@pytest.mark.parametrize("text", ["[" * 100_000 + "]" * 100_000, '{"a": ' * 100_000 + "1" + "}" * 100_000],
                         ids=["list", "object"])
def test_json_nested_100000_deep_is_refused(text, tmp_path):
    refused(write(tmp_path, text=text), "nested")


@pytest.mark.parametrize("key", ["solver", "sweep"])
def test_json_nested_deeper_than_the_bound_inside_a_result_is_refused(key, texts, tmp_path):
    """Nesting the parser accepts (under Python's recursion limit) but beyond MAX_DEPTH: refused on read,
    not left to break a later save or comparison."""
    doc = json.loads(texts[(2, "A-anthro")])
    deep: object = 1.0
    for _ in range(600):
        deep = [deep]
    doc[key] = {"x": deep}
    refused(write(tmp_path, doc), "nested")


@pytest.mark.parametrize("where", ["speed", "q", "mesh"])
def test_5000_digit_integer_is_refused(where, texts, tmp_path):
    doc = json.loads(texts[(2, "A-anthro")])
    big = "9" * 5000
    if where == "speed":
        doc["speed"] = "@BIG@"
    elif where == "q":
        doc["trajectory"]["q"][0][0] = "@BIG@"
    else:
        doc["mesh"]["nodes"] = "@BIG@"
    text = json.dumps(doc).replace('"@BIG@"', big)
    msg = refused(write(tmp_path, text=text))
    if where == "speed":
        assert "'speed'" in msg
    assert big[:50] not in msg  # the message quotes no 5000 digits


def test_fifo_is_refused_without_hanging(tmp_path):
    fifo = tmp_path / "result.json"
    os.mkfifo(fifo)
    outcome: list = []

    def load():
        try:
            ResultFile.load(fifo)
            outcome.append("accepted")
        except BaseException as e:  # noqa: BLE001 - reported below
            outcome.append(e)

    th = threading.Thread(target=load, daemon=True)
    th.start()
    th.join(timeout=10)
    if th.is_alive():  # blocked in open(): release it (a writer end), then fail
        fd = os.open(fifo, os.O_WRONLY | os.O_NONBLOCK)
        os.close(fd)
        th.join(timeout=5)
        pytest.fail("ResultFile.load of a FIFO hangs")
    assert len(outcome) == 1 and isinstance(outcome[0], InputError), outcome
    assert "not a regular file" in one_line(str(outcome[0]))


def test_directory_is_refused(tmp_path):
    refused(tmp_path, "not a regular file")


def test_missing_file_is_refused(tmp_path):
    refused(tmp_path / "nope.json", "not found")


def test_file_larger_than_max_bytes_is_refused(v2, monkeypatch):
    size = v2["A"].stat().st_size
    monkeypatch.setattr(schema, "MAX_BYTES", size - 1)
    msg = refused(v2["A"], "larger than")
    monkeypatch.setattr(schema, "MAX_BYTES", size)
    assert ResultFile.load(v2["A"]).gait == "A"
    assert msg


@pytest.mark.parametrize("content", [b"\xff\xfe{}", b'{"gait": "A",', b"", b"\x00" * 10, b"null", b"[1, 2]",
                                     b'"result"', b"1e999"], ids=["not-utf8", "truncated", "empty", "nul", "null",
                                                                 "list", "string", "number"])
def test_not_a_result_document_is_refused(content, tmp_path):
    p = tmp_path / "bad.json"
    p.write_bytes(content)
    refused(p, str(p))


# --- the CLI: exit status 2, one line on stderr -------------------------------------------------------

CLI_PROBES = {
    "params-etc-passwd": lambda d: d["model"].update(params="/etc/passwd"),
    "gait-Z": lambda d: d.update(gait="Z"),
    "speed-negative": lambda d: d.update(speed=-3),
    "q-strings": lambda d: d["trajectory"].update(q=[[str(x) for x in row] for row in _q(d)]),
}


@pytest.mark.parametrize("probe", sorted(CLI_PROBES))
def test_plot_command_exits_2_with_one_line(probe, texts, tmp_path, capsys):
    from gaitopt.cli import main

    p = write(tmp_path, mutated(texts, 2, "A", CLI_PROBES[probe]))
    out = tmp_path / "figs"
    status = main(["plot", str(p), "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert status == 2, err
    assert len(err.splitlines()) == 1 and err.startswith("gaitopt: error:"), err
    assert not out.exists() or not any(out.iterdir())
