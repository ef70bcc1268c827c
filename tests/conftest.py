import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

import clshade  # noqa: E402


@pytest.fixture(scope="session")
def renderer():
    """One renderer (context, programs, buffers) shared by the whole suite."""
    return clshade.Renderer()


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def out_dir():
    d = ROOT / "out" / "tests"
    d.mkdir(parents=True, exist_ok=True)
    return d
