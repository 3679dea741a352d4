"""Shared scenes and paths for the Python tests."""

from __future__ import annotations

import os
import pathlib
import shutil

import pytest

import origami_fpm as of

ROOT = pathlib.Path(__file__).resolve().parents[2]


def paper_unit(loops=1, **overrides):
    """The paper's 1-loop unit (or `loops` loops) in its regime (masses x4e4, dt = 1 ms), one
    thread."""
    base = {"solver.dt": 1e-3, "solver.mass_scaling": 4e4, "solver.threads": 1, "solver.t_end": 60.0}
    base.update(overrides)
    return of.Scene.resch(loops=loops, **base)


@pytest.fixture
def unit():
    return paper_unit()


@pytest.fixture(scope="session")
def cli() -> pathlib.Path:
    """The CLI binary built by `cargo build --release` (the test command builds it first)."""
    path = pathlib.Path(os.environ.get("ORIGAMI_FPM_CLI", ROOT / "target" / "release" / "origami-fpm"))
    if not path.exists():
        found = shutil.which("origami-fpm")
        assert found, f"the CLI binary is not built at {path}"
        path = pathlib.Path(found)
    return path
