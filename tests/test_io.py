"""Tests for gaitopt.io: atomic writes and JSON conversion."""

import json
import os

import numpy as np
import pytest

from gaitopt.errors import InputError
from gaitopt.io import atomic_write_json, atomic_write_text, check_writable, to_jsonable


def test_text_written_completely_and_no_temp_left(tmp_path):
    target = tmp_path / "out.txt"
    text = "line\n" * 10000 + "end"
    assert atomic_write_text(target, text) == target
    assert target.read_text(encoding="utf-8") == text
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.txt"]


def test_overwrite_replaces_old_content(tmp_path):
    target = tmp_path / "out.txt"
    atomic_write_text(target, "old content that is longer")
    atomic_write_text(target, "new")
    assert target.read_text() == "new"


def test_result_file_is_not_private(tmp_path):
    target = tmp_path / "out.txt"
    old = os.umask(0o022)
    try:
        atomic_write_text(target, "x")
    finally:
        os.umask(old)
    assert target.stat().st_mode & 0o777 == 0o644


def test_json_roundtrip_numpy_and_full_precision(tmp_path):
    target = tmp_path / "r.json"
    obj = {"q": np.linspace(0.0, 1.0, 7).reshape(7, 1), "x": np.float64(1 / 3),
           "n": np.int64(14), "t": (0.1 + 0.2, 2), 3: "int key"}
    atomic_write_json(target, obj)
    back = json.loads(target.read_text())
    assert back["q"] == [[v] for v in np.linspace(0.0, 1.0, 7).tolist()]
    assert back["x"] == 1 / 3            # exact: full repr precision
    assert back["t"] == [0.30000000000000004, 2]
    assert back["n"] == 14 and isinstance(back["n"], int)
    assert back["3"] == "int key"


def test_to_jsonable_types():
    out = to_jsonable({"a": np.float32(0.5), "b": [np.bool_(True), (np.arange(2),)]})
    assert out == {"a": 0.5, "b": [True, [[0, 1]]]}
    assert type(out["a"]) is float and type(out["b"][0]) is bool
    json.dumps(out)


def test_json_failure_leaves_no_file(tmp_path):
    target = tmp_path / "r.json"
    with pytest.raises(TypeError):
        atomic_write_json(target, {"bad": object()})
    assert list(tmp_path.iterdir()) == []


def test_failure_mid_write_leaves_old_file_and_no_temp(tmp_path):
    target = tmp_path / "out.txt"
    atomic_write_text(target, "old")
    with pytest.raises(UnicodeEncodeError):
        atomic_write_text(target, "partial " * 1000 + "\ud800")  # lone surrogate: fails in write
    assert target.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.txt"]


def test_missing_directory_raises_input_error(tmp_path):
    target = tmp_path / "no" / "such" / "r.json"
    for call in (lambda: check_writable(target), lambda: atomic_write_json(target, {}),
                 lambda: atomic_write_text(target, "")):
        with pytest.raises(InputError) as err:
            call()
        assert str(tmp_path / "no" / "such") in str(err.value)
        assert "\n" not in str(err.value)
    assert not (tmp_path / "no").exists()


def test_parent_is_a_file_raises_input_error(tmp_path):
    (tmp_path / "f").write_text("")
    with pytest.raises(InputError, match="does not exist"):
        atomic_write_text(tmp_path / "f" / "r.json", "x")


def test_target_is_directory_raises_input_error(tmp_path):
    with pytest.raises(InputError, match="is a directory"):
        check_writable(tmp_path)


@pytest.mark.skipif(hasattr(os, "geteuid") and os.geteuid() == 0,
                    reason="root can write to read-only directories")
def test_unwritable_directory_raises_input_error(tmp_path):
    d = tmp_path / "ro"
    d.mkdir()
    d.chmod(0o500)
    try:
        with pytest.raises(InputError) as err:
            atomic_write_json(d / "r.json", {"a": 1})
        assert str(d) in str(err.value)
        assert list(d.iterdir()) == []
    finally:
        d.chmod(0o700)


def test_access_denied_raises_input_error(tmp_path, monkeypatch):
    monkeypatch.setattr(os, "access", lambda *a, **k: False)  # works even as root
    with pytest.raises(InputError, match="not writable") as err:
        atomic_write_text(tmp_path / "r.txt", "x")
    assert str(tmp_path) in str(err.value)
    assert list(tmp_path.iterdir()) == []
