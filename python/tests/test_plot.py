"""Plots render to PNG without a display."""

from __future__ import annotations

import pytest

import origami_fpm as of
from conftest import paper_unit

pytest.importorskip("matplotlib")
from origami_fpm import plot  # noqa: E402

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def result():
    return of.run(paper_unit(), progress=False)


@pytest.mark.parametrize("name", ["shape", "shape_by_tuck", "energy", "dihedrals", "crease_pattern", "curvature_map"])
def test_figures_render_to_png(result, tmp_path, name):
    fig = {
        "shape": lambda: plot.shape(result),
        "shape_by_tuck": lambda: plot.shape(result, frame=len(result.time) // 2, color_by="tuck"),
        "energy": lambda: plot.energy(result),
        "dihedrals": lambda: plot.dihedrals(result, kind="y"),
        "crease_pattern": lambda: plot.crease_pattern(result),
        "curvature_map": lambda: plot.curvature_map(of.run(paper_unit(loops=3), progress=False)),
    }[name]()
    path = tmp_path / f"{name}.png"
    fig.savefig(path, dpi=60)
    data = path.read_bytes()
    assert data[:8] == PNG and len(data) > 5000


def test_bad_plot_arguments_raise(result):
    with pytest.raises(ValueError):
        plot.shape(result, color_by="colour")
    with pytest.raises(ValueError):
        plot.dihedrals(result, kind="fold")
