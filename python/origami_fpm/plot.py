"""Figures of a run with matplotlib (the ``plot`` extra: ``pip install '.[plot]'`` from a clone): the 3D shape at any
frame, energy histories (paper Fig. 4 style), dihedral histories (Fig. 5 style), the crease
pattern, and an inverse design's target against its achieved shape. Every function returns a :class:`matplotlib.figure.Figure` made without pyplot, so it
renders to a file with no display: ``fig.savefig("shape.png")``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Dict, List, Optional, Tuple, Union

import numpy as np

from ._extras import needs_extra
from .design import Design
from .types import FloatArray
from .runner import Result

if TYPE_CHECKING:
    from matplotlib.figure import Figure

Colour = Union[str, Tuple[float, float, float, float]]

KIND_COLOURS = {"y": "#d62728", "axis": "#1f77b4", "tuck_edge": "#2ca02c", "fold": "#9467bd"}


def _figure(figsize: Tuple[float, float], what: str) -> Figure:
    with needs_extra("plot", what):
        from matplotlib.figure import Figure

    return Figure(figsize=figsize)


def _equal_axes(ax: Any, points: FloatArray) -> None:
    """Equal scales on a 3D axes' x, y and z around ``points`` ((n, 3), mm), labelled in mm."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre, half = (lo + hi) / 2, max(float((hi - lo).max()) / 2, 1e-9)
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_zlabel("z [mm]")


def shape(result: Result, frame: int = -1, color_by: str = "kind", title: Optional[str] = None) -> Figure:
    """The folded shape at ``frame``: panels coloured by ``"kind"`` (top triangles / tuck
    panels) or by ``"tuck"`` (one colour per tuck, top triangles grey)."""
    with needs_extra("plot", "plot.shape"):
        from matplotlib import colormaps
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    x = result.positions[frame] * 1e3
    tuck = result.panel_tuck
    in_tuck = tuck >= 0
    if color_by == "kind":
        colours: List[Colour] = ["#f2c14e" if t else "#4a90d9" for t in in_tuck]
    elif color_by == "tuck":
        cmap = colormaps["tab20"]
        colours = [cmap(int(t) % 20) if t >= 0 else "#cccccc" for t in tuck]
    else:
        raise ValueError(f"color_by must be 'kind' or 'tuck', not {color_by!r}")
    fig = _figure(figsize=(7, 6), what="plot.shape")
    ax = fig.add_subplot(projection="3d")
    polys = Poly3DCollection(x[result.panels], facecolors=colours, edgecolors="k", linewidths=0.2, alpha=0.95)
    ax.add_collection3d(polys)
    _equal_axes(ax, x)
    t = result.time[frame]
    ax.set_title(title or f"t = {t:.3g} s")
    return fig


def energy(result: Result, title: Optional[str] = None) -> Figure:
    """Energy histories (J): released, remaining, kinetic, damping, strain, contact, ramp work,
    and the balance ΔW_strain + W_kin + W_damp + W_con − W_act against W_rel (paper Fig. 4)."""
    e = result.energy
    fig = _figure(figsize=(7, 4.5), what="plot.energy")
    ax = fig.add_subplot()
    t = e["time"]
    strain0 = e["strain"][0]
    ax.plot(t, e["released"], label="released W_rel", lw=2)
    ax.plot(t, e["remaining"], label="remaining")
    ax.plot(t, e["kinetic"], label="kinetic")
    ax.plot(t, e["damping"], label="damping work")
    if np.any(e["contact"] != 0):
        ax.plot(t, e["contact"], label="contact work")
    ax.plot(t, e["strain"] - strain0, label="strain gained")
    balance = e["strain"] - strain0 + e["kinetic"] + e["damping"] + e["contact"] + e["numerical"] - e["actuation"]
    if np.any(e["actuation"] != 0):
        ax.plot(t, e["actuation"], label="ramp work W_act")
    if np.any(e["numerical"] != 0):
        ax.plot(t, e["numerical"], label="numerical dissipation (implicit)")
    ax.plot(t, balance, "k--", lw=1, label="strain + kinetic + damping + contact + numerical - ramp work")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("energy [J]")
    ax.set_title(title or f"energy balance error {result.balance_error:.2e}")
    ax.legend(fontsize=8)
    return fig


def dihedrals(result: Result, kind: str = "y", title: Optional[str] = None) -> Figure:
    """Dihedral histories (degrees) of every crease of ``kind``, coloured by ring (Fig. 5)."""
    with needs_extra("plot", "plot.dihedrals"):
        from matplotlib import colormaps

    sel = [c for c, k in enumerate(result.crease_kind) if k == kind]
    if not sel:
        raise ValueError(f"no creases of kind {kind!r}; kinds here: {sorted(set(result.crease_kind))}")
    rings = result.crease_ring[sel]
    cmap = colormaps["viridis"]
    top = max(int(rings.max()), 1)
    fig = _figure(figsize=(7, 4.5), what="plot.dihedrals")
    ax = fig.add_subplot()
    seen = set()
    for c, r in zip(sel, rings):
        label = f"ring {r}" if r >= 0 and r not in seen else None
        seen.add(r)
        ax.plot(result.time, result.dihedral_deg[:, c], color=cmap(max(r, 0) / top), lw=0.8, label=label)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"{kind} dihedral [deg]")
    ax.set_title(title or f"{kind} creases")
    if seen - {-1}:
        ax.legend(fontsize=8)
    return fig


def crease_pattern(result: Result, title: Optional[str] = None) -> Figure:
    """The flat crease pattern: creases coloured by kind, the boundary in black."""
    with needs_extra("plot", "plot.crease_pattern"):
        from matplotlib.collections import LineCollection

    x = result.flat_positions[:, :2] * 1e3
    fig = _figure(figsize=(6, 6), what="plot.crease_pattern")
    ax = fig.add_subplot()
    edges: Dict[Tuple[int, int], int] = {}
    for p in result.panels.tolist():
        for a, b in ((p[0], p[1]), (p[1], p[2]), (p[2], p[0])):
            key = (min(a, b), max(a, b))
            edges[key] = edges.get(key, 0) + 1
    boundary = [x[[a, b]] for (a, b), n in edges.items() if n == 1]
    ax.add_collection(LineCollection(boundary, colors="k", linewidths=1.2))
    for kind, colour in KIND_COLOURS.items():
        segs = [x[[j, k]] for c, (_, j, k, _) in enumerate(result.crease_nodes.tolist()) if result.crease_kind[c] == kind]
        if segs:
            ax.add_collection(LineCollection(segs, colors=colour, linewidths=0.8, label=kind))
    ax.autoscale()
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title(title or "crease pattern")
    return fig


def curvature_map(result: Result, frame: int = -1, field: str = "mean", title: Optional[str] = None) -> Figure:
    """The top surface at ``frame`` coloured by its ``"mean"`` (1/m) or ``"gaussian"`` (1/m²)
    curvature per vertex (paper Fig. 6(g) style), seen from above."""
    if field not in ("mean", "gaussian"):
        raise ValueError(f"field must be 'mean' or 'gaussian', not {field!r}")
    with needs_extra("plot", "plot.curvature_map"):
        from matplotlib.tri import Triangulation

    c = result.curvature(frame)
    values = c["mean"] if field == "mean" else c["gaussian"]
    x = c["vertices"] * 1e3
    fig = _figure(figsize=(6.5, 5.5), what="plot.curvature_map")
    ax = fig.add_subplot()
    finite = np.isfinite(values)
    lim = float(np.nanmax(np.abs(values))) if finite.any() else 1.0
    mesh = Triangulation(x[:, 0], x[:, 1], result.top_faces)
    shade = ax.tripcolor(mesh, np.where(finite, values, 0.0), shading="gouraud", cmap="coolwarm", vmin=-lim, vmax=lim)
    ax.triplot(mesh, color="k", lw=0.2)
    unit = "1/m" if field == "mean" else "1/m²"
    fig.colorbar(shade, ax=ax, label=f"{field} curvature [{unit}] (boundary: 0)")
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_title(title or f"{c['class']}: k1 = {c['k1']:.3g}, k2 = {c['k2']:.3g} 1/m")
    return fig


def design(design: Design, title: Optional[str] = None) -> Figure:
    """An inverse design (:func:`origami_fpm.design`) in three panels: the target surface
    under the achieved shape's aligned axis points in 3D (the target points over the top mesh,
    the axis points coloured by their signed distance), the error map seen from above (that
    distance per tuck, mm) and the optimisation history (the RMS of every forward solve, % of
    the pattern radius, with the verified RMS)."""
    with needs_extra("plot", "plot.design"):
        from matplotlib.tri import Triangulation

    achieved = design.achieved_points() * 1e3
    target = design.target_points() * 1e3
    error = design.residuals * 1e3
    faces = design.top_faces
    lim = max(float(np.abs(error).max()), 1e-9)
    fig = _figure(figsize=(16, 5), what="plot.design")
    fig.subplots_adjust(left=0.03, right=0.97, wspace=0.35)
    ax = fig.add_subplot(1, 3, 1, projection="3d")
    ax.plot_trisurf(target[:, 0], target[:, 1], target[:, 2], triangles=faces, color="#bbbbbb", alpha=0.45, linewidth=0.2, edgecolor="#888888")
    ax.scatter(achieved[:, 0], achieved[:, 1], achieved[:, 2], c=error, cmap="coolwarm", vmin=-lim, vmax=lim, s=18, depthshade=False)
    _equal_axes(ax, np.vstack([achieved, target]))
    ax.set_title("target (grey) and achieved axis points")
    ax2 = fig.add_subplot(1, 3, 2)
    mesh = Triangulation(achieved[:, 0], achieved[:, 1], faces)
    shade = ax2.tripcolor(mesh, error, shading="gouraud", cmap="coolwarm", vmin=-lim, vmax=lim)
    ax2.triplot(mesh, color="k", lw=0.2)
    ax2.scatter(achieved[:, 0], achieved[:, 1], c=error, cmap="coolwarm", vmin=-lim, vmax=lim, s=12, edgecolors="k", linewidths=0.3)
    fig.colorbar(shade, ax=ax2, label="distance to the target [mm]")
    ax2.set_aspect("equal")
    ax2.set_xlabel("x [mm]")
    ax2.set_ylabel("y [mm]")
    ax2.set_title("error map (per tuck)")
    ax3 = fig.add_subplot(1, 3, 3)
    rms = [100 * e["rms_relative"] for e in design.history]
    ax3.semilogy(np.arange(1, len(rms) + 1), rms, ".-", lw=1, label="forward solves")
    verified = design.report["verification"]
    if verified is not None:
        ax3.axhline(100 * verified["rms_relative"], color="k", ls="--", lw=1, label="verified")
    ax3.set_xlabel("forward solve")
    ax3.set_ylabel("RMS [% of the pattern radius]")
    ax3.legend(fontsize=8)
    ax3.set_title("optimisation")
    r = design.report
    fig.suptitle(title or f"{r['target']}: RMS {100 * design.rms_relative:.3g}% of the pattern radius ({r['variable_count']} variables, {r['variables']})")
    return fig
