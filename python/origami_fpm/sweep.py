"""Parameter sweeps: many scenes, one row of figures per case, on this machine or a cluster."""

from __future__ import annotations

import itertools
from concurrent.futures import Executor, Future
from typing import TYPE_CHECKING, Any, Dict, List, Mapping, Optional, Protocol, Sequence, Union

from . import _core
from ._extras import needs_extra
from ._progress import ProgressArg, make_bar
from .errors import MissingExtraError, SceneError
from .scene import SceneLike, as_scene
from .types import CaseError, SceneDict, SweepRow

if TYPE_CHECKING:
    import pandas

Grid = Mapping[str, Sequence[Any]]
Cases = Union[Grid, Sequence[Mapping[str, Any]]]
Row = Dict[str, Any]
"""One row of a sweep: the case's overrides, then :func:`figures` of its summary."""


class Cluster(Protocol):
    """A cluster client that hands out an executor (Dask's ``distributed.Client``)."""

    def get_executor(self) -> Executor:
        """The executor the sweep submits one task per case to."""
        ...


def expand(cases: Cases) -> List[Dict[str, Any]]:
    """The override dicts of a grid (every combination, last key fastest) or of a list."""
    if isinstance(cases, Mapping):
        keys = list(cases)
        return [dict(zip(keys, values)) for values in itertools.product(*(cases[k] for k in keys))]
    return [dict(c) for c in cases]


def run_case(scene: SceneDict) -> SweepRow:
    """Runs one scene on one thread and returns its summary (or why it has none): the unit of
    work sent to an executor's workers."""
    return _core.sweep([scene], 1, None)[0]


def figures(row: SweepRow) -> Row:
    """The figures of one case: how it ended, its energies and its final dihedrals (degrees)."""
    if "error" in row:
        return {"stop_reason": "error", "error": row["error"], "error_field": row["field"]}
    s, e = row["solver"], row["energy"]
    out: Row = {
        "stop_reason": s["stop_reason"],
        "steps": s["steps"],
        "sim_time": s["sim_time"],
        "wall_time_s": s["wall_time_s"],
        "dt": s["dt"],
        "balance_error": e["balance_error"],
    }
    energies: Mapping[str, object] = e
    for key in ("stored", "released", "remaining", "strain", "kinetic", "damping", "contact", "actuation", "numerical"):
        out[f"energy_{key}"] = energies[key]
    by_kind: Dict[str, List[float]] = {}
    for c in row["creases"]:
        by_kind.setdefault(c["kind"], []).append(c["dihedral_deg"])
    for kind, values in sorted(by_kind.items()):
        out[f"{kind}_dihedral_min"] = min(values)
        out[f"{kind}_dihedral_max"] = max(values)
        out[f"{kind}_dihedral_mean"] = sum(values) / len(values)
    out["dihedral_deg"] = [c["dihedral_deg"] for c in row["creases"]]
    if "instability" in s:
        out["instability"] = s["instability"]
    return out


def sweep(
    scene: SceneLike,
    cases: Cases,
    *,
    executor: Union[Executor, Cluster, None] = None,
    progress: ProgressArg = None,
    threads: int = 0,
    as_frame: Optional[bool] = None,
) -> Union[List[Row], "pandas.DataFrame"]:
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
    Cases write no MCAP log.
    """
    base = as_scene(scene)
    overrides = expand(cases)
    # A case whose overrides are invalid becomes an error row; the others still run.
    scenes: List[SceneDict] = []
    refused: Dict[int, CaseError] = {}
    for k, o in enumerate(overrides):
        try:
            scenes.append(base.with_(**o).tables)
        except SceneError as err:
            refused[k] = {"error": str(err), "field": err.field}
    bar, callback = make_bar(progress, total=len(scenes), unit="case")
    try:
        if executor is None:
            summaries = _core.sweep(scenes, threads, callback)
        else:
            pool = executor.get_executor() if hasattr(executor, "get_executor") else executor
            futures: List[Future[SweepRow]] = [pool.submit(run_case, s) for s in scenes]
            summaries = []
            for i, f in enumerate(futures):
                summaries.append(f.result())
                if callback is not None:
                    callback(i + 1, len(futures))
    finally:
        if bar is not None:
            bar.close()
    ran = iter(summaries)
    rows = [{**o, **figures(refused[k] if k in refused else next(ran))} for k, o in enumerate(overrides)]
    if as_frame is None or as_frame:
        try:
            with needs_extra("pandas", "sweep(as_frame=True)"):
                import pandas as pd
        except MissingExtraError:
            if as_frame:
                raise
            return rows
        return pd.DataFrame(rows)
    return rows
