"""The result-file reader against any damage (gaitopt/result/schema.py, parse.py): what these tests prove.

Property-based (hypothesis, derandomized: the same examples on every run): any mutation of a valid
version-2 result document -- a value at a random key path replaced by a random JSON value of another
type (or of any type), a random key or list item deleted, the serialised text truncated at a random
byte, random bytes flipped -- gives either a valid :class:`~gaitopt.result.file.ResultFile` (its summary
works; it saves as standard JSON and reads back to the same document; a string or boolean it accepted is
kept, never converted to a number) or an :class:`~gaitopt.errors.InputError` whose message is one line;
never another exception. Both through ``ResultFile.from_dict`` (the document) and ``ResultFile.load``
(the mutated bytes written to a file), which must agree. Then the checks of :class:`Reader` and
:func:`read_json` one by one (types, shapes, finite values, bounds, nesting, big integers, sizes).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gaitopt.errors import InputError
from gaitopt.io import to_jsonable
from gaitopt.provenance import repo_root
from gaitopt.result import ResultFile
from gaitopt.result import schema
from gaitopt.result.schema import Reader, read_json
from gaitopt.result.summary import summary

ROOT = repo_root()
#: small committed results (81 and 162 samples) of both gaits, as version-2 documents
SOURCES = {"A": ROOT / "results" / "hydroid-anthropometric" / "gait_A_1.00.json",
           "B": ROOT / "results" / "hydroid-anthropometric" / "gait_B_1.00.json"}

NAMES = sorted(SOURCES)


def thinned(text: str, every: int = 8) -> str:
    """The document with every ``every``-th trajectory sample kept (and each phase's first and last: the
    times, phases and durations stay consistent): a valid result, small enough to mutate fast."""
    d = json.loads(text)
    tr = d["trajectory"]
    ph, n = tr["phase"], len(tr["t"])
    ends = {i for i in range(1, n) if ph[i] != ph[i - 1]}
    keep = sorted({0, n - 1} | set(range(0, n, every)) | ends | {i - 1 for i in ends})
    for k in tr:
        tr[k] = [tr[k][i] for i in keep]
    return json.dumps(d)


@pytest.fixture(scope="module")
def env(tmp_path_factory):
    """The version-2 texts of the sources (saved from the committed version-1 files), thinned, and a
    directory for the mutated files."""
    d = tmp_path_factory.mktemp("schema")
    full = {name: ResultFile.load(src).save(d / f"base_{name}.json").read_text() for name, src in SOURCES.items()}
    return type("Env", (), {"full": full, "text": {k: thinned(v) for k, v in full.items()}, "dir": d})


PROPERTY = settings(max_examples=200, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


# --- strategies ---------------------------------------------------------------------------------------

def jtype(x) -> str:
    if x is None:
        return "null"
    if isinstance(x, bool):
        return "bool"
    if isinstance(x, (int, float)):
        return "number"
    if isinstance(x, str):
        return "string"
    return "array" if isinstance(x, list) else "object"


_huge = st.builds(lambda sign, digits: sign * 10**digits, st.sampled_from([1, -1]), st.integers(300, 4000))
_numbers = (st.integers() | st.floats(allow_nan=True, allow_infinity=True) | _huge
            | st.sampled_from([0, -1, 1, 1e308, -1e-308, 5e-324, 2**63, 1e12, 1e13, 0.5, 200, 201]))
_text = st.text(max_size=8) | st.sampled_from(["", "A", "B", "flat", "toe", "optimal", "error", "dt", "spline",
                                               "a\nb", "\u2028", "\x00", "problems/hydroid/hydroid.toml", "1.0", "0.5",
                                               "-3", "20", "nan", "inf", "1e400", "true", "null"])
_scalar = {"null": st.none(), "bool": st.booleans(), "number": _numbers, "string": _text}
_json = st.recursive(st.one_of(*_scalar.values()),
                     lambda c: st.lists(c, max_size=4) | st.dictionaries(_text, c, max_size=4), max_leaves=8)
VALUES = dict(_scalar, array=st.lists(_json, max_size=5) | st.lists(_numbers, min_size=1, max_size=20),
              object=st.dictionaries(_text, _json, max_size=5))


def walk(data, doc, min_depth: int = 1) -> list:
    """A random key path into ``doc``: from the top, descend into a random child, stopping at random."""
    path, node = [], doc
    while isinstance(node, (dict, list)) and node:
        if len(path) >= min_depth and data.draw(st.integers(0, 2), label="stop") == 0:
            break
        key = data.draw(st.sampled_from(list(node) if isinstance(node, dict) else list(range(len(node)))))
        path.append(key)
        node = node[key]
    return path


def at(doc, path):
    for k in path:
        doc = doc[k]
    return doc


# --- the property -------------------------------------------------------------------------------------

def one_line(e: InputError) -> None:
    msg = str(e)
    assert msg and len(msg.splitlines()) == 1 and "\n" not in msg, f"not one line: {msg!r}"


def accepted_is_valid(rf: ResultFile, d: Path) -> dict:
    """An accepted document is a usable result: its derived values and its summary work, and it saves as
    standard JSON that reads back to the same document."""
    assert rf.gait in ("A", "B") and 0 < rf.speed <= 5
    if rf.trajectory is not None:
        assert math.isfinite(rf.T) and rf.T > 0 and rf.trajectory.q.shape[1] == len(rf.model.joint_names)
        assert list(rf.trajectory.durations()) == (["flat"] if rf.gait == "A" else ["flat", "toe"])
    assert rf.iterations >= 0
    assert summary(rf).startswith(f"gait {rf.label} at ")
    text = rf.save(d / "accepted.json").read_text()
    json.loads(text, parse_constant=lambda c: pytest.fail(f"token {c} written"))
    back = ResultFile.load(d / "accepted.json")
    assert json.dumps(to_jsonable(back.to_dict()), indent=1, allow_nan=False) + "\n" == text
    return json.loads(text)


def check_document(doc, d: Path) -> dict | None:
    """ResultFile.from_dict of ``doc``, and ResultFile.load of its bytes: both valid, or both a one-line
    InputError. The saved document if accepted."""
    try:
        rf = ResultFile.from_dict(doc, "mutated.json")
    except InputError as e:
        one_line(e)
        rf = None
    else:
        saved = accepted_is_valid(rf, d)
    check_bytes(json.dumps(doc).encode(), d, expect=rf is not None)
    return saved if rf is not None else None


#: keys the writer derives (from ``spec`` and ``mesh``) rather than keeps
DERIVED = ("label", "method")


def kept(saved: dict | None, path: list, value) -> None:
    """An accepted string or boolean is stored as it was, never converted: a number given as "1.0" or
    True where a number belongs must be refused, not read as 1.0."""
    if saved is None or jtype(value) not in ("string", "bool") or path[0] in DERIVED:
        return
    try:
        now = at(saved, path)
    except (KeyError, IndexError, TypeError):
        return  # not stored (an unknown key): nothing was converted
    assert jtype(now) == jtype(value) and now == value, f"{path}: {value!r} was accepted as {now!r}"


def check_bytes(data: bytes, d: Path, expect: bool | None = None) -> None:
    p = d / "mutated.json"
    p.write_bytes(data)
    try:
        rf = ResultFile.load(p)
    except InputError as e:
        one_line(e)
        assert not expect, f"the document was accepted, its file refused: {e}"
    else:
        assert expect is not False, "the document was refused, its file accepted"
        if expect is None:
            accepted_is_valid(rf, d)


@PROPERTY
@given(data=st.data(), name=st.sampled_from(NAMES))
def test_value_replaced_by_another_type(env, data, name):
    doc = json.loads(env.text[name])
    path = walk(data, doc)
    old = at(doc, path)
    kind = data.draw(st.sampled_from([k for k in VALUES if k != jtype(old)]), label="type")
    value = data.draw(VALUES[kind], label="value")
    at(doc, path[:-1])[path[-1]] = value
    kept(check_document(doc, env.dir), path, value)


@PROPERTY
@given(data=st.data(), name=st.sampled_from(NAMES))
def test_value_replaced_by_any_value(env, data, name):
    """Same type included: out-of-range numbers, unknown strings, other objects and lists."""
    doc = json.loads(env.text[name])
    path = walk(data, doc)
    old = at(doc, path)
    strategy = st.one_of(*VALUES.values())
    if isinstance(old, (int, float)) and not isinstance(old, bool):  # numbers near the old one
        strategy = strategy | st.sampled_from([-old, old * 1e6, old + 1e-9, 0, math.nan, math.inf])
    value = data.draw(strategy, label="value")
    at(doc, path[:-1])[path[-1]] = value
    kept(check_document(doc, env.dir), path, value)


@PROPERTY
@given(data=st.data(), name=st.sampled_from(NAMES))
def test_key_or_item_deleted(env, data, name):
    doc = json.loads(env.text[name])
    path = walk(data, doc)
    parent = at(doc, path[:-1])
    del parent[path[-1]]
    check_document(doc, env.dir)


@PROPERTY
@given(data=st.data(), name=st.sampled_from(NAMES))
def test_text_truncated(env, data, name):
    raw = env.full[name].encode()
    cut = data.draw(st.integers(0, len(raw) - 1) | st.integers(len(raw) - 200, len(raw) - 1), label="cut")
    check_bytes(raw[:cut], env.dir)


_JSONISH = b'0123456789.-+eE"[]{},: ntfaluNI\\'


@PROPERTY
@given(data=st.data(), name=st.sampled_from(NAMES))
def test_bytes_flipped(env, data, name):
    raw = bytearray(env.text[name].encode())
    for _ in range(data.draw(st.integers(1, 8), label="flips")):
        i = data.draw(st.integers(0, len(raw) - 1), label="at")
        if data.draw(st.booleans(), label="xor"):
            raw[i] ^= data.draw(st.integers(1, 255), label="mask")
        else:
            raw[i] = data.draw(st.sampled_from(_JSONISH), label="byte")
    check_bytes(bytes(raw), env.dir)


def test_the_base_documents_are_valid(env):
    """The property starts from valid documents (else every mutation would merely be refused)."""
    for name in NAMES:
        for text in (env.full[name], env.text[name]):
            accepted_is_valid(ResultFile.from_dict(json.loads(text), name), env.dir)
    assert len(json.loads(env.text["A"])["trajectory"]["t"]) < 20 < len(json.loads(env.full["A"])["trajectory"]["t"])


# --- Reader -------------------------------------------------------------------------------------------

def failing(fn, *words) -> str:
    with pytest.raises(InputError) as e:
        fn()
    msg = str(e.value)
    assert len(msg.splitlines()) == 1, msg
    for w in words:
        assert w in msg, (w, msg)
    return msg


@pytest.mark.parametrize("value,why", [
    ([["1.0", "2.0"]], "[0, 0]' must be a number, got '1.0'"), ([[1.0, True]], "[0, 1]' must be a number, got True"), ([[1.0, None]], "not finite"), ([[1.0, math.nan]], "nan"),
    ([[1.0, math.inf]], "inf"), ([[1.0, 2e12]], "outside"), ([[1.0, 10**400]], ""), ([[1.0], [2.0, 3.0]], ""),
    ([[1.0, [2.0]]], ""), ([[1.0, {}]], ""), ([1.0, 2.0], "shape"), ([[1.0, 2.0, 3.0]], "shape"), ("1.0", "numeric"),
    ({"a": 1}, "numeric"), (None, "numeric"), (3.0, "numeric")])
def test_reader_array_refuses(value, why):
    msg = failing(lambda: Reader("f.json").array(value, "trajectory.q", (None, 2)), "f.json", "'trajectory.q")
    assert why in msg


def test_reader_array_accepts_numbers_and_checks_bounds():
    a = Reader("f").array([[1, 2.5], [-3, 0]], "k", (2, 2), -3, 2.5)
    assert a.dtype == np.float64 and a.tolist() == [[1.0, 2.5], [-3.0, 0.0]]
    failing(lambda: Reader("f").array([[1, 2.5]], "k", (1, 2), 0, 2.0), "'k[0, 1]'", "outside")
    failing(lambda: Reader("f").array([[1, 2]], "k", (2, 2)), "'k'", "shape")


@pytest.mark.parametrize("value", ["1", True, False, None, [1], {}, math.nan, math.inf, -math.inf, 10**400, 6.0, -1])
def test_reader_number_refuses(value):
    failing(lambda: Reader("f").number(value, "speed", 0.0, 5.0), "'speed'")


def test_reader_number_optional_and_integer():
    assert Reader("f").number(None, "x", optional=True) is None and Reader("f").number(3, "x") == 3.0
    assert Reader("f").integer(7, "n", 1, 10) == 7
    for bad in (True, 7.0, "7", 0, 11, None):
        failing(lambda bad=bad: Reader("f").integer(bad, "n", 1, 10), "'n'")


def test_reader_messages_stay_one_line_whatever_the_key(env):
    """Keys and values come from the file: a newline in them must not break the message."""
    failing(lambda: Reader("f").number("x", "cost_terms.a\nb"), "cost_terms")
    failing(lambda: Reader("f").string(1, "violations.\u2028"), "violations")
    failing(lambda: Reader("f").string("bad\nvalue", "gait", ("A", "B")), "'gait'")
    doc = json.loads(env.text["A"])
    for key, value in [("cost_terms", {"x\ny": "cheap"}), ("spec", dict(doc["spec"], **{"new\nkey": 1})),
                       ("mesh", dict(doc["mesh"], **{"odd\rkey": 1})), ("violations", {"a\nb": 1.0}),
                       ("constraints", {"p\nq": [1]})]:
        failing(lambda bad=dict(doc, **{key: value}): ResultFile.from_dict(bad, "f.json"), "f.json")
    bad = json.loads(env.text["A"])
    bad["trajectory"]["phase"][0] = "flat\nfoot"
    failing(lambda: ResultFile.from_dict(bad, "f.json"), "'trajectory.phase'")


# --- read_json ----------------------------------------------------------------------------------------

def test_read_json_nesting_bound(tmp_path):
    ok, deep = tmp_path / "ok.json", tmp_path / "deep.json"
    ok.write_text("[" * 50 + "]" * 50)
    assert read_json(ok) == eval("[" * 50 + "]" * 50)
    for depth in (schema.MAX_DEPTH + 1, 900, 100_000):
        deep.write_text("[" * depth + "]" * depth)
        failing(lambda: read_json(deep), "nested")


def test_read_json_big_integers_reach_the_reader(tmp_path):
    """An integer of more digits than Python converts is read as +-inf, so that the reader names the key
    (not a ValueError of the integer conversion); shorter integers stay exact integers."""
    p = tmp_path / "big.json"
    p.write_text('{"speed": ' + "9" * 5000 + ', "low": -' + "9" * 5000 + ', "n": ' + "1" * 350
                 + ', "small": 12345678901234567890}')
    d = read_json(p)
    assert d["speed"] == math.inf and d["low"] == -math.inf
    assert d["n"] == int("1" * 350) and d["small"] == 12345678901234567890
    failing(lambda: Reader("f").number(d["speed"], "speed", 0, 5), "'speed'")
    failing(lambda: Reader("f").number(d["n"], "speed", 0, 5), "'speed'")


def test_mesh_fractions_of_huge_integers_are_refused(env):
    """Mesh.from_dict converts its fractions with float(): a 400-digit integer must be refused first."""
    doc = json.loads(env.text["B"])
    doc["mesh"] = {"name": "dt", "nodes": 20, "grade": 0, "mesh": {"flat": [0.5, 10**400], "toe": [1.0]}}
    failing(lambda: ResultFile.from_dict(doc, "f.json"), "'mesh.mesh.flat' has a number too large")
    doc["mesh"]["mesh"] = {"flat": [0.5, 0.5], "toe": [1.0]}
    assert ResultFile.from_dict(doc, "f.json").method.mesh.names == ("flat", "toe")
    for mesh, key in [({"toe": [1.0], "flat": [1.0]}, "'mesh.mesh'"), ({"flat": [1.0]}, "'mesh.mesh'"),
                      ({"flat": [1.0], "toe": [0.5]}, "mesh"), ({"flat": ["1"], "toe": [1.0]}, "'mesh.mesh.flat[0]'")]:
        doc["mesh"]["mesh"] = mesh
        failing(lambda: ResultFile.from_dict(doc, "f.json"), key)
    doc["mesh"] = {"name": "dt", "nodes": {"flat": 10}, "grade": 0}
    failing(lambda: ResultFile.from_dict(doc, "f.json"), "'mesh.nodes'")
    doc["mesh"] = {"name": "spline", "nodes": 10, "toe": "time-warp"}
    failing(lambda: ResultFile.from_dict(doc, "f.json"), "'mesh.toe'")


def test_read_json_size_bound_message(tmp_path, monkeypatch):
    p = tmp_path / "r.json"
    p.write_text(" " * 5000 + "{}")
    monkeypatch.setattr(schema, "MAX_BYTES", 1000)
    msg = failing(lambda: read_json(p), "larger than")
    assert "1000 bytes" in msg or "MB" in msg and " 0 MB" not in msg
