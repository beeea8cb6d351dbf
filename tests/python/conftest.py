"""pytest setup: the module is imported from the build tree (ctest sets PYTHONPATH to build/python)."""

import os

import pytest

import hqd


@pytest.fixture(scope="session")
def genus2():
    """A small procedural genus-2 surface and its automatic handle loops."""
    V, F = hqd.generate_surface(2, 10)
    return V, F, hqd.automatic_loops(V, F)


@pytest.fixture(scope="session")
def genus2_result(genus2):
    V, F, loops = genus2
    return hqd.parameterize(V, F, loops, tolerance=1e-6)


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("HQD_CLI")
    if not path or not os.path.exists(path):
        pytest.skip("HQD_CLI (path to build/bin/hqd) not set")
    return path
