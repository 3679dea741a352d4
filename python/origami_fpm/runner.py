"""Running one scene: :func:`run` and its :class:`Result`."""

from __future__ import annotations

import json
import os
from typing import Any, Callable, Dict, List, Mapping, Optional, Union

import numpy as np

from . import _core
from ._progress import ProgressArg, make_bar
from .errors import UnstableError
from .scene import Scene, as_scene

SceneLike = Union[Scene, Mapping[str, Any], str, "os.PathLike[str]"]


class Result:
    """The outcome of :func:`run`. Arrays are NumPy arrays that own the Rust buffers.

    Attributes:
        time: (frames,) simulated time of each frame, s.
        positions: (frames, particles, 3) particle positions, m.
        dihedral_deg: (frames, creases) dihedral of every crease, the paper's unsigned
            convention in degrees (0 = pressed together, 180 = flat).
        energy: named (samples,) arrays, J: ``time`` (s), ``stored``, ``released``,
            ``remaining``, ``strain``, ``kinetic``, ``damping``, ``contact``, ``actuation``
            (work of neutral-angle ramps).
        crease_kind: (creases,) ``"y"``, ``"axis"``, ``"tuck_edge"`` or ``"fold"``.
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
        summary: the same dict as the CLI's ``--summary`` JSON.
    """

    time: np.ndarray
    positions: np.ndarray
    dihedral_deg: np.ndarray
    energy: Dict[str, np.ndarray]
    crease_kind: List[str]
    crease_tuck: np.ndarray
    crease_ring: np.ndarray
    crease_group: np.ndarray
    crease_locked: np.ndarray
    crease_nodes: np.ndarray
    panels: np.ndarray
    panel_tuck: np.ndarray
    flat_positions: np.ndarray
    top_vertex_particles: np.ndarray
    top_faces: np.ndarray
    summary: Dict[str, Any]

    def __init__(self, raw: Dict[str, Any], scene: Scene) -> None:
        for key, value in raw.items():
            setattr(self, key, value)
        self.summary = json.loads(raw["summary"])
        self.scene = scene

    @property
    def frames(self) -> int:
        """Number of recorded frames."""
        return int(self.time.shape[0])

    @property
    def final_dihedral_deg(self) -> np.ndarray:
        """(creases,) dihedrals at the end of the run, degrees."""
        return self.dihedral_deg[-1]

    @property
    def balance_error(self) -> float:
        """The run's energy balance error (see the README)."""
        return float(self.summary["energy"]["balance_error"])

    @property
    def stop_reason(self) -> str:
        """``"rest"``, ``"t_end"``, ``"interrupted"`` or ``"unstable"``."""
        return str(self.summary["solver"]["stop_reason"])

    def top_surface(self, frame: int = -1) -> np.ndarray:
        """(vertices, 3) the top-surface mesh's vertices (tuck axes) at ``frame``, m."""
        return self.positions[frame][self.top_vertex_particles].mean(axis=1)

    def curvature(self, frame: int = -1) -> Dict[str, Any]:
        """Curvature of the top surface at ``frame``: ``gaussian`` (1/m²) and ``mean`` (1/m)
        per vertex (NaN on the boundary), ``k1``, ``k2`` (1/m, quadric fit), ``radius`` (m),
        ``class`` (dome / saddle / cylinder / flat) and ``vertices``. Signs: a dome bulging
        up (normals up) is positive."""
        if len(self.top_faces) == 0:
            raise ValueError("this pattern has no top-surface mesh (it needs tucks with inner top triangles)")
        points = np.ascontiguousarray(self.top_surface(frame))
        out = dict(_core.mesh_curvature(points, np.ascontiguousarray(self.top_faces)))
        out["vertices"] = points
        return out

    def state_dict(self) -> Dict[str, Any]:
        """The final state as the CLI's ``--state`` JSON: positions and panels."""
        return {"positions": self.positions[-1].tolist(), "panels": self.panels.tolist()}

    def __repr__(self) -> str:
        s = self.summary["solver"]
        return f"Result({self.frames} frames, {s['steps']} steps, stop_reason={s['stop_reason']!r})"


def run(
    scene: SceneLike,
    *,
    progress: ProgressArg = None,
    frame_interval: Optional[float] = None,
) -> Result:
    """Runs a scene to rest or ``solver.t_end``, releasing the GIL while it runs.

    Args:
        scene: a :class:`Scene`, nested tables, or a scene TOML path.
        progress: ``None`` (a tqdm bar when in an interactive terminal), ``True``/``False``,
            or a callable ``f(t, t_end)`` called every 20 ms.
        frame_interval: simulated seconds between recorded frames (default: t_end/200, at
            least ``solver.sample_interval``); the last state is always a frame.

    Raises:
        SceneError: a bad scene value (names the field).
        UnstableError: the solver stopped the run as unstable (``err.result`` holds the run
            up to its last good sample).
        KeyboardInterrupt: Ctrl-C, within a fraction of a second; nothing is left half-written.
    """
    scene = as_scene(scene)
    bar, callback = make_bar(progress, total=float(scene.get("solver.t_end")), unit="s")
    try:
        raw = _core.run(scene.to_json(), frame_interval, callback)
    finally:
        if bar is not None:
            bar.close()
    result = Result(raw, scene)
    instability = result.summary["solver"].get("instability")
    if instability is not None:
        what = instability["what"]
        # As the core's message: a detector that names the fix is not given the generic one.
        remedy = "" if "; use " in what else f"; try solver.dt = {instability['suggested_dt']:.3e} s"
        raise UnstableError(
            f"unstable at step {instability['step']} (t = {instability['time']:.6e} s), "
            f"{instability['element']}: {what}{remedy}",
            step=instability["step"],
            time=instability["time"],
            element=instability["element"],
            suggested_dt=instability["suggested_dt"],
            result=result,
        )
    return result


Callback = Callable[[float, float], Any]
