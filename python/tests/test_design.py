"""origami_fpm.design: a planted target is found again and verified, the report has the issue's
keys and the types of origami_fpm.types, the written scene reproduces the verified shape, bad
options name their key, and targets given as arrays, functions and meshio files work."""

from __future__ import annotations

import math
import signal
import sys
import time

import numpy as np
import pytest

import origami_fpm as of
from origami_fpm import plot, types
from origami_fpm.design import POINTS_PER_SIDE, height_field_grid
from conftest import ROOT
from test_interrupt import _start
from test_types import _conforms

# A ring-graded program (centre ring to outer ring), within the default bounds.
PLANTED = {0: 105.0, 1: 120.0, 2: 138.0}


def base(**overrides):
    """The paper's 3-loop scene in its regime, long enough to rest, on one thread; contact off
    (the assertions here are about the fit, not about contact)."""
    settings = {"solver.t_end": 400.0, "solver.threads": 1, "contact.mode": "off"}
    settings.update(overrides)
    return of.Scene.load(ROOT / "examples" / "resch-3-paper.toml").with_(**settings)


@pytest.fixture(scope="module")
def planted():
    """The unfolded shape of the ring-graded program as a mesh target (its axis points over
    the top mesh), and the design of it from uniform 120° by ring."""
    groups = [{"select": {"ring": [r]}, "neutral_angle_deg": a} for r, a in PLANTED.items()]
    shape = of.run(base(crease_group=groups), progress=False)
    assert shape.stop_reason == "rest"
    assert sorted(set(shape.crease_ring[shape.crease_ring >= 0].tolist())) == sorted(PLANTED)
    target = {"kind": "mesh", "vertices": shape.top_surface(), "faces": shape.top_faces}
    events = []
    designed = of.design(
        base(), target, variables="ring", max_iterations=15, progress=lambda *e: events.append(e)
    )
    return shape, designed, events


def test_a_planted_target_is_found_and_verified(planted):
    _, d, _ = planted
    r = d.report
    v = r["verification"]
    assert v is not None and v["stop"] == "rest" and v["same_equilibrium"]
    assert v["rms_relative"] < 0.01
    assert v["rms_relative"] < 0.2 * r["start"]["rms_relative"]
    assert r["reachable"] is True and r["variable_count"] == len(PLANTED)
    # (The angles need not be the planted ones: the centre tuck and the first ring move the
    # axis points little, so other programs fit the planted shape as well.)
    assert all(90.0 <= p["neutral_angle_deg"] <= 170.0 for p in d.program)


def test_the_points_and_residuals_are_those_of_the_verified_fit(planted):
    _, d, _ = planted
    v = d.report["verification"]
    assert v is not None
    n = len(d.angles_deg)
    assert d.achieved_points().shape == d.target_points().shape == (n, 3) and d.residuals.shape == (n,)
    # The verified RMS is the RMS of the signed distances, and each is the distance to its foot.
    assert math.sqrt(float(np.mean(d.residuals**2))) == pytest.approx(v["rms_m"], rel=1e-9)
    gap = np.linalg.norm(d.achieved_points() - d.target_points(), axis=1)
    np.testing.assert_allclose(gap, np.abs(d.residuals), rtol=1e-9, atol=1e-15)
    assert sorted(d.vertex_tuck.tolist()) == list(range(n))


def test_the_written_scene_reproduces_the_verified_unfolding(planted, tmp_path):
    _, d, _ = planted
    path = tmp_path / "designed.toml"
    d.write_scene(path)
    text = path.read_text()
    assert text.startswith("# Crease program designed by `origami_fpm.design` (Python).\n# Target: mesh given as arrays")
    assert text == d.scene_toml()
    assert of.Scene.load(path) == d.scene
    again = of.run(str(path), progress=False)
    assert d.result is not None and d.result.frames > 2
    y = [c for c, k in enumerate(again.crease_kind) if k == "y"]
    diff = np.abs(again.final_dihedral_deg[y] - d.result.final_dihedral_deg[y])
    assert float(diff.max()) <= 1e-9
    # One group per variable after the base's own, each with its tucks and angle.
    groups = d.scene.tables["crease_group"]
    assert [g["select"]["tucks"] for g in groups] == [p["tucks"] for p in d.program]
    assert [g["neutral_angle_deg"] for g in groups] == pytest.approx([p["neutral_angle_deg"] for p in d.program], abs=1e-9)


def test_progress_reports_every_forward_solve_then_the_verification(planted):
    _, d, events = planted
    solves = [e for e in events if e[0] == "solve"]
    assert [int(e[1]) for e in solves] == list(range(1, len(d.history) + 1))
    assert [e[2] for e in solves] == [h["rms_relative"] for h in d.history]
    verify = [e for e in events if e[0] == "verify"]
    assert verify and all(0.0 <= t <= total == 400.0 for _, t, total in verify)
    assert events.index(verify[0]) > events.index(solves[0])


def test_the_report_is_of_its_type_and_plots(planted, tmp_path):
    _, d, _ = planted
    _conforms(d.report, types.DesignReport)
    assert d.angles_deg.shape == (19,)
    fig = plot.design(d)
    assert len(fig.axes) == 4  # 3D, error map, its colour bar, history
    fig.savefig(tmp_path / "design.png")
    assert (tmp_path / "design.png").stat().st_size > 10_000


def test_a_sphere_target_gives_the_issues_report_keys():
    d = of.design(base(), {"kind": "sphere", "radius": 0.25}, variables="ring", max_iterations=2, progress=False)
    r = d.report
    for key in ("fit", "verification", "curvature", "neutral_angles_deg", "iterations", "wall_time_s", "reachable"):
        assert key in r
    assert set(r["fit"]) == {"rms_m", "rms_relative", "corrugation_m"}
    v = r["verification"]
    assert v is not None
    assert {"rms_relative", "max_y_diff_deg", "same_equilibrium"} <= set(v)
    assert r["fit"]["rms_m"] == pytest.approx(r["fit"]["rms_relative"] * r["pattern_radius_m"], rel=1e-12)
    # The target's curvature is the sphere's, analytic: 1/r both ways.
    assert r["curvature"]["target"] == {"k1": 4.0, "k2": 4.0, "class": "dome"}
    assert set(r["curvature"]["achieved"]) == {"k1", "k2", "class"}
    assert r["target"] == "sphere r = 0.25 m"
    assert r["reachable"] == (v["rms_relative"] <= 0.01)
    assert 1 <= r["iterations"] <= 2 and r["wall_time_s"] > v["wall_time_s"] > 0
    assert len(r["neutral_angles_deg"]) == 19
    assert all(90.0 <= a <= 170.0 for a in r["neutral_angles_deg"])
    _conforms(r, types.DesignReport)


@pytest.mark.parametrize(
    ("options", "target", "field"),
    [
        ({"bounds_deg": (170, 30)}, {"kind": "sphere", "radius": 0.2}, "design.bounds_deg"),
        ({"start_deg": 175.0}, {"kind": "sphere", "radius": 0.2}, "design.start_deg"),
        ({"variables": "orbit"}, {"kind": "sphere", "radius": 0.2}, "design.variables"),
        ({"max_iterations": 0}, {"kind": "sphere", "radius": 0.2}, "design.max_iterations"),
        ({"max_iterations": True}, {"kind": "sphere", "radius": 0.2}, "design.max_iterations"),
        ({"verify": "yes"}, {"kind": "sphere", "radius": 0.2}, "design.verify"),
        ({"tolerance": "1%"}, {"kind": "sphere", "radius": 0.2}, "design.tolerance"),
        ({}, {"kind": "sphere", "radius": 0.0}, "target.radius"),
        ({}, {"kind": "cone", "radius": 0.2}, "target.kind"),
        ({}, {"kind": "saddle", "k1": 1.0}, "target.k2"),
        ({}, {"kind": "mesh", "vertices": np.eye(3), "faces": [[0, 1, 3]]}, "target.faces"),
        ({}, {"kind": "height_field", "f": lambda x, y: x / 0.0 if False else math.nan}, "target.f"),
    ],
)
def test_a_bad_option_names_its_key(options, target, field):
    with pytest.raises(of.DesignError) as info:
        of.design(base(), target, progress=False, **options)
    assert info.value.field == field
    assert f"`{field}`" in str(info.value)
    assert isinstance(info.value, of.OrigamiError) and isinstance(info.value, ValueError)


def test_the_bounds_message_says_what_to_give():
    with pytest.raises(of.DesignError, match=r"design field `design.bounds_deg` = \[170, 30\]: give \[lower, upper\]"):
        of.design(base(), {"kind": "sphere", "radius": 0.2}, bounds_deg=(170, 30), progress=False)


def test_a_function_height_field_is_sampled_over_the_pattern():
    scene = base()

    def bump(x, y):
        return 0.02 * np.exp(-(x**2 + y**2) / 0.01)

    d = of.design(scene, {"kind": "height_field", "f": bump}, variables="ring", max_iterations=1, verify=False, progress=False)
    t = d.target
    x, y, z = np.array(t["x"]), np.array(t["y"]), np.array(t["z"])
    side = scene.get("pattern.side")
    np.testing.assert_allclose(np.diff(x), side / POINTS_PER_SIDE, rtol=1e-9)
    np.testing.assert_allclose(np.diff(y), side / POINTS_PER_SIDE, rtol=1e-9)
    assert z.shape == (len(y), len(x))
    # z[j][i] = f(x[i], y[j]), exactly, at every node.
    assert np.array_equal(z, bump(x[None, :], y[:, None]))
    # The grid covers the flat pattern with a margin of one side.
    flat = of._core.flat_pattern(scene.tables)
    assert x[0] <= flat[:, 0].min() - side and x[-1] >= flat[:, 0].max() + side
    assert y[0] <= flat[:, 1].min() - side and y[-1] >= flat[:, 1].max() + side
    assert d.report["target"].startswith(f"height field {len(x)} × {len(y)} on x ∈ [")
    assert d.report["verification"] is None and d.result is None
    assert len(d.history) >= 1 and d.report["fit"]["rms_relative"] > 0


def test_a_function_of_scalars_is_sampled_point_by_point():
    scene = base()
    # math.cos takes no arrays: the function is called once per grid point instead.
    grid = height_field_grid(scene, lambda x, y: 0.01 * math.cos(10 * x) * math.cos(10 * y))
    vector = height_field_grid(scene, lambda x, y: 0.01 * np.cos(10 * x) * np.cos(10 * y))
    assert grid["x"] == vector["x"] and grid["y"] == vector["y"]
    np.testing.assert_allclose(grid["z"], vector["z"], rtol=0, atol=1e-17)


def test_a_mesh_in_another_format_is_read_with_meshio(planted, tmp_path):
    meshio = pytest.importorskip("meshio")
    shape, _, _ = planted
    path = tmp_path / "target.ply"
    meshio.write(str(path), meshio.Mesh(shape.top_surface(), [("triangle", shape.top_faces)]))
    d = of.design(base(), {"kind": "mesh", "file": path}, variables="ring", max_iterations=1, verify=False, progress=False)
    assert d.report["target"] == f"mesh {path} ({len(shape.top_faces)} triangles)"
    np.testing.assert_allclose(d.target["vertices"], shape.top_surface(), rtol=0, atol=1e-15)
    # The same mesh given as arrays: the same first evaluation.
    arrays = {"kind": "mesh", "vertices": shape.top_surface(), "faces": shape.top_faces}
    e = of.design(base(), arrays, variables="ring", max_iterations=1, verify=False, progress=False)
    assert d.history[0]["rms_relative"] == pytest.approx(e.history[0]["rms_relative"], rel=1e-12)


def test_without_meshio_a_mesh_file_names_the_extra(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "meshio", None)
    with pytest.raises(of.MissingExtraError, match=r"needs the meshio extra") as info:
        of.design(base(), {"kind": "mesh", "file": tmp_path / "target.stl"}, progress=False)
    assert info.value.extra == "meshio"


def test_a_missing_obj_file_is_a_file_not_found_error(tmp_path):
    with pytest.raises(FileNotFoundError) as info:
        of.design(base(), {"kind": "mesh", "file": tmp_path / "missing.obj"}, progress=False)
    assert info.value.filename == str(tmp_path / "missing.obj")


def test_an_exception_in_the_progress_callback_stops_the_design():
    def stop_at_second(stage, done, total):
        if stage == "solve" and done >= 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        of.design(base(), {"kind": "sphere", "radius": 0.25}, variables="ring", progress=stop_at_second)


def test_reach_maps_uniform_and_graded_programs():
    points = of.reach(base(), (100.0, 140.0))
    assert [(p["inner_deg"], p["outer_deg"]) for p in points] == [(100.0, 100.0), (140.0, 140.0), (100.0, 140.0), (140.0, 100.0)]
    for p in points:
        _conforms(p, types.ReachPoint)
        assert p["k1"] >= p["k2"]
    domes = [0.5 * (p["k1"] + p["k2"]) for p in points if p["class"] == "dome"]
    assert domes, points
    assert of.dome_range(points) == (min(domes), max(domes))
    assert of.dome_range([p for p in points if p["class"] != "dome"]) is None


def test_reach_refuses_an_angle_outside_the_dihedral_range():
    with pytest.raises(of.DesignError) as info:
        of.reach(base(), (100.0, 180.0))
    assert info.value.field == "angles_deg"


LONG_DESIGN = """
import sys, time
import origami_fpm as of
scene = of.Scene.load(sys.argv[1]).with_(**{"solver.t_end": 400.0, "solver.threads": 1, "contact.mode": "off"})
print("started", flush=True)
try:
    of.design(scene, {"kind": "sphere", "radius": 0.3}, variables="tuck", max_iterations=500, tolerance=1e-9, progress=False)
except KeyboardInterrupt:
    print("interrupted", time.monotonic(), flush=True)
    sys.exit(7)
"""


def test_sigint_stops_a_design_within_a_second():
    proc = _start([sys.executable, "-c", LONG_DESIGN, str(ROOT / "examples" / "resch-3-paper.toml")])
    assert proc.stdout.readline().strip() == "started"
    time.sleep(1.5)  # inside the optimisation (hundreds of forward solves)
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 7, (out, err)
    caught = float(out.split()[1])
    assert caught - sent < 1.0, f"KeyboardInterrupt after {caught - sent:.3f} s"
