"""Where results came from: version, git commit, timestamp; repo-relative paths."""

from __future__ import annotations

import subprocess
from datetime import datetime, timezone
from pathlib import Path

from gaitopt import __version__
from gaitopt.errors import InputError


def repo_root() -> Path:
    """Return the checkout containing the package (parent of ``gaitopt/``)."""
    return Path(__file__).resolve().parent.parent


def relative_path(path) -> str:
    """``path`` relative to the checkout (``repo_root()``) if it lies inside it, else as given."""
    try:
        return str(Path(path).resolve().relative_to(repo_root()))
    except ValueError:
        return str(path)


def problems_dir() -> Path:
    """Return ``repo_root()/"problems"``; raise InputError if it is missing."""
    d = repo_root() / "problems"
    if not d.is_dir():
        raise InputError(
            f"problems directory not found at {d}; gaitopt must be installed "
            "editable from a checkout (pip install -e .)")
    return d


def _git(*args: str) -> str | None:
    """Run git in repo_root(); return stripped stdout, or None on any failure."""
    try:
        r = subprocess.run(["git", "-C", str(repo_root()), *args],
                           capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return r.stdout.strip() if r.returncode == 0 else None


def git_commit() -> str:
    """Return HEAD's commit hash, with ``-dirty`` if the tree has changes outside ``results/`` (the
    outputs that commands regenerate: rewriting a result must not mark its own provenance dirty), or
    "unknown"."""
    top = _git("rev-parse", "--show-toplevel")
    if top is None or Path(top).resolve() != repo_root():
        return "unknown"  # not a checkout (or the package sits inside another repo)
    head = _git("rev-parse", "HEAD")
    if not head:
        return "unknown"
    status = _git("status", "--porcelain", "--", ".", ":(exclude)results")
    # a failed status check is reported as dirty: never claim a clean tree unverified
    return head + "-dirty" if status is None or status else head


def provenance() -> dict:
    """Return ``{"gaitopt_version", "git_commit", "created"}`` (created: UTC ISO 8601)."""
    return {
        "gaitopt_version": __version__,
        "git_commit": git_commit(),
        "created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
    }
