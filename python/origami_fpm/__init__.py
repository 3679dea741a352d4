"""origami_fpm: free, energy-driven unfolding of origami tessellations (bar-and-particle finite
particle method), driven from Python. The solver is the Rust core; this package adds scenes,
runs, sweeps (on this machine or a Dask cluster), inverse design of crease programs
(``design``, ``reach``), plots and an interactive 3D view (``view``).

>>> import origami_fpm as of
>>> result = of.run(of.Scene.resch(loops=1, **{"solver.dt": 1e-3, "solver.mass_scaling": 4e4}))
>>> result.positions.shape  # (frames, particles, 3)

Angles: the paper's unsigned dihedral in degrees (0 = pressed together, 180 = flat sheet).
Units: SI.
"""

from __future__ import annotations

from . import _core
from .design import Design, design, dome_range, reach
from .errors import DesignError, MissingExtraError, OrigamiError, SceneError, UnstableError
from .mcap_io import McapResult, load_mcap
from .runner import Result, run
from .scene import Scene
from .sweep import expand, figures, sweep
from .view import View, view

__version__: str = _core.__version__

__all__ = [
    "Design",
    "DesignError",
    "MissingExtraError",
    "OrigamiError",
    "Result",
    "Scene",
    "SceneError",
    "UnstableError",
    "View",
    "McapResult",
    "design",
    "dome_range",
    "expand",
    "load_mcap",
    "reach",
    "figures",
    "run",
    "sweep",
    "view",
    "__version__",
]
