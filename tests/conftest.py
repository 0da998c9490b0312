"""Shared fixtures, and the robot of the tests.

The tests of the machinery (transcription, pipeline, verification, CLI, plots) run on the
anthropometric robot (problems/hydroid-anthropometric/): ``$GAITOPT_ROBOT`` points the default robot
there for the session unless it is already set. On it a cold gait A solve at N = 8 takes about 250
iterations; on the calibrated robot (problems/hydroid/hydroid.toml, the default for users) the
paper's splines stop at their iteration cap and dt from the first guess takes about 365 iterations,
so the suite would not fit its 10 minutes. The calibrated robot's own tests name it explicitly:
the regression guard (each result's own robot), the calibrated gait A at 1 m/s
(tests/test_sweep_regression.py), the reduced Fig. 9 sweep (``--robot``), and
tests/test_robot_urdf.py (every robot file, and the default without the variable).
"""

import os

import pytest

from gaitopt.provenance import problems_dir
from gaitopt.robot.model import ROBOT_ENV

#: the robot of the machinery tests
ANTHROPOMETRIC = problems_dir() / "hydroid-anthropometric" / "hydroid-anthropometric.toml"
os.environ.setdefault(ROBOT_ENV, str(ANTHROPOMETRIC))
#: the commands' default compile mode (AUTO) would start gcc in the background into the user's cache: the
#: suite runs them interpreted unless a test asks (tests/test_transcription_compiled.py tests AUTO itself)
os.environ.setdefault("GAITOPT_COMPILE", "0")


@pytest.fixture(scope="session")
def compiled_cache(tmp_path_factory):
    """One fresh cache of compiled per-point Functions for the session: gcc runs once per distinct set
    of path and cost terms, as it would for a user."""
    return tmp_path_factory.mktemp("gaitopt-cache")


@pytest.fixture(scope="session")
def script():
    """``script("calibrate")``: scripts/calibrate.py imported as a module (the scripts are not a package)."""
    import importlib.util

    from gaitopt.provenance import repo_root

    def load(name: str):
        spec = importlib.util.spec_from_file_location(name, repo_root() / "scripts" / f"{name}.py")
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        return mod

    return load


@pytest.fixture
def no_solve(monkeypatch):
    """Make any solve fail loudly: the tests using it must be decided before the solve starts."""
    import gaitopt.solve.pipeline as pipeline

    def solve_gait(*args, **kwargs):
        raise AssertionError("the solve started")

    monkeypatch.setattr(pipeline, "solve_gait", solve_gait)


@pytest.fixture
def one_line_error(capsys):
    """``one_line_error()``: the captured stderr, asserted to be one ``gaitopt: error:`` line."""
    def read() -> str:
        err = capsys.readouterr().err
        assert err.startswith("gaitopt: error: ") and err.count("\n") == 1, err
        return err

    return read


def tree(d) -> list[str]:
    """The names of every file and directory under ``d``, sorted."""
    return sorted(p.name for p in d.rglob("*"))
