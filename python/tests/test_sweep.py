"""sweep(): the same numbers as single runs, here and on a real Dask cluster."""

from __future__ import annotations

import pytest

import origami_fpm as of
from conftest import paper_unit

GRID = {"solver.damping": [0.8, 1.6, 3.2], "creases.neutral_angle_deg": [60.0, 90.0, 120.0]}
COMPARED = ("stop_reason", "steps", "sim_time", "balance_error", "energy_released", "energy_kinetic", "dihedral_deg")


def _single_runs():
    rows = []
    for o in of.expand(GRID):
        r = of.run(paper_unit().with_(**o), progress=False)
        rows.append({**o, **of.figures(r.summary)})
    return rows


def _same(rows, reference):
    assert len(rows) == len(reference) == 9
    for row, ref in zip(rows, reference):
        for key in ("solver.damping", "creases.neutral_angle_deg") + COMPARED:
            assert row[key] == ref[key], (key, row[key], ref[key])


@pytest.fixture(scope="module")
def reference():
    return _single_runs()


def test_grid_expands_to_every_combination():
    cases = of.expand(GRID)
    assert len(cases) == 9 and cases[1] == {"solver.damping": 0.8, "creases.neutral_angle_deg": 90.0}
    assert of.expand([{"solver.damping": 1.0}]) == [{"solver.damping": 1.0}]


def test_sweep_here_equals_single_runs(reference):
    rows = of.sweep(paper_unit(), GRID, progress=False, as_frame=False)
    _same(rows, reference)
    # The paper's claim in its regime: the final shape depends on θN, not on μ.
    by_angle = {}
    for row in rows:
        by_angle.setdefault(row["creases.neutral_angle_deg"], []).append(row["y_dihedral_mean"])
    for angle, values in by_angle.items():
        assert max(values) - min(values) < 0.01, (angle, values)


def test_sweep_returns_a_dataframe_when_pandas_is_there(reference):
    pd = pytest.importorskip("pandas")
    df = of.sweep(paper_unit(), GRID, progress=False)
    assert isinstance(df, pd.DataFrame) and len(df) == 9
    assert df["y_dihedral_mean"].tolist() == [r["y_dihedral_mean"] for r in reference]


def test_sweep_on_a_dask_local_cluster_equals_single_runs(reference):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, host="127.0.0.1"
    ) as cluster, distributed.Client(cluster) as client:
        rows = of.sweep(paper_unit(), GRID, executor=client, progress=False, as_frame=False)
        workers = client.run(lambda: __import__("os").getpid())
    assert len(workers) == 2  # two worker processes ran the cases
    _same(rows, reference)


def test_a_bad_case_gives_an_error_row_not_a_failed_sweep():
    rows = of.sweep(paper_unit(), [{"solver.dt": 1.0}, {}], progress=False, as_frame=False)
    assert rows[0]["stop_reason"] == "error" and rows[0]["error_field"] == "solver.dt"
    assert rows[1]["stop_reason"] in ("rest", "t_end")


def test_an_invalid_override_gives_an_error_row_naming_the_field():
    rows = of.sweep(paper_unit(), [{"solver.damping": -1.0}, {}], progress=False, as_frame=False)
    assert rows[0]["stop_reason"] == "error" and rows[0]["error_field"] == "solver.damping"
    assert rows[1]["stop_reason"] in ("rest", "t_end")


def test_numpy_values_are_taken_as_the_numbers_they_hold(reference):
    import numpy as np

    # A grid of NumPy arrays: the same rows (values and figures) as the plain-float grid.
    grid = {key: np.array(values) for key, values in GRID.items()}
    rows = of.sweep(paper_unit(), grid, progress=False, as_frame=False)
    _same(rows, reference)
    # np.arange of integers and NumPy scalars in a scene.
    looped = of.sweep(paper_unit(**{"solver.t_end": 0.5}), {"pattern.loops": np.arange(1, 3)}, progress=False, as_frame=False)
    assert [r["stop_reason"] for r in looped] == ["t_end", "t_end"]
    scene = of.Scene.resch(loops=np.int64(2), side=np.float64(0.03), **{"solver.t_end": np.float32(0.5)})
    assert scene.get("pattern.loops") == 2 and type(scene.get("pattern.loops")) is int
    assert scene.with_(**{"contact.hinge": np.bool_(False)}).get("contact.hinge") is False
