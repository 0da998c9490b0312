"""Tests for gaitopt.provenance."""

import re
import shutil
import subprocess
from datetime import datetime, timedelta, timezone
from importlib.metadata import version

import pytest

import gaitopt
from gaitopt import provenance as prov
from gaitopt.errors import InputError


def test_keys_version_and_timestamp():
    p = prov.provenance()
    assert set(p) == {"gaitopt_version", "git_commit", "created"}
    assert p["gaitopt_version"] == gaitopt.__version__ == version("gaitopt")
    created = datetime.fromisoformat(p["created"])
    assert created.utcoffset() == timedelta(0)
    assert created.microsecond == 0
    assert abs(datetime.now(timezone.utc) - created) < timedelta(minutes=1)


def test_commit_of_this_checkout():
    commit = prov.provenance()["git_commit"]
    head = subprocess.run(["git", "-C", str(prov.repo_root()), "rev-parse", "HEAD"],
                          capture_output=True, text=True) if shutil.which("git") else None
    if head is None or head.returncode != 0:
        assert commit == "unknown"
    else:
        assert re.fullmatch(head.stdout.strip() + r"(-dirty)?", commit)


@pytest.mark.skipif(shutil.which("git") is None, reason="git not installed")
def test_clean_and_dirty_detection(tmp_path, monkeypatch):
    def git(*args):
        return subprocess.run(["git", "-C", str(tmp_path), "-c", "user.name=t",
                               "-c", "user.email=t@t", *args], check=True,
                              capture_output=True, text=True).stdout.strip()
    git("init", "-q")
    (tmp_path / "a").write_text("1")
    git("add", "a")
    git("commit", "-q", "-m", "x")
    head = git("rev-parse", "HEAD")
    monkeypatch.setattr(prov, "repo_root", lambda: tmp_path.resolve())
    assert prov.git_commit() == head
    (tmp_path / "results").mkdir()
    (tmp_path / "results" / "r.json").write_text("{}")  # outputs do not count
    assert prov.git_commit() == head
    (tmp_path / "a").write_text("2")
    assert prov.git_commit() == head + "-dirty"


def test_not_a_repo_or_no_git_gives_unknown(tmp_path, monkeypatch):
    monkeypatch.setattr(prov, "repo_root", lambda: tmp_path.resolve())
    assert prov.git_commit() == "unknown"
    monkeypatch.setenv("PATH", str(tmp_path))  # git not found
    monkeypatch.setattr(prov, "repo_root", lambda: prov.Path(gaitopt.__file__).resolve().parent.parent)
    assert prov.git_commit() == "unknown"


def test_repo_root_is_checkout():
    root = prov.repo_root()
    assert (root / "gaitopt" / "__init__.py").resolve() == prov.Path(gaitopt.__file__).resolve()
    assert (root / "pyproject.toml").is_file()


def test_problems_dir(tmp_path, monkeypatch):
    monkeypatch.setattr(prov, "repo_root", lambda: tmp_path)
    with pytest.raises(InputError, match="editable") as err:
        prov.problems_dir()
    assert str(tmp_path / "problems") in str(err.value)
    (tmp_path / "problems").mkdir()
    assert prov.problems_dir() == tmp_path / "problems"
