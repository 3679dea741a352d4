"""Regenerates the paper's figures (Figs. 4-8, 10, 11, 13) as PNGs in docs/figures/paper/, with
the numbers docs/paper-reproduction.md quotes in docs/figures/paper/summary.md.

    python examples/paper/figures.py [OUT_DIR]        (make paper-figures)

Regimes (../shared/docs/paper-notes.md): every run here is in the paper's regime, masses x4e4
so that its time step is stable. Figs. 4-6 use elastic bars at the paper's dt = 1 ms; the
multi-loop studies (Figs. 7, 8, 10, 11, 13) use rigid bars at dt = 20 ms, which reach the
elastic shape within 0.02 deg on 3 loops and within 1.5 deg on 8 loops (README, "The trade,
measured") at a fraction of the cost; the lock studies (Figs. 11, 13) use elastic bars at 1 ms.
Each run goes to rest. Contact is off in every run (docs/paper-reproduction.md was made so).
"""

from __future__ import annotations

import json
import pathlib
import sys
import time
from typing import Any, Dict, List

import numpy as np

import origami_fpm as of
from origami_fpm import plot

OUT = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "docs/figures/paper")
OUT.mkdir(parents=True, exist_ok=True)
PAPER = {"solver.mass_scaling": 4e4, "solver.dt": 1e-3, "solver.threads": 0, "contact.mode": "off"}
FAST = {"solver.mass_scaling": 4e4, "solver.dt": 2e-2, "solver.bars": "rigid", "solver.rest_tolerance": 1e-6,
        "solver.t_end": 1000.0, "solver.threads": 0, "contact.mode": "off"}
# Locked tucks start exactly folded, where the rigid-bar projection converges slowly (nearly
# dependent bars at the merged wing tips): the lock studies use elastic bars at the paper's 1 ms.
LOCKS = {"solver.mass_scaling": 4e4, "solver.dt": 1e-3, "solver.rest_tolerance": 1e-6, "solver.t_end": 400.0,
         "solver.threads": 0, "contact.mode": "off"}
summary: Dict[str, Any] = {}


def figure(fig: Any, name: str) -> None:
    fig.savefig(OUT / f"{name}.png", dpi=90)
    print(f"  wrote {name}.png", flush=True)


def y_by_ring(r: of.Result) -> Dict[int, float]:
    y = [c for c, k in enumerate(r.crease_kind) if k == "y" and not r.crease_locked[c]]
    rings: Dict[int, List[float]] = {}
    for c in y:
        rings.setdefault(int(r.crease_ring[c]), []).append(float(r.final_dihedral_deg[c]))
    return {ring: round(float(np.mean(v)), 3) for ring, v in sorted(rings.items())}


def record(key: str, r: of.Result, **extra: Any) -> None:
    c = r.summary.get("curvature") or {}
    k = r.curvature() if len(r.top_faces) else None
    signs = None
    if k is not None:
        g = k["gaussian"][np.isfinite(k["gaussian"])]
        signs = {"positive": int((g > 0).sum()), "negative": int((g < 0).sum())}
    summary[key] = {
        "stop": r.stop_reason,
        "sim_time": r.summary["solver"]["sim_time"],
        "wall_s": round(r.summary["solver"]["wall_time_s"], 2),
        "balance_error": r.balance_error,
        "y_mean_by_ring": y_by_ring(r),
        "curvature": c,
        "gaussian_signs": signs,
        **extra,
    }


def fig4_fig5() -> None:
    print("Figs. 4 and 5: the 1-loop unit", flush=True)
    from matplotlib.figure import Figure

    base = of.Scene.resch(loops=1, **PAPER, **{"solver.t_end": 60.0})
    sets = [(0.2, 0.02), (0.8, 0.02), (1.6, 0.02), (0.8, 0.08)]
    fig = Figure(figsize=(10, 7))
    for n, (mu, k) in enumerate(sets):
        r = of.run(base.with_(**{"solver.damping": mu, "material.crease_stiffness": k, "creases.neutral_angle_deg": 90.0}),
                   progress=False)
        ax = fig.add_subplot(2, 2, n + 1)
        e = r.energy
        ax.plot(e["time"], e["released"], label="released")
        ax.plot(e["time"], e["kinetic"], label="kinetic")
        ax.plot(e["time"], e["damping"], label="damping")
        ax.plot(e["time"], e["strain"] - e["strain"][0] + e["kinetic"] + e["damping"], "k--", lw=1, label="sum")
        ax.set_title(f"mu = {mu}/s, k = {k}: balance error {r.balance_error:.1e}", fontsize=9)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("J")
        if n == 0:
            ax.legend(fontsize=7)
        summary[f"fig4 mu={mu} k={k}"] = {"balance_error": r.balance_error}
    figure(fig, "fig4-energy")
    fig = Figure(figsize=(13, 4))
    studies = [
        ("solver.damping", [0.2, 0.8, 1.6], "mu [1/s]"),
        ("material.crease_stiffness", [0.005, 0.02, 0.08], "k [N m/m/rad]"),
        ("creases.neutral_angle_deg", [60.0, 90.0, 120.0], "theta_N [deg]"),
    ]
    defaults = {"solver.damping": 0.8, "material.crease_stiffness": 0.02, "creases.neutral_angle_deg": 90.0}
    for n, (key, values, label) in enumerate(studies):
        ax = fig.add_subplot(1, 3, n + 1)
        finals = []
        for v in values:
            r = of.run(base.with_(**{**defaults, key: v}), progress=False)
            y = [c for c, kind in enumerate(r.crease_kind) if kind == "y"][0]
            ax.plot(r.time, r.dihedral_deg[:, y], label=f"{v}")
            finals.append(round(float(r.final_dihedral_deg[y]), 3))
        ax.set_title(f"Y dihedral alpha_1, varying {label}", fontsize=9)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("deg")
        ax.legend(fontsize=7)
        summary[f"fig5 {key}"] = dict(zip(map(str, values), finals))
    figure(fig, "fig5-studies")


def fig6() -> None:
    print("Fig. 6: the 3-loop Ice-paper pattern", flush=True)
    scene = of.Scene.load(pathlib.Path(__file__).parents[1] / "resch-3-paper.toml").with_(**{"contact.mode": "off"})
    r = of.run(scene, progress=False, frame_interval=0.2)
    figure(plot.dihedrals(r, kind="y", title="Fig. 6: Y dihedrals of the 3-loop pattern by ring"), "fig6-dihedrals")
    figure(plot.shape(r, color_by="tuck", title="Fig. 6: final shape"), "fig6-shape")
    record("fig6 3 loops", r)


def study(fig: str, loops: int, label: str, solver: Dict[str, Any] = FAST, **overrides: Any) -> None:
    scene = of.Scene.resch(loops=loops, **solver, **overrides)
    r = of.run(scene, progress=False)
    key = f"{fig} {loops} loops {label}"
    record(key, r)
    c = summary[key]["curvature"]
    name = f"{fig}-{loops}loops-{label.replace(' ', '-')}"
    figure(plot.shape(r, color_by="tuck", title=f"{fig}: {loops} loops, {label}: {c.get('class')}"), name + "-shape")
    if len(r.top_faces):
        figure(plot.curvature_map(r, field="gaussian", title=f"{fig}: {loops} loops, {label}: Gaussian curvature"), name + "-K")


def figs7_8() -> None:
    print("Figs. 7 and 8: 4, 6, 8 loops at theta_N = 60 and 120 deg", flush=True)
    for fig, angle in (("fig7", 60.0), ("fig8", 120.0)):
        for loops in (4, 6, 8):
            study(fig, loops, f"{angle:g}deg", **{"creases.neutral_angle_deg": angle})


def figs10_11() -> None:
    print("Figs. 10 and 11: programmed neutral angles and locks", flush=True)
    one_axis = {"axis": "AD"}
    middle = {"axis": ["AD", "BE", "CF"], "ring": 1}
    for loops in (4, 6, 8):
        for label, sel in (("one axis", one_axis), ("six middle tucks", middle)):
            study("fig10", loops, label, creases={"neutral_angle_deg": 60.0},
                  crease_group=[{"select": sel, "neutral_angle_deg": 120.0}])
            study("fig11", loops, "locks " + label.replace("six middle tucks", "three axes"), LOCKS,
                  creases={"neutral_angle_deg": 120.0}, crease_group=[{"select": sel, "lock": True}])


def fig13() -> None:
    print("Fig. 13: sum of the Y dihedrals per tuck, 4 loops locked along one axis", flush=True)
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 4))
    ax = fig.add_subplot()
    for label, release in (("locked", None), ("locks released at 60 s", 60.0)):
        group: Dict[str, Any] = {"select": {"axis": "AD"}, "lock": True}
        if release is not None:
            group["release_at"] = release
        r = of.run(of.Scene.resch(loops=4, **LOCKS, creases={"neutral_angle_deg": 120.0}, crease_group=[group]), progress=False)
        tucks = sorted(set(int(t) for t, k in zip(r.crease_tuck, r.crease_kind) if k == "y"))
        sums = [float(sum(r.final_dihedral_deg[c] for c in range(len(r.crease_kind))
                          if r.crease_kind[c] == "y" and r.crease_tuck[c] == t)) for t in tucks]
        ax.plot(tucks, sums, "o-", ms=3, label=label)
        summary[f"fig13 {label}"] = {"sum_by_tuck_mean": round(float(np.mean(sums)), 3)}
    ax.set_xlabel("tuck id (by ring)")
    ax.set_ylabel("sum of the three Y dihedrals [deg]")
    ax.legend(fontsize=8)
    figure(fig, "fig13-sums")


if __name__ == "__main__":
    started = time.time()
    fig4_fig5()
    fig6()
    figs7_8()
    figs10_11()
    fig13()
    elapsed = time.time() - started
    summary["elapsed_s"] = round(elapsed, 1)
    (OUT / "summary.json").write_text(json.dumps(summary, indent=1))
    lines = ["| run | end | class | k1, k2 [1/m] | K>0 / K<0 vertices | mean Y by ring [deg] |", "|---|---|---|---|---|---|"]
    for key, v in summary.items():
        if not isinstance(v, dict) or "curvature" not in v:
            continue
        c = v["curvature"] or {}
        k = f"{c.get('k1', float('nan')):.2f}, {c.get('k2', float('nan')):.2f}" if c else "-"
        s = v["gaussian_signs"]
        signs = f"{s['positive']} / {s['negative']}" if s else "-"
        rings = ", ".join(f"{ring}: {y:.1f}" for ring, y in v["y_mean_by_ring"].items())
        lines.append(f"| {key} | {v['stop']} | {c.get('class', '-')} | {k} | {signs} | {rings} |")
    (OUT / "summary.md").write_text("\n".join(lines) + "\n")
    print(f"all figures in {elapsed:.0f} s -> {OUT}")
