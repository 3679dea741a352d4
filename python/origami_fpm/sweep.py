"""Parameter sweeps: many scenes, one row of figures per case, on this machine or a cluster."""

from __future__ import annotations

import itertools
import json
from typing import Any, Dict, List, Mapping, Optional, Sequence, Union

from . import _core
from ._progress import ProgressArg, make_bar
from .errors import SceneError
from .scene import Scene, as_scene

Grid = Mapping[str, Sequence[Any]]
Cases = Union[Grid, Sequence[Mapping[str, Any]]]


def expand(cases: Cases) -> List[Dict[str, Any]]:
    """The override dicts of a grid (every combination, last key fastest) or of a list."""
    if isinstance(cases, Mapping):
        keys = list(cases)
        return [dict(zip(keys, values)) for values in itertools.product(*(cases[k] for k in keys))]
    return [dict(c) for c in cases]


def run_case(scene_json: str) -> str:
    """Runs one scene (JSON) on one thread and returns its summary JSON: the unit of work sent
    to an executor's workers."""
    return _core.sweep([scene_json], 1, None)[0]


def figures(summary: Mapping[str, Any]) -> Dict[str, Any]:
    """The figures of one case: how it ended, its energies and its final dihedrals (degrees)."""
    if "error" in summary:
        return {"stop_reason": "error", "error": summary["error"], "error_field": summary.get("field")}
    s, e = summary["solver"], summary["energy"]
    row: Dict[str, Any] = {
        "stop_reason": s["stop_reason"],
        "steps": s["steps"],
        "sim_time": s["sim_time"],
        "wall_time_s": s["wall_time_s"],
        "dt": s["dt"],
        "balance_error": e["balance_error"],
    }
    for key in ("stored", "released", "remaining", "strain", "kinetic", "damping", "contact", "actuation"):
        row[f"energy_{key}"] = e[key]
    by_kind: Dict[str, List[float]] = {}
    for c in summary["creases"]:
        by_kind.setdefault(c["kind"], []).append(c["dihedral_deg"])
    for kind, values in sorted(by_kind.items()):
        row[f"{kind}_dihedral_min"] = min(values)
        row[f"{kind}_dihedral_max"] = max(values)
        row[f"{kind}_dihedral_mean"] = sum(values) / len(values)
    row["dihedral_deg"] = [c["dihedral_deg"] for c in summary["creases"]]
    if "instability" in s:
        row["instability"] = s["instability"]
    return row


def sweep(
    scene: Union[Scene, Mapping[str, Any], str],
    cases: Cases,
    *,
    executor: Any = None,
    progress: ProgressArg = None,
    threads: int = 0,
    as_frame: Optional[bool] = None,
) -> Any:
    """Runs ``scene`` with each case's overrides and returns one row per case.

    Args:
        scene: the base scene.
        cases: a grid ``{"solver.damping": [0.2, 0.8], "creases.neutral_angle_deg": [60, 90]}``
            (every combination) or a list of override dicts.
        executor: ``None`` runs the cases in parallel here (Rust threads, GIL released, one
            thread per case). Any ``concurrent.futures.Executor`` runs them there, one task per
            case; a Dask ``distributed.Client`` is used through its ``get_executor()``.
        progress: as in :func:`origami_fpm.run`, counting finished cases.
        threads: parallel cases without an executor (0 = all cores).
        as_frame: a pandas DataFrame (default when pandas is installed) or a list of dicts.

    Rows hold the case's overrides, then :func:`figures` of its summary. A case that fails
    (a bad value, say) gives a row with ``stop_reason = "error"`` instead of stopping the sweep.
    """
    base = as_scene(scene)
    overrides = expand(cases)
    # A case whose overrides are invalid becomes an error row; the others still run.
    jsons: List[str] = []
    bad: Dict[int, str] = {}
    for k, o in enumerate(overrides):
        try:
            jsons.append(base.with_(**o).to_json())
        except SceneError as err:
            bad[k] = json.dumps({"error": str(err), "field": err.field})
            jsons.append(base.to_json())
    bar, callback = make_bar(progress, total=len(jsons), unit="case")
    try:
        if executor is None:
            summaries = _core.sweep(jsons, threads, callback)
        else:
            pool = executor.get_executor() if hasattr(executor, "get_executor") else executor
            futures = [pool.submit(run_case, j) for j in jsons]
            summaries = []
            for i, f in enumerate(futures):
                summaries.append(f.result())
                if callback is not None:
                    callback(i + 1, len(futures))
    finally:
        if bar is not None:
            bar.close()
    summaries = [bad.get(k, s) for k, s in enumerate(summaries)]
    rows = [{**o, **figures(json.loads(s))} for o, s in zip(overrides, summaries)]
    if as_frame is None or as_frame:
        try:
            import pandas as pd
        except ImportError:
            if as_frame:
                raise
            return rows
        return pd.DataFrame(rows)
    return rows
