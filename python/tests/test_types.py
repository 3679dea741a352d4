"""The typed dicts of origami_fpm.types describe what the core really returns: every key, no
other, each value of its declared type (the summary of elastic, rigid and unstable runs, the
check, the scene, the raw run output)."""

from __future__ import annotations

import typing

import numpy as np
import pytest

import origami_fpm as of
from origami_fpm import _core, types
from conftest import paper_unit


def _conforms(value, hint, path="value"):
    """Asserts that `value` is of the type `hint` (the forms types.py uses)."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if typing.is_typeddict(hint):
        assert isinstance(value, dict), path
        required, optional = hint.__required_keys__, hint.__optional_keys__
        assert required <= set(value) <= required | optional, (path, sorted(value), sorted(required | optional))
        hints = typing.get_type_hints(hint)
        for key, item in value.items():
            _conforms(item, hints[key], f"{path}.{key}")
    elif origin is typing.Union:
        errors = []
        for option in args:
            try:
                _conforms(value, option, path)
                return
            except AssertionError as e:
                errors.append(e)
        raise AssertionError(path, value, errors)
    elif origin is typing.Literal:
        assert value in args, (path, value, args)
    elif origin is list:
        assert isinstance(value, list), path
        for k, item in enumerate(value):
            _conforms(item, args[0], f"{path}[{k}]")
    elif origin is tuple:
        assert isinstance(value, tuple) and len(value) == len(args), path
        for k, (item, a) in enumerate(zip(value, args)):
            _conforms(item, a, f"{path}[{k}]")
    elif origin is np.ndarray:
        dtype = typing.get_args(args[1])[0]
        assert isinstance(value, np.ndarray) and value.dtype == dtype, (path, value.dtype, dtype)
    elif hint is type(None):
        assert value is None, path
    elif hint is int:
        assert isinstance(value, int) and not isinstance(value, bool), (path, value)
    elif hint is float:
        assert isinstance(value, float), (path, value)
    else:
        assert isinstance(value, hint), (path, value, hint)


@pytest.fixture(scope="module")
def summaries():
    elastic = of.run(paper_unit(**{"solver.t_end": 5.0}), progress=False).summary
    rigid = of.run(
        paper_unit(loops=3, **{"solver.bars": "rigid", "solver.dt": 2e-2, "solver.t_end": 2.0}), progress=False
    ).summary
    with pytest.raises(of.UnstableError) as info:
        of.run(of.Scene.simple_fold(1.0, 104.05, **{"solver.dt": 2e-4, "solver.allow_unstable_dt": True}), progress=False)
    assert info.value.result is not None
    return {"elastic": elastic, "rigid": rigid, "unstable": info.value.result.summary}


@pytest.mark.parametrize("kind", ["elastic", "rigid", "unstable"])
def test_summaries_are_of_the_summary_type(summaries, kind):
    summary = summaries[kind]
    _conforms(summary, types.Summary)
    assert ("rigid" in summary["solver"]) == (kind == "rigid")
    assert ("instability" in summary["solver"]) == (kind == "unstable")
    if kind == "rigid":
        assert summary["curvature"] is not None and summary["symmetry"] is not None
        assert "margin" in summary["contact"]


def test_check_scene_and_raw_run_are_of_their_types():
    scene = paper_unit(**{"solver.t_end": 1.0})
    _conforms(scene.check(), types.Check)
    _conforms(scene.tables, types.SceneDict)
    _conforms(_core.default_scene(), types.SceneDict)
    grouped = of.Scene.resch(loops=2, crease_group=[{"select": {"ring": [1]}, "ramp": [0, 1], "ramp_from_deg": 1.0, "neutral_angle_deg": 90}])
    _conforms(grouped.tables, types.SceneDict)
    raw = _core.run(scene.tables)
    _conforms(raw, types.RunOutput)
    rows = _core.sweep([scene.tables, {"pattern": {"kind": "resch", "loops": 0, "side": 0.03}}])
    _conforms(rows[0], types.Summary)
    _conforms(rows[1], types.CaseError)
    assert rows[1]["field"] == "pattern.loops"
    r = of.run(of.Scene.resch(loops=3, **{"solver.dt": 1e-3, "solver.mass_scaling": 4e4, "solver.t_end": 0.5}), progress=False)
    _conforms(r.curvature(), types.SurfaceCurvature)
