"""pytest configuration shared by the tests and the doctests of ``src/jamflow``."""

import pytest


@pytest.fixture(autouse=True)
def _doctests_in_a_fresh_directory(request, tmp_path, monkeypatch):
    """A docstring example that writes files (``write_lattice_run("run.h5")``) writes them
    into a temporary directory of its own."""
    if isinstance(request.node, pytest.DoctestItem):
        monkeypatch.chdir(tmp_path)
