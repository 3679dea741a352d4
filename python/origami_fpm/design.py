"""Inverse design: the crease program (the neutral angle of each tuck's Y creases) whose
unfolded rest shape fits a target surface, verified by a full unfolding from the folded state
(:func:`design`, :class:`Design`), and the map of what a pattern reaches (:func:`reach`,
:func:`dome_range`). The optimisation is the Rust core's (``crates/origami-fpm/src/design``:
L-BFGS with exact adjoint gradients); the guide is ``docs/guide/design.md``.

Targets are dicts like a design file's ``[target]`` table:

- ``{"kind": "sphere", "radius": 0.2}`` (m; > 0 a dome bulging towards +z, < 0 a bowl);
- ``{"kind": "cylinder", "radius": 0.2, "axis_deg": 0.0}``;
- ``{"kind": "saddle", "k1": 5.0, "k2": -5.0}`` (1/m);
- ``{"kind": "height_field", "file": "grid.csv"}``, or ``"x"``, ``"y"``, ``"z"`` inline, or
  ``"f"``: a function z = f(x, y) (m), sampled here on a grid over the pattern (see
  :func:`height_field_grid`);
- ``{"kind": "mesh", "file": "target.obj"}`` (OBJ read by the core; other formats, e.g. STL
  or PLY, through meshio: the ``meshio`` extra), or ``"vertices"`` ((n, 3), m) and
  ``"faces"`` ((m, 3), vertex indices from 0, counter-clockwise seen from the positive side).

Relative file paths are relative to the working directory. Height fields and meshes are in the
simulation's frame; spheres, cylinders and saddles in their own (through the origin, normal +z
there). Angles: the paper's unsigned dihedral in degrees (180 = flat).
"""

from __future__ import annotations

import os
import pathlib
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union, final

import numpy as np

from . import _core
from ._extras import needs_extra
from ._progress import DesignProgressArg, make_design_bars
from .errors import DesignError
from .runner import Result
from .scene import Scene, SceneLike, _plain, as_scene
from .types import DesignOutput, DesignReport, Evaluation, FloatArray, IntArray, Programmed, ReachPoint, Tying

PathLike = Union[str, "os.PathLike[str]"]

#: Grid points per top-triangle side (``pattern.side``) of a height field given as a function.
POINTS_PER_SIDE = 4
#: The margin of that grid beyond the flat pattern's extent, in top-triangle sides.
MARGIN_SIDES = 1.0


@final
class Design:
    """The outcome of :func:`design`.

    Attributes:
        report: the design's report (:class:`~origami_fpm.types.DesignReport`, the record
            ``origami-fpm design --report`` writes): ``fit``, ``verification``, ``curvature``,
            ``neutral_angles_deg``, ``program``, ``iterations``, ``wall_time_s``,
            ``reachable``, ``limits``, ``history`` ...
        scene: the designed scene (the base scene plus one ``[[crease_group]]`` per
            variable), which :func:`origami_fpm.run` runs as it is.
        result: the verifying unfolding from the folded state, with its frames (so
            ``origami_fpm.view(design.result)`` shows it); ``None`` with ``verify=False``.
        target: the target as the core was given it (a function's height field as its sampled
            grid ``x``, ``y``, ``z``; a meshio mesh as ``vertices`` and ``faces``).
        residuals: (tucks,) signed distance of each aligned axis point of the achieved shape
            to the target, m (positive on the target's positive side).
        vertex_tuck: (tucks,) the tuck of each axis point (the rows of the point arrays).
        top_faces: (faces, 3) the top mesh over the axis points.
    """

    def __init__(self, raw: DesignOutput, target: Dict[str, Any]) -> None:
        self.report: DesignReport = raw["report"]
        self.scene = Scene(raw["scene"])
        self._scene_toml = raw["scene_toml"]
        self._achieved: FloatArray = raw["achieved_points"]
        self._target: FloatArray = raw["target_points"]
        self.residuals: FloatArray = raw["residuals"]
        self.vertex_tuck: IntArray = raw["vertex_tuck"]
        self.top_faces: IntArray = raw["top_faces"]
        self.target = target
        run = raw["result"]
        self.result: Optional[Result] = Result(run, self.scene) if run is not None else None

    @property
    def angles_deg(self) -> FloatArray:
        """(tucks,) the designed neutral angle of each tuck's Y creases, degrees (by tuck id)."""
        return np.asarray(self.report["neutral_angles_deg"], dtype=np.float64)

    @property
    def program(self) -> List[Programmed]:
        """Per variable: its tucks, its neutral angle (degrees) and the bound it ends at."""
        return self.report["program"]

    @property
    def history(self) -> List[Evaluation]:
        """Every evaluation (forward solve) of the optimisation, in order, over all rounds."""
        return self.report["history"]

    @property
    def rms_relative(self) -> float:
        """The design's error over the pattern radius: the verified one where verified, else
        that of the continuation's rest shape."""
        v = self.report["verification"]
        return v["rms_relative"] if v is not None else self.report["fit"]["rms_relative"]

    def scene_toml(self) -> str:
        """The designed scene as a TOML scene file (a header naming the target and the fit),
        as ``origami-fpm design --out`` writes it."""
        return self._scene_toml

    def write_scene(self, path: PathLike) -> None:
        """Writes :meth:`scene_toml` to ``path`` (through a temporary name and a rename, so a
        failed write leaves no partial file)."""
        target = pathlib.Path(path)
        tmp = target.with_name(f".{target.name}.tmp")
        tmp.write_text(self._scene_toml, encoding="utf-8")
        os.replace(tmp, target)

    def achieved_points(self) -> FloatArray:
        """(tucks, 3) the achieved shape's axis points after the best rigid alignment onto the
        target, m, in the target's frame (the verified shape's where verified)."""
        return self._achieved

    def target_points(self) -> FloatArray:
        """(tucks, 3) the closest target point to each of :meth:`achieved_points`, m."""
        return self._target

    def __repr__(self) -> str:
        r = self.report
        return (
            f"Design({r['target']}, {r['variable_count']} variables, RMS {100 * self.rms_relative:.3f}% "
            f"of the pattern radius, reachable={r['reachable']})"
        )


def height_field_grid(scene: SceneLike, f: Callable[..., Any]) -> Dict[str, Any]:
    """The height field target of a function z = f(x, y) (m): sampled on a rectilinear grid
    over the flat pattern's extent plus one top-triangle side (``pattern.side``) on every
    side, :data:`POINTS_PER_SIDE` points per side. ``f`` is called once with (ny, nx) arrays
    (NumPy broadcasting), or point by point if it does not take arrays.

    Returns ``{"kind": "height_field", "x": [...], "y": [...], "z": [[...], ...]}`` with
    ``z[j][i] = f(x[i], y[j])``.

    Raises:
        DesignError: ``f`` gives a non-finite or non-numeric value (``field = "target.f"``).
    """
    tables = as_scene(scene).tables
    side = float(tables["pattern"]["side"])
    flat = _core.flat_pattern(tables)
    step = side / POINTS_PER_SIDE
    lo = flat[:, :2].min(axis=0) - MARGIN_SIDES * side
    hi = flat[:, :2].max(axis=0) + MARGIN_SIDES * side
    axes = [lo[k] + step * np.arange(int(np.ceil((hi[k] - lo[k]) / step)) + 1) for k in (0, 1)]
    x, y = axes
    gx, gy = np.meshgrid(x, y)
    z: Optional[FloatArray] = None
    try:
        values = np.asarray(f(gx, gy), dtype=np.float64)
        if values.shape == gx.shape:
            z = values
    except (TypeError, ValueError):
        z = None
    if z is None:
        try:
            z = np.array([[float(f(float(a), float(b))) for a in x] for b in y], dtype=np.float64)
        except (TypeError, ValueError) as err:
            raise DesignError(f"design field `target.f`: f(x, y) must give a height, m: {err}", field="target.f") from err
    bad = np.argwhere(~np.isfinite(z))
    if len(bad):
        j, i = bad[0]
        raise DesignError(
            f"design field `target.f`: f({x[i]:.6g}, {y[j]:.6g}) = {z[j, i]}: heights must be finite (m)",
            field="target.f",
        )
    return {"kind": "height_field", "x": x.tolist(), "y": y.tolist(), "z": z.tolist()}


def _mesh_file(path: PathLike) -> Dict[str, Any]:
    """A mesh target of a file meshio reads (triangles, and quads split in two)."""
    with needs_extra("meshio", "a target mesh other than OBJ"):
        import meshio

    try:
        mesh = meshio.read(os.fspath(path))
    except FileNotFoundError:
        raise
    except Exception as err:  # meshio raises its own errors for files it cannot read
        raise DesignError(f"design field `target.file` = {os.fspath(path)!r}: meshio cannot read it: {err}", field="target.file") from err
    faces: List[Sequence[int]] = []
    for block in mesh.cells:
        data = np.asarray(block.data, dtype=np.int64)
        if block.type == "triangle":
            faces.extend(data.tolist())
        elif block.type == "quad":
            faces.extend(data[:, [0, 1, 2]].tolist())
            faces.extend(data[:, [0, 2, 3]].tolist())
    if not faces:
        kinds = sorted({b.type for b in mesh.cells})
        raise DesignError(
            f"design field `target.file` = {os.fspath(path)!r}: no triangles or quads in it (cells: {kinds})",
            field="target.file",
        )
    return {
        "kind": "mesh",
        "vertices": np.ascontiguousarray(mesh.points[:, :3], dtype=np.float64),
        "faces": np.ascontiguousarray(faces, dtype=np.int64),
        "name": os.fspath(path),
    }


def _target(scene: Scene, target: Mapping[str, Any]) -> Dict[str, Any]:
    """The target dict the core takes: a function sampled, a non-OBJ mesh read by meshio,
    arrays made contiguous, paths as strings."""
    if not isinstance(target, Mapping):
        raise DesignError("design field `target`: must be a dict with a `kind` key", field="target")
    t = dict(target)
    kind = t.get("kind")
    if kind == "height_field" and "f" in t:
        f = t.pop("f")
        if t.keys() - {"kind"}:
            raise DesignError("design field `target.f`: give `f` alone, not with `file` or `x`, `y`, `z`", field="target.f")
        if not callable(f):
            raise DesignError("design field `target.f`: must be a function z = f(x, y), m", field="target.f")
        return height_field_grid(scene, f)
    if kind == "mesh" and ("vertices" in t or "faces" in t):
        for key, dtype in (("vertices", np.float64), ("faces", np.int64)):
            if key in t:
                t[key] = np.ascontiguousarray(t[key], dtype=dtype)
        return t
    if "file" in t and isinstance(t["file"], (str, os.PathLike)):
        t["file"] = os.fspath(t["file"])
        if kind == "mesh" and pathlib.Path(t["file"]).suffix.lower() != ".obj":
            if t.keys() - {"kind", "file"}:
                raise DesignError("design field `target`: a mesh file takes `file` alone", field="target")
            return _mesh_file(t["file"])
    return {k: _plain(v) for k, v in t.items()}


def design(
    scene: SceneLike,
    target: Mapping[str, Any],
    *,
    variables: Tying = "symmetric",
    bounds_deg: Tuple[float, float] = (90.0, 170.0),
    start_deg: float = 120.0,
    smoothness: float = 0.0,
    max_iterations: int = 40,
    tolerance: float = 0.01,
    verify: bool = True,
    progress: DesignProgressArg = None,
    frame_interval: Optional[float] = None,
) -> Design:
    """Designs the crease program of ``scene``'s tucks whose unfolded rest shape fits
    ``target``, as ``origami-fpm design`` does, releasing the GIL while it works.

    The optimisation (L-BFGS, exact gradients from the adjoint of the rest state) starts from
    the uniform program ``start_deg``; each evaluation is a forward rest solve (implicit,
    contact off). The design is then verified by a full unfolding from the folded state with
    the base scene's own solver; where that reaches another equilibrium, the optimisation goes
    on from it (up to three rounds) and the best verified round is kept.

    Args:
        scene: the base scene: a :class:`~origami_fpm.Scene`, nested tables, or a scene TOML
            path.
        target: the target surface, a dict (see the module's doc).
        variables: which tucks share an angle: ``"tuck"`` (one each), ``"ring"``, or
            ``"symmetric"`` (the orbits of the pattern's D3 symmetry).
        bounds_deg: (lower, upper) bounds of every programmed angle, degrees.
        start_deg: the uniform program the optimisation starts from, degrees.
        smoothness: weight of the mean squared difference of neighbouring tucks' angles (rad²)
            added to the squared relative RMS.
        max_iterations: most L-BFGS iterations per round.
        tolerance: the target counts as reached (``report["reachable"]``) when the verified
            RMS is at most this fraction of the pattern radius.
        verify: whether to verify the design by a full unfolding from the folded state.
        progress: ``None`` (tqdm bars in an interactive terminal: forward solves with the
            current RMS, then the verifying unfolding), ``True``/``False``, or a callable
            ``f(stage, done, total)``: ``("solve", n, rms_relative)`` after each forward
            solve, ``("verify", t, t_end)`` every 20 ms of the unfolding.
        frame_interval: simulated seconds between the verification run's frames (default:
            t_end/200, at least ``solver.sample_interval``).

    Raises:
        DesignError: a bad option or target (``field`` names the key as a design file does,
            e.g. ``"design.bounds_deg"``, ``"target.radius"``), or a design that cannot be
            carried out.
        SceneError: a bad base scene value.
        UnstableError: the verifying unfolding was stopped as unstable.
        KeyboardInterrupt: Ctrl-C, within a fraction of a second of the next forward solve or
            verification sample.
        MissingExtraError: a non-OBJ mesh file without meshio, or ``progress=True`` without
            tqdm.
        OSError: a target file cannot be read.
    """
    base = as_scene(scene)
    settings = {
        "variables": variables,
        "bounds_deg": _plain(bounds_deg),
        "start_deg": _plain(start_deg),
        "smoothness": _plain(smoothness),
        "max_iterations": _plain(max_iterations),
        "tolerance": _plain(tolerance),
        "verify": _plain(verify),
    }
    _check_types(settings)
    given = _target(base, target)
    bars, callback = make_design_bars(progress, t_end=float(base.tables["solver"]["t_end"]))
    try:
        raw = _core.design(base.tables, given, settings, callback, frame_interval)
    finally:
        if bars is not None:
            bars.close()
    return Design(raw, given)


def _check_types(settings: Mapping[str, Any]) -> None:
    """Refuses what the core's reading would take by Python's truthiness or integer nature: a
    non-boolean ``verify``, a boolean or fractional ``max_iterations``, a boolean number."""

    def refuse(key: str, must: str) -> None:
        raise DesignError(f"design field `design.{key}` = {settings[key]!r}: must be {must}", field=f"design.{key}")

    def number(v: Any) -> bool:
        return isinstance(v, (int, float)) and not isinstance(v, bool)

    if not isinstance(settings["verify"], bool):
        refuse("verify", "True or False")
    if not (isinstance(settings["max_iterations"], int) and not isinstance(settings["max_iterations"], bool)):
        refuse("max_iterations", "a whole number >= 1")
    for key in ("start_deg", "smoothness", "tolerance"):
        if not number(settings[key]):
            refuse(key, "a number")
    bounds = settings["bounds_deg"]
    if not (isinstance(bounds, list) and len(bounds) == 2 and all(number(b) for b in bounds)):
        refuse("bounds_deg", "(lower, upper) in degrees, 0 < lower < upper < 180")
    if not isinstance(settings["variables"], str):
        refuse("variables", 'one of "uniform", "tuck", "ring", "symmetric"')


def reach(scene: SceneLike, angles_deg: Sequence[float] = (80.0, 100.0, 120.0, 140.0, 160.0)) -> List[ReachPoint]:
    """What ``scene``'s pattern can reach (``origami-fpm reach``): the rest shapes of every
    uniform program at ``angles_deg`` (degrees) and of every program graded linearly by ring
    from one of them (centre) to another (outer ring), each with the principal curvatures of
    its axis points (1/m), their class and its stability, solved by continuation. Programs
    whose rest could not be solved are left out. A target whose curvature lies outside these
    is out of reach (see :func:`dome_range`). The GIL is released while it works.

    Raises:
        DesignError: an angle outside (0, 180) degrees, or none given (``field =
            "angles_deg"``).
        SceneError: a bad scene value.
    """
    return _core.reach(as_scene(scene).tables, [float(a) for a in angles_deg])


def dome_range(points: Sequence[ReachPoint]) -> Optional[Tuple[float, float]]:
    """The range (lowest, highest) of the mean curvature (k1 + k2)/2 over the domes of a
    :func:`reach` map, 1/m (a sphere of radius 1/k fits a dome of mean curvature k); ``None``
    when it has no dome."""
    k = [0.5 * (p["k1"] + p["k2"]) for p in points if p["class"] == "dome"]
    return (min(k), max(k)) if k else None
