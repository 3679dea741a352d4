"""Scenes: construction, overrides, and errors that name the bad field."""

from __future__ import annotations

import pytest

import origami_fpm as of
from conftest import ROOT


def test_keyword_toml_and_dict_scenes_agree():
    a = of.Scene.resch(loops=3, side=0.03, **{"solver.dt": 1e-3, "solver.mass_scaling": 4e4, "solver.t_end": 60.0})
    b = of.Scene.load(ROOT / "examples" / "resch-3-paper.toml")
    assert a == b
    assert of.Scene.from_dict(a.to_dict()) == a
    assert a.get("creases.neutral_angle_deg") == 104.05


def test_dotted_and_table_overrides():
    s = of.Scene.resch(loops=2)
    t = s.with_(**{"solver.damping": 0.8}, creases={"neutral_angle_deg": 60.0})
    assert t.get("solver.damping") == 0.8 and t.get("creases.neutral_angle_deg") == 60.0
    assert s.get("solver.damping") == 1.6  # the original is unchanged
    assert s.get("solver.dt") == "auto"


def test_check_reports_the_critical_step():
    c = of.Scene.resch(loops=3).check()
    assert c["model"]["particles"] == 109
    assert abs(c["dt_critical"] - 1.146e-5) < 1e-8
    assert c["dt"] == 0.5 * c["dt_critical"]


@pytest.mark.parametrize(
    "overrides, field",
    [
        ({"solver.dampin": 0.8}, "solver.dampin"),  # unknown field
        ({"solver.damping": "strong"}, "solver.damping"),  # wrong type
        ({"material.crease_stiffness": -0.1}, "material.crease_stiffness"),  # negative stiffness
        ({"pattern.loops": 0}, "pattern.loops"),  # no loops
        ({"solvers.dt": 1e-3}, "solvers.dt"),  # unknown table
        ({"solver.allow_unstable_dt": "no"}, "solver.allow_unstable_dt"),  # not a boolean
        ({"solver.t_end": True}, "solver.t_end"),  # a boolean for a number
        ({"pattern.loops": 1.5}, "pattern.loops"),  # not a whole number
    ],
)
def test_bad_values_raise_scene_error_naming_the_field(overrides, field):
    with pytest.raises(of.SceneError) as info:
        of.Scene.resch(loops=1).with_(**overrides)
    assert info.value.field == field, str(info.value)
    assert field.split(".")[-1] in str(info.value)
    assert isinstance(info.value, ValueError)


def test_a_bad_toml_file_names_the_key(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('[pattern]\nkind = "resch"\nloops = 2\nside = 0.03\n[solver]\ndamping = "x"\n')
    with pytest.raises(of.SceneError) as info:
        of.Scene.load(path)
    assert info.value.field == "solver.damping", str(info.value)
    with pytest.raises(OSError):
        of.Scene.load(tmp_path / "missing.toml")


def test_scenes_are_dicts_both_ways():
    s = of.Scene.resch(loops=1, crease_group=[{"select": {"ring": 0}, "lock": True}])
    tables = s.tables
    assert tables["solver"]["dt"] == "auto" and tables["pattern"]["loops"] == 1
    assert tables["crease_group"][0]["select"]["ring"] == 0 and tables["crease_group"][0]["release_at"] is None
    assert of.Scene.from_dict(s.to_dict()) == s
    d = s.to_dict()
    d["solver"]["damping"] = 0.5  # a copy: the scene is unchanged
    assert s.get("solver.damping") == 1.6


def test_a_time_step_above_critical_is_refused_at_run():
    with pytest.raises(of.SceneError) as info:
        of.run(of.Scene.resch(loops=1, **{"solver.dt": 1e-3}), progress=False)
    assert info.value.field == "solver.dt"
