"""An interactive 3D view of a run, as one self-contained HTML file.

>>> v = of.view(result)          # a Result of of.run, or a McapResult of of.load_mcap
>>> v.write_html("run.html")     # opens in any browser, with no network and no server
>>> v                            # in Jupyter: the view inline

The page plays the panel mesh over the run's frames (play, pause, scrub, speed), coloured by
panel kind, by tuck, by the dihedral of the Y creases a panel borders or by the Gaussian
curvature of the top surface; orbit, zoom and pan with the mouse; the energy history beside
it with a cursor at the frame's time (a click on it jumps there); the scene's key parameters
in a caption. The page draws with WebGL and a 2D canvas through its own few hundred lines of
JavaScript (``_view_page.py``), so it needs no package beyond NumPy and opens in about a
second. The frames are stored as float32 (positions bit-exact to float32), each frame's bits
XORed with the frame before, byte-shuffled and deflated, at most :data:`MAX_FRAMES` of them
(evenly spaced in time, first and last always kept).
"""

from __future__ import annotations

import base64
import html
import json
import os
import zlib
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core
from ._view_page import PAGE
from .mcap_io import McapResult
from .runner import Result
from .scene import Scene
from .types import FloatArray, IntArray

PathLike = Union[str, "os.PathLike[str]"]

#: Most frames a page holds by default: enough for smooth playback, few enough that an 8-loop
#: run to rest stays well under 10 MB.
MAX_FRAMES = 300
#: Most energy samples the history plot holds (evenly spaced, the last kept).
MAX_ENERGY_POINTS = 2000
#: The colourings, in the order the page's menu lists them.
COLOUR_MODES = ("kind", "tuck", "y_dihedral", "gaussian")
#: Wall seconds the whole run takes to play at speed 1x.
PLAY_SECONDS = 12.0
# matplotlib's tab20, the tuck colours of plot.shape(color_by="tuck").
_TAB20 = (
    "#1f77b4 #aec7e8 #ff7f0e #ffbb78 #2ca02c #98df8a #d62728 #ff9896 #9467bd #c5b0d5 "
    "#8c564b #c49c94 #e377c2 #f7b6d2 #7f7f7f #c7c7c7 #bcbd22 #dbdb8d #17becf #9edae5"
).split()
_MODE_LABELS = {
    "kind": "panel kind",
    "tuck": "tuck",
    "y_dihedral": "Y-crease dihedral",
    "gaussian": "Gaussian curvature",
}

Run = Union[Result, McapResult]


def frame_indices(time: FloatArray, max_frames: int = MAX_FRAMES) -> IntArray:
    """The frames a page keeps of frames at ``time`` (frames,) s: all of them if there are at
    most ``max_frames``, else the frame nearest to each of ``max_frames`` times evenly spaced
    from the first to the last (first and last always kept; increasing, no repeats)."""
    if max_frames < 2:
        raise ValueError(f"max_frames must be at least 2 (the first and the last frame), not {max_frames}")
    n = int(len(time))
    if n <= max_frames:
        return np.arange(n, dtype=np.int64)
    targets = np.linspace(float(time[0]), float(time[-1]), max_frames)
    right = np.clip(np.searchsorted(time, targets), 1, n - 1)
    nearer_left = (targets - time[right - 1]) <= (time[right] - targets)
    picked = np.where(nearer_left, right - 1, right)
    picked[0], picked[-1] = 0, n - 1
    out: IntArray = np.unique(picked).astype(np.int64)
    return out


def encode_f32(values: "np.ndarray[Any, Any]", *, xor_rows: bool = True) -> Dict[str, Any]:
    """``values`` as the page's float32 blob: ``{"shape", "b64", "xor", "shuffle", "deflate"}``.

    The values are rounded to float32 (little-endian); with ``xor_rows``, each row along the
    first axis is stored as the XOR of its bit patterns with the row before (frames that differ
    little share most bits, which then deflate to almost nothing); the bytes are split into
    four planes (all first bytes, then all second bytes, ...) and deflated (zlib, level 9)."""
    a = np.ascontiguousarray(values, dtype="<f4")
    bits = a.view("<u4").copy()
    if xor_rows and a.ndim > 1 and a.shape[0] > 1:
        bits[1:] ^= a.view("<u4")[:-1]
    planes = bits.reshape(-1).view(np.uint8).reshape(-1, 4).T.copy()
    packed = zlib.compress(planes.tobytes(), 9)
    return {
        "shape": list(a.shape),
        "b64": base64.b64encode(packed).decode("ascii"),
        "xor": bool(xor_rows and a.ndim > 1 and a.shape[0] > 1),
        "shuffle": True,
        "deflate": True,
    }


def decode_f32(blob: Dict[str, Any]) -> "np.ndarray[Any, np.dtype[np.float32]]":
    """The float32 array of a blob :func:`encode_f32` wrote (what the page's JavaScript
    decodes, in NumPy)."""
    raw = base64.b64decode(blob["b64"])
    if blob["deflate"]:
        raw = zlib.decompress(raw)
    u8 = np.frombuffer(raw, dtype=np.uint8)
    if blob["shuffle"]:
        u8 = u8.reshape(4, -1).T.copy()
    shape = tuple(blob["shape"])
    bits = np.frombuffer(u8.tobytes(), dtype="<u4").reshape(shape).copy()
    if blob["xor"]:
        for r in range(1, shape[0]):
            bits[r] ^= bits[r - 1]
    out: "np.ndarray[Any, np.dtype[np.float32]]" = bits.view("<f4")
    return out


def _edge(a: int, b: int) -> Tuple[int, int]:
    return (a, b) if a < b else (b, a)


def _crease_table(run: Run) -> Tuple[List[str], List[int], List[List[int]]]:
    """(kind, tuck or -1, nodes i, j, k, l) of every crease."""
    if isinstance(run, Result):
        return list(run.crease_kind), [int(t) for t in run.crease_tuck], run.crease_nodes.tolist()
    kinds = [str(c["kind"]) for c in run.creases]
    tucks = [-1 if c["tuck"] is None else int(c["tuck"]) for c in run.creases]
    return kinds, tucks, [list(c["nodes"]) for c in run.creases]


def panel_tucks(panels: IntArray, kinds: Sequence[str], tucks: Sequence[int], nodes: Sequence[Sequence[int]]) -> IntArray:
    """(panels,) the tuck of each panel with a Y crease along one of its edges, -1 for the
    others: the core's ``panel_tuck``, from the crease table (kinds, tucks, nodes i, j, k, l
    with hinge j-k)."""
    y_edge = {_edge(n[1], n[2]): t for k, t, n in zip(kinds, tucks, nodes) if k == "y" and t >= 0}
    out = np.full(len(panels), -1, dtype=np.int64)
    for p, (a, b, c) in enumerate(panels.tolist()):
        for e in (_edge(a, b), _edge(b, c), _edge(c, a)):
            if e in y_edge:
                out[p] = y_edge[e]
                break
    return out


def top_mesh(
    panels: IntArray, kinds: Sequence[str], tucks: Sequence[int], nodes: Sequence[Sequence[int]]
) -> Tuple[List[List[int]], IntArray, IntArray, List[int]]:
    """The top-surface mesh of a Resch crease table, as the core builds it
    (``analysis::curvature::TopMesh``): ``(vertex_particles, faces, face_panel, vertex_tuck)``,
    one vertex per tuck (its Y creases' wing tips, sorted, averaged), one face (3 vertices) per
    panel whose three edges are tuck edges of three different tucks, and that panel. The faces'
    winding is the panel's (the Gaussian curvature does not depend on it)."""
    tips: Dict[int, List[int]] = {}
    for k, t, n in zip(kinds, tucks, nodes):
        if k == "y" and t >= 0:
            tip = tips.setdefault(t, [])
            for p in (n[0], n[3]):
                if p not in tip:
                    tip.append(p)
    vertex_tuck = sorted(tips)
    vertex_of = {t: v for v, t in enumerate(vertex_tuck)}
    edge_tuck = {_edge(n[1], n[2]): t for k, t, n in zip(kinds, tucks, nodes) if k == "tuck_edge" and t >= 0}
    faces: List[List[int]] = []
    face_panel: List[int] = []
    for p, (a, b, c) in enumerate(panels.tolist()):
        ts = [edge_tuck.get(e) for e in (_edge(a, b), _edge(b, c), _edge(c, a))]
        vs = [vertex_of.get(t) if t is not None else None for t in ts]
        if any(v is None for v in vs):
            continue
        v = [int(x) for x in vs if x is not None]
        if len(set(v)) < 3:
            continue
        faces.append(v)
        face_panel.append(p)
    return (
        [sorted(tips[t]) for t in vertex_tuck],
        np.array(faces, dtype=np.int64).reshape(-1, 3),
        np.array(face_panel, dtype=np.int64),
        vertex_tuck,
    )


def _csr(lists: Sequence[Sequence[int]]) -> Tuple[List[int], List[int]]:
    """Lists of indices as (offsets, index): list i is index[offsets[i]:offsets[i + 1]]."""
    offsets = [0]
    index: List[int] = []
    for item in lists:
        index.extend(int(i) for i in item)
        offsets.append(len(index))
    return offsets, index


def _y_field(run: Run, keep: IntArray, panels: IntArray, kinds: Sequence[str], nodes: Sequence[Sequence[int]]) -> Optional[Dict[str, Any]]:
    """Each panel coloured by the mean dihedral (degrees) of the Y creases along its edges."""
    ys = [c for c, k in enumerate(kinds) if k == "y"]
    if not ys or run.dihedral_deg.shape[0] != run.frames:
        return None
    column = {_edge(nodes[c][1], nodes[c][2]): s for s, c in enumerate(ys)}
    per_panel = [
        [column[e] for e in (_edge(a, b), _edge(b, c), _edge(c, a)) if e in column] for a, b, c in panels.tolist()
    ]
    # (frames, Y creases) dihedrals, degrees.
    values = run.dihedral_deg[keep][:, ys]
    offsets, index = _csr(per_panel)
    finite = values[np.isfinite(values)]
    lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 180.0)
    return {
        "values": encode_f32(values),
        "sources": len(ys),
        "offsets": offsets,
        "index": index,
        "range": [lo, hi],
        "scale": "viridis",
        "label": "dihedral of the panel's Y creases [deg] (180 = flat)",
        "none": "no Y crease",
    }


def _gaussian_field(
    run: Run, keep: IntArray, panels: IntArray, panel_tuck: IntArray, kinds: Sequence[str], tucks: Sequence[int], nodes: Sequence[Sequence[int]]
) -> Optional[Dict[str, Any]]:
    """Each tuck panel coloured by the Gaussian curvature (1/m²) of its tuck's vertex of the top
    surface, each top triangle by the mean over its face's vertices; the boundary's vertices
    have none."""
    vertex_particles, faces, face_panel, vertex_tuck = top_mesh(panels, kinds, tucks, nodes)
    if len(faces) == 0:
        return None
    # Each vertex is the mean of its particles: sums over runs of `flat` starting at `starts`.
    flat = np.concatenate([np.asarray(ps, dtype=np.int64) for ps in vertex_particles])
    counts = np.array([len(ps) for ps in vertex_particles], dtype=np.float64)
    starts = np.concatenate([[0], np.cumsum(counts[:-1])]).astype(np.int64)
    vertex_of = {t: v for v, t in enumerate(vertex_tuck)}
    per_panel: List[List[int]] = [[vertex_of[int(t)]] if int(t) in vertex_of else [] for t in panel_tuck]
    for face, p in zip(faces.tolist(), face_panel.tolist()):
        per_panel[p] = face
    # (frames, vertices) Gaussian curvature, 1/m².
    values = np.empty((len(keep), len(vertex_particles)))
    for row, f in enumerate(keep.tolist()):
        points = np.ascontiguousarray(np.add.reduceat(run.positions[f][flat], starts, axis=0) / counts[:, None])
        values[row] = _core.mesh_curvature(points, np.ascontiguousarray(faces))["gaussian"]
    offsets, index = _csr(per_panel)
    finite = np.abs(values[np.isfinite(values)])
    # The 99th percentile: one spike at a folded vertex would wash out the rest.
    top = float(np.percentile(finite, 99)) if finite.size else 1.0
    top = top if top > 0 else 1.0
    return {
        "values": encode_f32(values),
        "sources": len(vertex_particles),
        "offsets": offsets,
        "index": index,
        "range": [-top, top],
        "scale": "diverging",
        "label": "Gaussian curvature of the top surface [1/m²] (red: dome, blue: saddle)",
        "none": "boundary (no curvature)",
    }


def _energy(run: Run) -> Dict[str, Any]:
    """The energy history (J) the page plots, at most MAX_ENERGY_POINTS samples: time (samples,)
    s and the series, each (samples,) J; contact work, ramp work and numerical dissipation only
    where the run has them."""
    e = run.energy
    n = len(e["time"])
    pick = np.unique(np.linspace(0, n - 1, min(n, MAX_ENERGY_POINTS)).round().astype(np.int64)) if n else np.arange(0)

    def col(v: FloatArray) -> List[float]:
        return [float(f"{x:.6g}") for x in v[pick]]

    series = [
        {"name": "released W_rel", "values": col(e["released"]), "width": 2.5},
        {"name": "remaining", "values": col(e["remaining"])},
        {"name": "kinetic", "values": col(e["kinetic"])},
        {"name": "damping work", "values": col(e["damping"])},
        {"name": "strain gained", "values": col(e["strain"] - (e["strain"][0] if n else 0.0))},
    ]
    if n and np.any(e["contact"] != 0):
        series.append({"name": "contact work", "values": col(e["contact"])})
    if n and np.any(e["actuation"] != 0):
        series.append({"name": "ramp work W_act", "values": col(e["actuation"])})
    # The implicit method's numerical dissipation, a term of the balance like damping work (0
    # for the explicit method, so not drawn there).
    if n and np.any(e["numerical"] != 0):
        series.append({"name": "numerical dissipation", "values": col(e["numerical"])})
    return {"time": col(e["time"]), "series": series}


def _g(x: float) -> str:
    return f"{x:.4g}"


def caption(run: Run, scene: Optional[Scene], frames_kept: int) -> List[str]:
    """The caption's lines: the scene's key parameters (when the scene is known; among them
    ``solver.method`` and, for the implicit method, the ``solver.dt_max`` its step adapts up
    to) and the run's outcome (for an implicit run, with its numerical dissipation)."""
    lines: List[str] = []
    if scene is not None:
        t = scene.tables
        pat, mat, cr, sol = t["pattern"], t["material"], t["creases"], t["solver"]
        if pat["kind"] == "resch":
            what = f"triangular Resch pattern, {pat['loops']} loops, top triangles {_g(pat['side'] * 1e3)} mm"
        elif pat["kind"] == "simple_fold":
            what = "simple fold"
        else:
            what = f"FOLD pattern {pat['path']}"
        groups = len(t["crease_group"])
        lines.append(
            f"{what}; Y creases' neutral angle {cr['neutral_angle_deg']:.6g}°"
            + (f" ({groups} crease group{'s' if groups != 1 else ''})" if groups else "")
        )
        dt = sol["dt"]
        ms = sol["mass_scaling"]
        method = sol["method"]
        if isinstance(run, Result):
            solved = run.summary["solver"]
            dt, ms, method = solved["dt"], solved["mass_scaling"], solved["method"]
        masses = "masses auto" if ms == "auto" else f"masses ×{float(ms):g}"
        step = "Δt auto" if dt == "auto" else f"Δt {_g(float(dt) * 1e3)} ms"
        if method == "implicit":
            # The implicit method's step starts at Δt and adapts, growing up to solver.dt_max.
            step += f" adapting up to dt_max {_g(float(sol['dt_max']))} s"
        lines.append(
            f"E {_g(mat['youngs_modulus'] / 1e9)} GPa, thickness {_g(mat['thickness'] * 1e3)} mm, "
            f"crease stiffness {_g(mat['crease_stiffness'])} N·m/m/rad; damping {_g(sol['damping'])} 1/s, "
            f"{masses}, {method} method, {step}, contact {t['contact']['mode']}, bars {sol['bars']}"
        )
    total = run.frames
    shown = f"{frames_kept} of {total} frames" if frames_kept < total else f"{total} frames"
    if isinstance(run, Result):
        s = run.summary
        outcome = (
            f"stop: {s['solver']['stop_reason']} at {_g(s['solver']['sim_time'])} s after {s['solver']['steps']} steps; "
            f"energy balance error {s['energy']['balance_error']:.2g}"
        )
        if s["energy"]["numerical"] != 0:
            outcome += f" (numerical dissipation {s['energy']['numerical']:.3g} J of {s['energy']['released']:.3g} J released)"
        if s["curvature"] is not None:
            outcome += f"; final surface: {s['curvature']['class']}"
        lines.append(f"{outcome}; {shown}")
    else:
        particles = int(run.positions.shape[1]) if run.positions.ndim == 3 else 0
        lines.append(
            f"MCAP log: {particles} particles, {len(run.panels)} panels, {len(run.creases)} creases; "
            f"{_g(float(run.time[-1]) if total else 0.0)} s simulated; {shown}"
        )
    return lines


def _title(run: Run, scene: Optional[Scene]) -> str:
    if scene is not None and scene.tables["pattern"]["kind"] == "resch":
        return f"{scene.tables['pattern']['loops']}-loop Resch pattern, unfolding"
    return "origami-fpm run"


class View:
    """A run's interactive view: the page's HTML (``html``), written by :meth:`write_html`
    and shown inline by Jupyter (``_repr_html_``: the page in an iframe).

    Attributes:
        html: the whole page, one self-contained HTML document.
        frames: (frames kept,) int64 indices into the run's frames (``run.time``,
            ``run.positions``) of the frames the page holds, increasing, the first and the
            last always among them (:func:`frame_indices`; no unit: indices, not times).
        color_by: the colouring the page opens with (the page's menu switches it).
        modes: the colourings this run offers (``"y_dihedral"`` needs Y creases,
            ``"gaussian"`` a top surface).
    """

    def __init__(self, html_text: str, frames: IntArray, color_by: str, modes: List[str]) -> None:
        self.html = html_text
        self.frames = frames
        self.color_by = color_by
        self.modes = modes

    def write_html(self, path: PathLike) -> None:
        """Writes the page to ``path`` (UTF-8), through a temporary name and a rename."""
        tmp = f"{os.fspath(path)}.tmp"
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(self.html)
        os.replace(tmp, path)

    @property
    def size_bytes(self) -> int:
        """The page's size in bytes (UTF-8)."""
        return len(self.html.encode("utf-8"))

    def _repr_html_(self) -> str:
        return (
            f'<iframe srcdoc="{html.escape(self.html, quote=True)}" style="width:100%;height:760px;border:0" '
            'title="origami-fpm view"></iframe>'
        )

    def __repr__(self) -> str:
        return f"View({len(self.frames)} frames, color_by={self.color_by!r}, {self.size_bytes / 1e6:.1f} MB)"


def view(
    run: Run,
    *,
    color_by: str = "kind",
    max_frames: int = MAX_FRAMES,
    scene: Optional[Scene] = None,
    title: Optional[str] = None,
    reference: Optional[FloatArray] = None,
    reference_label: str = "target",
) -> View:
    """The interactive 3D view of a run (:class:`View`: ``.write_html(path)``, inline in Jupyter).

    Args:
        run: a :class:`~origami_fpm.Result` (``of.run``) or a :class:`~origami_fpm.McapResult`
            (``of.load_mcap``).
        color_by: the colouring the page opens with: ``"kind"`` (top triangles / tuck panels),
            ``"tuck"``, ``"y_dihedral"`` (the dihedral of a panel's Y creases, degrees) or
            ``"gaussian"`` (Gaussian curvature of the top surface, 1/m²).
        max_frames: most frames the page keeps (evenly spaced in time; at least 2).
        scene: the scene, for the caption (a Result knows its own; an MCAP log does not).
        title: the page's title (default: the pattern's).
        reference: (particles, 3) positions, m, of a shape to draw translucent behind the run
            (e.g. a design's target against the achieved shape).
        reference_label: the reference's name in the legend.

    Raises:
        ValueError: an unknown ``color_by``, one this run cannot offer, ``max_frames`` < 2,
            a run with no frames, or a ``reference`` of the wrong shape.
    """
    if color_by not in COLOUR_MODES:
        raise ValueError(f"color_by must be one of {', '.join(map(repr, COLOUR_MODES))}, not {color_by!r}")
    if run.frames == 0:
        raise ValueError("the run has no frames to show (a Result or MCAP log with at least one frame is needed)")
    keep = frame_indices(run.time, max_frames)
    if scene is None and isinstance(run, Result):
        scene = run.scene
    panels = np.asarray(run.panels, dtype=np.int64)
    kinds, tucks, nodes = _crease_table(run)
    ptuck = run.panel_tuck if isinstance(run, Result) else panel_tucks(panels, kinds, tucks, nodes)
    positions = run.positions[keep]
    n = positions.shape[1]
    fields: Dict[str, Dict[str, Any]] = {}
    y = _y_field(run, keep, panels, kinds, nodes)
    if y is not None:
        fields["y_dihedral"] = y
    g = _gaussian_field(run, keep, panels, ptuck, kinds, tucks, nodes)
    if g is not None:
        fields["gaussian"] = g
    modes = ["kind", "tuck"] + [m for m in COLOUR_MODES[2:] if m in fields]
    if color_by not in modes:
        raise ValueError(
            f"color_by={color_by!r} needs {'Y creases' if color_by == 'y_dihedral' else 'a top surface (top triangles with a tuck on each side)'}, "
            f"which this pattern has not; it offers {', '.join(map(repr, modes))}"
        )
    # The page's data: time (frames,) s; positions (frames, 3, particles) m, a float32 blob;
    # panels (panels, 3) particle indices; panel_tuck (panels,) -1 for top triangles; fields:
    # per colouring, values (frames, sources) as a float32 blob and the panels' sources as
    # offsets (panels + 1,) into index; bounds (2, 3) lower and upper corner, mm; energy: time
    # (samples,) s and its series, J.
    data: Dict[str, Any] = {
        "time": [float(t) for t in run.time[keep]],
        "particles": int(n),
        "positions": encode_f32(positions.transpose(0, 2, 1)),
        "panels": panels.tolist(),
        "panel_tuck": [int(t) for t in ptuck],
        "tuck_palette": _TAB20,
        "fields": fields,
        "color_by": color_by,
        "bounds": [(positions.min(axis=(0, 1)) * 1e3).tolist(), (positions.max(axis=(0, 1)) * 1e3).tolist()],
        "energy": _energy(run),
        "play_seconds": PLAY_SECONDS,
        "reference": None,
    }
    if reference is not None:
        ref = np.asarray(reference, dtype=np.float64)
        if ref.shape != (n, 3):
            raise ValueError(f"reference must be ({n}, 3) positions in m, one per particle, not of shape {ref.shape}")
        data["reference"] = {"positions": encode_f32(ref.T, xor_rows=False), "label": reference_label}
        lo, hi = np.minimum(data["bounds"][0], ref.min(axis=0) * 1e3), np.maximum(data["bounds"][1], ref.max(axis=0) * 1e3)
        data["bounds"] = [lo.tolist(), hi.tolist()]
    page_title = title if title is not None else _title(run, scene)
    options = "".join(
        f'<option value="{m}"{" selected" if m == color_by else ""}>{_MODE_LABELS[m]}</option>' for m in modes
    )
    text = (
        PAGE.replace("@@TITLE@@", html.escape(page_title))
        .replace("@@CAPTION@@", "<br>".join(html.escape(line) for line in caption(run, scene, len(keep))))
        .replace("@@OPTIONS@@", options)
        .replace("@@DATA@@", json.dumps(data, separators=(",", ":")).replace("</", "<\\/"))
    )
    return View(text, keep, color_by, modes)
