"""The paper's 3-loop Fig. 6 run from Python, with pictures.

    python examples/python/unfold.py OUT_DIR

writes OUT_DIR/resch-3-shape.png (the unfolded shape, panels coloured by tuck),
OUT_DIR/resch-3-energy.png (Fig. 4-style energy histories), OUT_DIR/resch-3-dihedrals.png
(Y-crease dihedrals by ring) and OUT_DIR/resch-3-view.html (the unfolding in 3D, to open in a
browser). docs/figures/resch-3-{shape,energy,dihedrals}.png are this script's pictures; the
README's screenshot of the view, docs/figures/resch-3-view.png, is taken by `make view-check`
(tools/view_check.py) in headless Chromium.
"""

import pathlib
import sys

import origami_fpm as of
from origami_fpm import plot

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "out")
out.mkdir(parents=True, exist_ok=True)
scene = of.Scene.load(pathlib.Path(__file__).parents[1] / "resch-3-paper.toml")
result = of.run(scene, frame_interval=0.5)
s = result.summary["solver"]
print(f"{s['stop_reason']} after {s['steps']} steps ({s['wall_time_s']:.2f} s); balance error {result.balance_error:.2e}")
plot.shape(result, color_by="tuck", title="3-loop Resch, paper's regime, final shape").savefig(out / "resch-3-shape.png", dpi=110)
plot.energy(result).savefig(out / "resch-3-energy.png", dpi=110)
plot.dihedrals(result, kind="y").savefig(out / "resch-3-dihedrals.png", dpi=110)
print(f"wrote {out}/resch-3-{{shape,energy,dihedrals}}.png")
of.view(result).write_html(out / "resch-3-view.html")
print(f"wrote {out}/resch-3-view.html (open it in a browser: play, scrub, orbit)")
