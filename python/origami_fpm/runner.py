"""Running one scene: :func:`run` and its :class:`Result`."""

from __future__ import annotations

import os
from typing import List, Optional, Union

import numpy as np

from . import _core
from ._progress import ProgressArg, make_bar
from .scene import Scene, SceneLike, as_scene
from .types import BoolArray, CreaseKind, EnergyHistory, FloatArray, IntArray, RunOutput, Summary, SurfaceCurvature

PathLike = Union[str, "os.PathLike[str]"]


class Result:
    """The outcome of :func:`run`. Arrays are NumPy arrays that own the Rust buffers.

    Attributes:
        time: (frames,) simulated time of each frame, s.
        positions: (frames, particles, 3) particle positions, m.
        dihedral_deg: (frames, creases) dihedral of every crease, the paper's unsigned
            convention in degrees (0 = pressed together, 180 = flat).
        energy: named (samples,) arrays, J: ``time`` (s), ``stored``, ``released``,
            ``remaining``, ``strain``, ``kinetic``, ``damping``, ``contact``, ``actuation``
            (work of neutral-angle ramps), ``numerical`` (the implicit method's numerical
            dissipation; 0 for the explicit one).
        crease_kind: (creases,) ``"y"``, ``"axis"``, ``"tuck_edge"``, ``"fold"`` or ``"facet"``.
        crease_tuck, crease_ring: (creases,) tuck and ring of each crease, -1 where none.
        crease_group: (creases,) the crease group of each Y crease, which is its tuck's id
            (a tuck's three Y creases form one group), -1 for other creases.
        crease_locked: (creases,) bool, the creases a ``[[crease_group]]`` lock holds.
        crease_nodes: (creases, 4) particles (i, j, k, l): hinge j-k, wing tips i and l.
        panels: (panels, 3) particle indices of each triangle.
        panel_tuck: (panels,) the tuck of each tuck panel (bordering a Y crease), -1 otherwise.
        flat_positions: (particles, 3) the flat crease pattern, m.
        top_vertex_particles: (tucks, 3) the particles averaged into each vertex of the
            top-surface mesh (a tuck's three edge midpoints); empty without tucks.
        top_faces: (faces, 3) the top-surface mesh's triangles (one per inner top triangle).
        summary: the record the CLI's ``--summary`` JSON holds, as a dict.
        report: the lines ``origami-fpm run`` prints of the run (stop, energy balance, contact,
            symmetry, final dihedrals by crease kind).
        scene: the scene that was run.
    """

    def __init__(self, raw: RunOutput, scene: Scene) -> None:
        self.time: FloatArray = raw["time"]
        self.positions: FloatArray = raw["positions"]
        self.dihedral_deg: FloatArray = raw["dihedral_deg"]
        self.energy: EnergyHistory = raw["energy"]
        self.crease_kind: List[CreaseKind] = raw["crease_kind"]
        self.crease_tuck: IntArray = raw["crease_tuck"]
        self.crease_ring: IntArray = raw["crease_ring"]
        self.crease_group: IntArray = raw["crease_group"]
        self.crease_locked: BoolArray = raw["crease_locked"]
        self.crease_nodes: IntArray = raw["crease_nodes"]
        self.panels: IntArray = raw["panels"]
        self.panel_tuck: IntArray = raw["panel_tuck"]
        self.flat_positions: FloatArray = raw["flat_positions"]
        self.top_vertex_particles: IntArray = raw["top_vertex_particles"]
        self.top_faces: IntArray = raw["top_faces"]
        self.summary: Summary = raw["summary"]
        self.report: List[str] = raw["report"]
        self.scene = scene

    @property
    def frames(self) -> int:
        """Number of recorded frames."""
        return int(self.time.shape[0])

    @property
    def final_dihedral_deg(self) -> FloatArray:
        """(creases,) dihedrals at the end of the run, degrees."""
        final: FloatArray = self.dihedral_deg[-1]
        return final

    @property
    def balance_error(self) -> float:
        """The run's energy balance error: the largest mismatch of the energy ledger over the run,
        relative to the largest energy released (docs/design/model.md, "Energy")."""
        return self.summary["energy"]["balance_error"]

    @property
    def stop_reason(self) -> str:
        """``"rest"``, ``"t_end"``, ``"interrupted"`` or ``"unstable"``."""
        return self.summary["solver"]["stop_reason"]

    def top_surface(self, frame: int = -1) -> FloatArray:
        """(vertices, 3) the top-surface mesh's vertices (tuck axes) at ``frame``, m."""
        vertices: FloatArray = self.positions[frame][self.top_vertex_particles].mean(axis=1)
        return vertices

    def curvature(self, frame: int = -1) -> SurfaceCurvature:
        """Curvature of the top surface at ``frame``: ``gaussian`` (1/m²) and ``mean`` (1/m)
        per vertex (NaN on the boundary), ``k1``, ``k2`` (1/m, quadric fit), ``radius`` (m),
        ``class`` (dome / saddle / cylinder / flat) and ``vertices``. Signs: a dome bulging
        up (normals up) is positive."""
        if len(self.top_faces) == 0:
            raise ValueError("this pattern has no top-surface mesh (it needs tucks with inner top triangles)")
        points = np.ascontiguousarray(self.top_surface(frame))
        c = _core.mesh_curvature(points, np.ascontiguousarray(self.top_faces))
        return {
            "gaussian": c["gaussian"],
            "mean": c["mean"],
            "k1": c["k1"],
            "k2": c["k2"],
            "radius": c["radius"],
            "class": c["class"],
            "vertices": points,
        }

    def __repr__(self) -> str:
        s = self.summary["solver"]
        return f"Result({self.frames} frames, {s['steps']} steps, stop_reason={s['stop_reason']!r})"


def run(
    scene: SceneLike,
    *,
    progress: ProgressArg = None,
    frame_interval: Optional[float] = None,
    summary: Optional[PathLike] = None,
    state: Optional[PathLike] = None,
    fold: Optional[PathLike] = None,
    obj: Optional[PathLike] = None,
    vtk: Optional[PathLike] = None,
) -> Result:
    """Runs a scene to rest or ``solver.t_end``, releasing the GIL while it runs.

    Args:
        scene: a :class:`Scene`, nested tables, or a scene TOML path.
        progress: ``None`` (a tqdm bar when in an interactive terminal), ``True``/``False``,
            or a callable ``f(t, t_end)`` called every 20 ms.
        frame_interval: simulated seconds between recorded frames (default: t_end/200, at
            least ``solver.sample_interval``); the last state is always a frame.
        summary: write the summary here as JSON (the CLI's ``--summary``).
        state: write the final state here as JSON: positions and panels (``--state``).
        fold: write the pattern with its start and final states here as FOLD 1.2 (``--fold``).
        obj: write the final shape here as a Wavefront OBJ mesh (``--obj``).
        vtk: write the final shape here as a legacy VTK mesh with panel kinds and curvature
            (``--vtk``).

    The files are written by the same code as the CLI's, byte for byte, each through a
    temporary name and a rename, once the run has ended: also for a run stopped as unstable
    (of its last good sample) or interrupted (``stop_reason = "interrupted"``).

    Raises:
        SceneError: a bad scene value (names the field).
        UnstableError: the solver stopped the run as unstable; its message says where and
            what to try, ``err.result`` holds the run up to its last good sample.
        KeyboardInterrupt: Ctrl-C, within a fraction of a second.
        OSError: an output file could not be written.
    """
    scene = as_scene(scene)
    bar, callback = make_bar(progress, total=float(scene.tables["solver"]["t_end"]), unit="s")
    try:
        raw = _core.run(
            scene.tables, frame_interval, callback, summary=summary, state=state, fold=fold, obj=obj, vtk=vtk
        )
    finally:
        if bar is not None:
            bar.close()
    result = Result(raw, scene)
    unstable = raw["unstable"]
    if unstable is not None:
        unstable.result = result
        raise unstable
    return result
