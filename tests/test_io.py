"""Tests for gaitopt.io: atomic writes and JSON conversion."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from conftest import tree

from gaitopt import io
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


def test_prove_writable_leaves_nothing(tmp_path):
    assert io.prove_writable(tmp_path / "r.json") == tmp_path / "r.json"
    assert list(tmp_path.iterdir()) == []


KILLED_WRITE = """
import os, signal, sys
from gaitopt import io
os.replace = lambda *a: os.kill(os.getpid(), signal.SIGKILL)  # killed between the temp file and the rename
io.atomic_write_text(sys.argv[1], "new")
"""


def test_temp_file_of_a_killed_write_is_cleaned(tmp_path):
    target = tmp_path / "r.json"
    target.write_text("old")
    r = subprocess.run([sys.executable, "-c", KILLED_WRITE, str(target)], capture_output=True, text=True)
    assert r.returncode == -signal.SIGKILL
    left = [p.name for p in tmp_path.iterdir() if p.name != "r.json"]
    assert len(left) == 1 and left[0].startswith(".r.json.") and left[0].endswith(".tmp")  # reproduced
    assert target.read_text() == "old"
    io.atomic_write_text(target, "newer")  # the next write into the directory removes it
    assert tree(tmp_path) == ["r.json"] and target.read_text() == "newer"


def test_live_and_foreign_files_are_kept(tmp_path):
    """A temporary file of a running writer (this process) and unrelated dot files stay; one of a
    dead writer, or of the old naming scheme older than an hour, goes."""
    live = tmp_path / f".a.json.{os.getpid()}.abcd1234.tmp"
    dead_pid = 2 ** 22 + 12345  # above the default pid_max: no such process
    dead = tmp_path / f".b.json.{dead_pid}.abcd1234.tmp"
    legacy_old = tmp_path / ".c.json.k2j4h5g6.tmp"
    legacy_new = tmp_path / ".d.json.k2j4h5g6.tmp"
    other = [tmp_path / ".gitkeep", tmp_path / ".notes.tmp", tmp_path / "e.tmp"]
    for p in (live, dead, legacy_old, legacy_new, *other):
        p.write_text("x")
    hour_ago = time.time() - 3700
    os.utime(legacy_old, (hour_ago, hour_ago))
    assert sorted(io.clean_stale(tmp_path)) == sorted([dead, legacy_old])
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(p.name for p in (live, legacy_new, *other))


def test_failed_write_removes_its_temp_file(tmp_path, monkeypatch):
    def fail(*a):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", fail)
    with pytest.raises(OSError):
        io.atomic_write_json(tmp_path / "r.json", {"a": 1})
    assert list(tmp_path.iterdir()) == []
