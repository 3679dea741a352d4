"""The interactive HTML view (origami_fpm.view): the frames it keeps and how it stores them,
the topology it colours by, its front ends, and the page itself in headless Chromium."""

from __future__ import annotations

import html
import json
import os
import re
import subprocess
import sys

import numpy as np
import pytest

import origami_fpm as of
from conftest import ROOT, paper_unit
from origami_fpm.view import (
    COLOUR_MODES,
    MAX_ENERGY_POINTS,
    _crease_table,
    decode_f32,
    encode_f32,
    frame_indices,
    panel_tucks,
    top_mesh,
)

sys.path.insert(0, str(ROOT / "tools"))
import headless  # noqa: E402

DATA = re.compile(r'<script type="application/json" id="view-data">(.*?)</script>', re.S)


CAPTION = re.compile(r'<h1>(.*?)</h1><p id="caption">(.*?)</p>', re.S)


def page_data(text):
    """The JSON the page's player reads."""
    return json.loads(DATA.search(text).group(1))


def caption(text):
    """The page's title and caption, as text."""
    m = CAPTION.search(text)
    return html.unescape(m.group(1) + "\n" + m.group(2).replace("<br>", "\n"))


@pytest.fixture(scope="module")
def run2():
    """The 2-loop paper scene to rest (at about 26 s): folded at the start, open at the end."""
    return of.run(paper_unit(loops=2, **{"solver.t_end": 30.0}), progress=False)


# -- frames and their encoding --------------------------------------------------------------


def test_frame_indices_keep_every_frame_up_to_the_cap():
    t = np.linspace(0.0, 1.0, 300)
    assert frame_indices(t, 300).tolist() == list(range(300))


def test_frame_indices_cap_the_count_and_keep_first_and_last():
    # Uneven spacing, as a log whose last frame is the final state between two frame times.
    t = np.concatenate([np.linspace(0.0, 99.9, 5995), [99.93]])
    keep = frame_indices(t, 300)
    assert len(keep) <= 300 and len(keep) >= 295
    assert keep[0] == 0 and keep[-1] == len(t) - 1
    assert np.all(np.diff(keep) > 0)
    # Evenly spread in time: no gap much over the even spacing 99.93 / 299.
    assert np.diff(t[keep]).max() < 1.5 * 99.93 / 299


def test_frame_indices_refuse_fewer_than_two():
    with pytest.raises(ValueError, match=r"^max_frames must be at least 2 \(the first and the last frame\), not 1$"):
        frame_indices(np.arange(10.0), 1)


def test_float32_blobs_round_trip_within_float32_rounding():
    rng = np.random.default_rng(7)
    x = 0.05 + 0.1 * rng.standard_normal((40, 3, 57))  # (frames, 3, particles), m
    back = decode_f32(encode_f32(x))
    assert back.dtype == np.float32 and back.shape == x.shape
    assert np.array_equal(back, x.astype(np.float32))
    assert np.max(np.abs(back - x) / np.abs(x)) <= 1e-7  # float32: 2^-24 = 6.0e-8
    single = decode_f32(encode_f32(x[0], xor_rows=False))
    assert np.array_equal(single, x[0].astype(np.float32))


def test_still_frames_store_in_almost_nothing():
    # 300 frames of 1 000 particles at rest: the XOR of a frame with the one before is zero.
    x = np.random.default_rng(1).random((1, 3, 1000)).repeat(300, axis=0)
    raw = x.size * 4
    blob = encode_f32(x)
    assert len(blob["b64"]) * 3 / 4 < 0.02 * raw
    assert np.array_equal(decode_f32(blob), x.astype(np.float32))


# -- topology --------------------------------------------------------------------------------


def test_panel_tucks_from_the_crease_table_match_the_core(run2):
    kinds, tucks, nodes = _crease_table(run2)
    assert panel_tucks(run2.panels, kinds, tucks, nodes).tolist() == run2.panel_tuck.tolist()


def test_the_top_mesh_from_the_crease_table_matches_the_core(run2):
    kinds, tucks, nodes = _crease_table(run2)
    vertex_particles, faces, face_panel, vertex_tuck = top_mesh(run2.panels, kinds, tucks, nodes)
    assert vertex_particles == run2.top_vertex_particles.tolist()
    assert sorted(map(sorted, faces.tolist())) == sorted(map(sorted, run2.top_faces.tolist()))
    assert len(face_panel) == len(faces) and vertex_tuck == list(range(len(vertex_particles)))
    # 2 loops: 7 tucks (1 + 6), 6 top triangles with three tucks around them.
    assert (len(vertex_particles), len(faces)) == (7, 6)


# -- the page's data ---------------------------------------------------------------------------


def test_the_page_holds_the_run_in_float32(run2):
    v = of.view(run2, max_frames=50)
    d = page_data(v.html)
    assert len(v.frames) == len(d["time"]) <= 50
    assert d["time"][0] == run2.time[0] and d["time"][-1] == run2.time[-1]
    positions = decode_f32(d["positions"]).transpose(0, 2, 1)
    assert np.array_equal(positions, run2.positions[v.frames].astype(np.float32))
    assert d["panels"] == run2.panels.tolist() and d["particles"] == run2.positions.shape[1]
    assert v.modes == ["kind", "tuck", "y_dihedral", "gaussian"] and d["color_by"] == "kind"
    # Y-crease dihedrals as the run gives them (degrees), one column per Y crease.
    ys = [c for c, k in enumerate(run2.crease_kind) if k == "y"]
    y = d["fields"]["y_dihedral"]
    assert np.array_equal(decode_f32(y["values"]), run2.dihedral_deg[v.frames][:, ys].astype(np.float32))
    # The Gaussian curvature of the last frame is the core's of the top surface.
    g = decode_f32(d["fields"]["gaussian"]["values"])[-1]
    expect = run2.curvature(-1)["gaussian"]
    assert np.allclose(g, expect, rtol=1e-6, equal_nan=True)
    s = run2.summary["solver"]
    angle = run2.scene.tables["creases"]["neutral_angle_deg"]
    assert caption(v.html).splitlines() == [
        "2-loop Resch pattern, unfolding",
        f"triangular Resch pattern, 2 loops, top triangles 30 mm; Y creases' neutral angle {angle:.6g}°",
        "E 1.3 GPa, thickness 0.9 mm, crease stiffness 0.102 N·m/m/rad; damping 1.6 1/s, masses ×40000, "
        "explicit method, Δt 1 ms, contact auto, bars elastic",
        f"stop: rest at {s['sim_time']:.4g} s after {s['steps']} steps; energy balance error "
        f"{run2.balance_error:.2g}; final surface: {run2.summary['curvature']['class']}; 50 of {run2.frames} frames",
    ]


def test_the_energy_history_is_capped(run2):
    d = page_data(of.view(run2).html)
    n = len(run2.energy["time"])
    assert n > MAX_ENERGY_POINTS
    assert len(d["energy"]["time"]) == MAX_ENERGY_POINTS
    assert d["energy"]["time"][-1] == pytest.approx(run2.energy["time"][-1], rel=1e-6)
    names = [s["name"] for s in d["energy"]["series"]]
    assert names[:5] == ["released W_rel", "remaining", "kinetic", "damping work", "strain gained"]
    # The explicit method dissipates nothing numerically: no such curve.
    assert not np.any(run2.energy["numerical"]) and "numerical dissipation" not in names


def test_an_implicit_run_shows_its_numerical_dissipation_and_its_adaptive_step():
    # The paper's 1-loop unit to rest by backward Euler, contact off (the view's line names it);
    # its step starts at 1 ms and grows up to dt_max = 5 s.
    scene = paper_unit(
        loops=1, **{"solver.method": "implicit", "solver.dt_max": 5.0, "contact.mode": "off", "solver.t_end": 100.0}
    )
    result = of.run(scene, progress=False)
    e, s = result.energy, result.summary
    assert s["solver"]["method"] == "implicit" and s["energy"]["numerical"] > 0
    v = of.view(result)
    d = page_data(v.html)
    series = {x["name"]: x["values"] for x in d["energy"]["series"]}
    assert list(series)[-1] == "numerical dissipation"
    # Every sample (fewer than the cap), to the page's 6 significant digits (half a unit of
    # the 6th: 5e-6 relative).
    assert len(d["energy"]["time"]) == len(e["time"]) < MAX_ENERGY_POINTS
    assert np.allclose(series["numerical dissipation"], e["numerical"], rtol=5e-6, atol=0)
    # With it, the page's terms close the balance: released = kinetic + damping + numerical
    # + strain gained (+ ramp work, none here), to the run's balance error of the released.
    closed = np.array(series["kinetic"]) + series["damping work"] + np.array(series["numerical dissipation"]) + series["strain gained"]
    released = np.array(series["released W_rel"])
    assert np.max(np.abs(closed - released)) <= (s["energy"]["balance_error"] + 1e-5) * released.max()
    lines = caption(v.html).splitlines()
    assert "masses ×40000, implicit method, Δt 1 ms adapting up to dt_max 5 s, contact off, bars elastic" in lines[2]
    assert lines[3].startswith(f"stop: {s['solver']['stop_reason']} at {s['solver']['sim_time']:.4g} s after {s['solver']['steps']} steps")
    assert (
        f"energy balance error {s['energy']['balance_error']:.2g} (numerical dissipation {s['energy']['numerical']:.3g} J "
        f"of {s['energy']['released']:.3g} J released)"
    ) in lines[3]


def test_a_reference_shape_is_drawn_beside_the_run(run2):
    d = page_data(of.view(run2, reference=run2.flat_positions, reference_label="flat sheet").html)
    assert d["reference"]["label"] == "flat sheet"
    assert np.array_equal(decode_f32(d["reference"]["positions"]), run2.flat_positions.T.astype(np.float32))
    n = run2.positions.shape[1]
    with pytest.raises(ValueError, match=rf"^reference must be \({n}, 3\) positions in m, one per particle, not of shape \(3, {n}\)$"):
        of.view(run2, reference=run2.flat_positions.T)


def test_bad_colourings_are_refused_with_what_there_is(run2):
    with pytest.raises(ValueError, match=r"^color_by must be one of 'kind', 'tuck', 'y_dihedral', 'gaussian', not 'ring'$"):
        of.view(run2, color_by="ring")
    fold = of.run(of.Scene.simple_fold(**{"solver.t_end": 0.01}), progress=False)
    v = of.view(fold)
    assert v.modes == ["kind", "tuck"]
    with pytest.raises(ValueError, match=r"^color_by='gaussian' needs a top surface \(top triangles with a tuck on each side\), which this pattern has not; it offers 'kind', 'tuck'$"):
        of.view(fold, color_by="gaussian")


def test_jupyter_shows_the_page_in_an_iframe(run2, tmp_path):
    v = of.view(run2, max_frames=10)
    shown = v._repr_html_()
    m = re.match(r'<iframe srcdoc="([^"]*)"', shown)
    assert m is not None and html.unescape(m.group(1)) == v.html
    v.write_html(tmp_path / "run.html")
    assert (tmp_path / "run.html").read_text(encoding="utf-8") == v.html
    assert v.size_bytes == len(v.html.encode("utf-8"))


# -- front ends --------------------------------------------------------------------------------


def _scene_file(tmp_path, t_end):
    """The paper's 1-loop scene for `t_end` s, logging a frame every 0.05 s to run.mcap."""
    text = (ROOT / "examples" / "resch-1-paper.toml").read_text(encoding="utf-8")
    assert "t_end = 100.0\n" in text
    text = text.replace("t_end = 100.0\n", f"t_end = {t_end}\n")
    path = tmp_path / "scene.toml"
    path.write_text(text + '\n[output]\nmcap = "run.mcap"\nframe_interval = 0.05\n', encoding="utf-8")
    return of.Scene.load(path), path


def test_the_view_of_an_mcap_log_is_the_view_of_the_run(tmp_path):
    scene, _ = _scene_file(tmp_path, t_end=3.0)
    result = of.run(scene, progress=False, frame_interval=0.05)
    log = of.load_mcap(tmp_path / "run.mcap")
    live, logged = page_data(of.view(result).html), page_data(of.view(log).html)
    # Log time is whole nanoseconds.
    assert logged["time"] == pytest.approx(live["time"], abs=1e-9)
    assert logged["panel_tuck"] == live["panel_tuck"]
    assert np.array_equal(decode_f32(logged["positions"]), decode_f32(live["positions"]))
    assert np.array_equal(decode_f32(logged["fields"]["y_dihedral"]["values"]), decode_f32(live["fields"]["y_dihedral"]["values"]))


def test_python_m_origami_fpm_view_and_run_html(tmp_path):
    scene, path = _scene_file(tmp_path, t_end=1.0)
    env = dict(os.environ)
    done = subprocess.run(
        [sys.executable, "-m", "origami_fpm", "run", str(path), "--quiet", "--html", str(tmp_path / "run.html")],
        capture_output=True, text=True, env=env, cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    assert f"wrote {tmp_path / 'run.html'}" in done.stdout.splitlines()
    assert page_data((tmp_path / "run.html").read_text(encoding="utf-8"))["time"][-1] == pytest.approx(1.0)
    out = tmp_path / "log.html"
    done = subprocess.run(
        [sys.executable, "-m", "origami_fpm", "view", str(tmp_path / "run.mcap"), "-o", str(out), "--scene", str(path),
         "--color-by", "y_dihedral", "--max-frames", "8"],
        capture_output=True, text=True, env=env,
    )
    assert done.returncode == 0, done.stderr
    assert re.fullmatch(rf"wrote {re.escape(str(out))} \(8 of 21 frames, \d+\.\d MB\)\n", done.stdout)
    text = out.read_text(encoding="utf-8")
    assert page_data(text)["color_by"] == "y_dihedral"
    assert caption(text).splitlines()[1].startswith("triangular Resch pattern, 1 loops, top triangles 30 mm")
    done = subprocess.run(
        [sys.executable, "-m", "origami_fpm", "view", str(tmp_path / "run.mcap"), "-o", str(out), "--max-frames", "1"],
        capture_output=True, text=True, env=env,
    )
    assert (done.returncode, done.stderr) == (1, "error: max_frames must be at least 2 (the first and the last frame), not 1\n")


def test_the_view_of_a_log_the_cli_wrote(tmp_path, cli):
    _, path = _scene_file(tmp_path, t_end=1.0)
    done = subprocess.run([str(cli), "run", "--quiet", "--mcap", "cli.mcap", str(path)], capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "wrote cli.mcap" in done.stdout.splitlines() and not (tmp_path / "run.mcap").exists()
    done = subprocess.run(
        [sys.executable, "-m", "origami_fpm", "view", "cli.mcap", "-o", "cli.html"], capture_output=True, text=True, cwd=tmp_path
    )
    assert done.returncode == 0, done.stderr
    d = page_data((tmp_path / "cli.html").read_text(encoding="utf-8"))
    assert len(d["time"]) == 21 and d["time"][-1] == pytest.approx(1.0)
    # python -m origami_fpm run takes the same flag.
    done = subprocess.run(
        [sys.executable, "-m", "origami_fpm", "run", "--quiet", "--mcap", "py.mcap", str(path)], capture_output=True, text=True, cwd=tmp_path
    )
    assert done.returncode == 0, done.stderr
    assert "wrote py.mcap" in done.stdout.splitlines() and not (tmp_path / "run.mcap").exists()
    assert of.load_mcap(tmp_path / "py.mcap").frames == 21


# -- in a browser ------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def browser():
    if headless.chromium_paths() is None:
        if os.environ.get("CI") == "true":
            pytest.fail("chromium and chromedriver are missing: `make test` installs them with tools/install-chromium.sh")
        pytest.skip("chromium and chromedriver are not installed (tools/install-chromium.sh installs them)")
    b = headless.Browser()
    yield b
    b.close()


def test_the_page_draws_the_mesh_and_plays_it_in_chromium(browser, run2, tmp_path):
    page = tmp_path / "run2.html"
    v = of.view(run2, max_frames=60)
    v.write_html(page)
    seconds = browser.open(page)
    assert browser.script("return document.body.innerText").find(headless.WEBGL_FALLBACK) < 0
    assert browser.script("return document.querySelectorAll('#sheet canvas').length") > 0
    assert browser.script("return window.origamiView.frames") == len(v.frames)
    first = browser.screenshot("sheet")
    last_frame = len(v.frames) - 1
    browser.show(last_frame)
    last = browser.screenshot("sheet")
    # The folded start shows the top triangles' blue, the open end blue and amber tuck panels:
    # either way a good part of the plot is panel colour, not the white and grey of the axes.
    assert headless.coloured_fraction(first) > 0.02
    assert headless.coloured_fraction(last) > 0.05
    assert headless.changed_fraction(first, last) > 0.02
    # The page's clock shows the last frame's time: the frame and time the page holds, and the
    # clock's text (4 significant digits) read back as a number.
    assert browser.script("return window.origamiView.frame") == last_frame
    assert browser.script("return window.origamiView.time") == run2.time[v.frames[-1]]
    clock = re.fullmatch(r"t = (\S+) s  \(frame (\d+)/(\d+)\)", browser.script("return document.getElementById('clock').textContent"))
    assert clock is not None
    assert float(clock[1]) == pytest.approx(run2.time[-1], rel=5e-4)  # half a unit of the 4th digit
    assert (int(clock[2]), int(clock[3])) == (len(v.frames), len(v.frames))
    assert browser.errors() == []
    # Every colouring draws at the last frame, each repainting the panels of "kind" (the one the
    # page opened with). The least panel colour each leaves in the view: "kind" colours every
    # panel; "tuck" and "y_dihedral" the tuck panels, the top triangles grey; "gaussian" the
    # tuck panels and inner top triangles on a diverging scale, pale where the open sheet is
    # nearly flat, the boundary's tucks grey.
    least = {"kind": 0.10, "tuck": 0.04, "y_dihedral": 0.04, "gaussian": 0.02}
    assert v.modes == list(COLOUR_MODES) == list(least)
    shots = {}
    for mode in v.modes:
        browser.colour_by(mode)
        shots[mode] = browser.screenshot("sheet")
        assert browser.errors() == [], mode
        print(f"\n{mode}: coloured {headless.coloured_fraction(shots[mode]):.3f}, "
              f"changed from kind {headless.changed_fraction(shots['kind'], shots[mode]):.3f}")
    for mode, shot in shots.items():
        assert headless.coloured_fraction(shot) > least[mode], mode
        if mode != "kind":
            assert headless.changed_fraction(shots["kind"], shot) > 0.05, mode
    assert "Gaussian curvature" in browser.script("return document.getElementById('legend').textContent")
    print(f"\nview page opened in {seconds:.2f} s ({v.size_bytes / 1e6:.1f} MB)")
