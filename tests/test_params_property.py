"""Property-based test of the robot parameter loader (hypothesis; issue 10).

Any mutation of the valid Hydroid file -- a value replaced by any TOML value (numbers of any size,
NaN, infinities, strings, booleans, arrays, tables, dates), a key removed or added, bytes flipped,
inserted or deleted -- gives either a valid robot (its URDF builds a 15-joint Pinocchio model of the
declared mass) or an InputError whose message is one line. Never another exception.

Derandomised (a fixed sequence of examples, no example database) and small enough to run in seconds.
"""

import datetime
import json
import math
import re
import tomllib

import pytest

pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from gaitopt.errors import InputError  # noqa: E402
from gaitopt.robot.model import default_params_path  # noqa: E402
from gaitopt.robot.params import load_params  # noqa: E402

TEXT = default_params_path().read_bytes()
DOC = tomllib.loads(TEXT.decode("utf-8"))

SETTINGS = settings(max_examples=150, derandomize=True, database=None, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


# --- a minimal TOML writer (everything as nested inline tables) ------------------------------------

def _key(k: str) -> str:
    return k if re.fullmatch(r"[A-Za-z0-9_-]+", k) else json.dumps(k)


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)  # JSON string escapes are TOML basic-string escapes
    if isinstance(v, (datetime.datetime, datetime.date, datetime.time)):
        return v.isoformat()
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(type(v))


def dumps(doc: dict) -> str:
    return "".join(f"{_key(k)} = {_value(v)}\n" for k, v in doc.items())


def _leaves(d, prefix=()):
    """Every path to a value of the document (tables included)."""
    for k, v in d.items():
        yield prefix + (k,)
        if isinstance(v, dict):
            yield from _leaves(v, prefix + (k,))


PATHS = sorted(_leaves(DOC))

# TOML scalars, then arrays and tables of them
_text = st.text(alphabet=st.characters(exclude_categories=("Cs",)), max_size=12)
_scalar = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.integers(), st.integers(-(10**400), 10**400),
    st.booleans(), _text, st.sampled_from([0, -1, 0.5, 1.0, 2.0, 5.0, -0.1, 1e308, 4.0, math.pi, 3.2]),
    st.dates(), st.datetimes(),
)
_values = st.recursive(_scalar, lambda inner: st.one_of(st.lists(inner, max_size=3),
                                                         st.dictionaries(_text, inner, max_size=3)),
                       max_leaves=6)


def _copy(d):
    return {k: _copy(v) if isinstance(v, dict) else v for k, v in d.items()}


def _at(doc, path):
    for k in path[:-1]:
        doc = doc[k]
    return doc


@st.composite
def mutated(draw) -> bytes:
    kind = draw(st.sampled_from(["replace", "number", "delete", "add", "bytes"]))
    if kind == "bytes":
        data = bytearray(TEXT)
        for _ in range(draw(st.integers(1, 4))):
            i = draw(st.integers(0, len(data) - 1))
            op = draw(st.sampled_from(["flip", "insert", "delete"]))
            b = draw(st.integers(0, 255))
            if op == "flip":
                data[i] = b
            elif op == "insert":
                data.insert(i, b)
            else:
                del data[i]
        return bytes(data)
    doc = _copy(DOC)
    path = draw(st.sampled_from(PATHS))
    parent = _at(doc, path)
    if kind == "replace":
        parent[path[-1]] = draw(_values)
    elif kind == "number":  # a plausible edit of one number: its value only
        target = parent[path[-1]]
        if isinstance(target, dict) and "value" in target:
            target["value"] = draw(_scalar)
        else:
            parent[path[-1]] = draw(_scalar)
    elif kind == "delete":
        del parent[path[-1]]
    else:
        host = parent[path[-1]] if isinstance(parent[path[-1]], dict) else parent
        host[draw(_text)] = draw(_values)
    return dumps(doc).encode("utf-8")


def test_writer_round_trips_the_valid_file(tmp_path):
    path = tmp_path / "robot.toml"
    path.write_text(dumps(DOC))
    assert tomllib.loads(path.read_text()) == DOC
    assert load_params(path).total_mass == pytest.approx(40.75)


@SETTINGS
@given(data=mutated())
def test_any_mutation_gives_a_valid_robot_or_a_one_line_input_error(tmp_path, data):
    import numpy as np
    import pinocchio as pin

    from gaitopt.robot.urdf import generate_urdf

    path = tmp_path / "robot.toml"
    path.write_bytes(data)
    try:
        p = load_params(path)
    except InputError as e:
        msg = str(e)
        assert msg and "\n" not in msg and "\r" not in msg, repr(msg)
        return
    # accepted: a valid robot
    values = [prm.value for _, prm in p.all_params()]
    assert all(math.isfinite(v) for v in values)
    assert all(0.0 <= b.com_fraction.value <= 1.0 for b in p.bodies.values() if b.com_fraction is not None)
    assert all(j.lower.value < j.upper.value for j in p.joints.values())
    model = pin.buildModelFromXML(generate_urdf(p))
    assert model.njoints == 16  # universe + 15 revolute joints
    mass = sum(I.mass for I in model.inertias)
    assert mass == pytest.approx(p.robot["total_mass"].value, abs=2e-3) and np.isfinite(mass)
