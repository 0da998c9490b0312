"""Shared fixtures."""

import pytest


@pytest.fixture(scope="session")
def compiled_cache(tmp_path_factory):
    """One fresh cache of compiled per-point Functions for the session: gcc runs once per distinct set
    of path and cost terms, as it would for a user."""
    return tmp_path_factory.mktemp("gaitopt-cache")
