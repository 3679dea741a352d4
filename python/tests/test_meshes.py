"""Meshes written by the CLI read back with meshio (ParaView's and PyVista's reader)."""

from __future__ import annotations

import subprocess

import pytest

from conftest import ROOT

meshio = pytest.importorskip("meshio")


def test_vtk_of_the_3_loop_final_state_reads_back_with_its_fields(tmp_path, cli):
    scene = tmp_path / "r3.toml"
    text = (ROOT / "examples" / "resch-3-paper.toml").read_text().replace("t_end = 60.0", "t_end = 5.0")
    scene.write_text(text)
    vtk, obj = tmp_path / "final.vtk", tmp_path / "final.obj"
    subprocess.run([str(cli), "run", "--quiet", "--vtk", str(vtk), "--obj", str(obj), str(scene)], check=True)
    m = meshio.read(vtk)
    assert m.points.shape == (109, 3)
    assert [c.type for c in m.cells] == ["triangle"] and m.cells[0].data.shape == (168, 3)
    assert set(m.point_data) >= {"gaussian_curvature", "mean_curvature"}
    kinds = m.cell_data["panel_kind"][0].reshape(-1)
    assert kinds.shape == (168,) and int(kinds.sum()) == 19 * 6  # six panels per tuck
    o = meshio.read(obj)
    assert o.points.shape == (109, 3) and o.cells[0].data.shape == (168, 3)
