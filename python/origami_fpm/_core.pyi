"""Type stubs of the Rust extension module (crates/origami-fpm-py). Scenes go in as nested
tables (validated by the core: a bad value raises SceneError naming its dotted field), records
come back as the typed dicts of :mod:`origami_fpm.types`."""

import os
from typing import Callable, List, Mapping, Optional, Sequence, Union

import numpy as np
from numpy.typing import NDArray

from .types import Check, DesignOutput, MeshCurvature, PatternCounts, ReachPoint, RunOutput, SceneDict, SweepRow

_Path = Union[str, os.PathLike[str]]

__all__ = ["default_scene", "normalize_scene", "load_scene", "check", "check_text", "run", "sweep", "design", "reach", "flat_pattern", "mesh_curvature", "resch_pattern", "__version__"]

__version__: str

def default_scene() -> SceneDict: ...
def normalize_scene(scene: Mapping[str, object]) -> SceneDict: ...
def load_scene(path: _Path) -> SceneDict: ...
def check(scene: Mapping[str, object]) -> Check: ...
def check_text(scene: Mapping[str, object]) -> List[str]: ...
def run(
    scene: Mapping[str, object],
    frame_interval: Optional[float] = None,
    progress: Optional[Callable[[float, float], object]] = None,
    *,
    summary: Optional[_Path] = None,
    state: Optional[_Path] = None,
    fold: Optional[_Path] = None,
    obj: Optional[_Path] = None,
    vtk: Optional[_Path] = None,
) -> RunOutput: ...
def sweep(
    scenes: Sequence[Mapping[str, object]],
    threads: int = 0,
    progress: Optional[Callable[[int, int], object]] = None,
) -> List[SweepRow]: ...
def design(
    scene: Mapping[str, object],
    target: Mapping[str, object],
    settings: Mapping[str, object],
    progress: Optional[Callable[[str, float, float], object]] = None,
    frame_interval: Optional[float] = None,
) -> DesignOutput: ...
def reach(scene: Mapping[str, object], angles_deg: Sequence[float]) -> List[ReachPoint]: ...
def flat_pattern(scene: Mapping[str, object]) -> NDArray[np.float64]: ...
def mesh_curvature(points: NDArray[np.float64], faces: NDArray[np.int64]) -> MeshCurvature: ...
def resch_pattern(
    loops: int, side: float = 0.03, *, svg: Optional[_Path] = None, fold: Optional[_Path] = None
) -> PatternCounts: ...
