"""Whether the ``robots`` extra (example-robot-data: the G1's and Talos's URDFs) is installed, and the
skip mark of the tests that need it."""

import importlib.metadata

import pytest

try:
    importlib.metadata.distribution("example-robot-data")
    HAVE_ERD = True
except importlib.metadata.PackageNotFoundError:
    HAVE_ERD = False
needs_erd = pytest.mark.skipif(not HAVE_ERD, reason="example-robot-data is not installed (pip install gaitopt[robots])")
