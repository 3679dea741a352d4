"""The design examples' figures: runs a design file through ``origami_fpm.design`` and draws
it with ``plot.design`` (target and achieved surfaces, the error map, the history).

    python examples/design/figures.py examples/design/dome.toml docs/figures/design-dome-4.png
"""

import sys
import tomllib
from pathlib import Path

import origami_fpm as of
from origami_fpm import plot


def main(design_file: str, figure: str) -> None:
    path = Path(design_file)
    spec = tomllib.loads(path.read_text())
    target = dict(spec["target"])
    if "file" in target:
        target["file"] = str(path.parent / target["file"])
    options = dict(spec.get("design", {}))
    if "bounds_deg" in options:
        options["bounds_deg"] = tuple(options["bounds_deg"])
    d = of.design(str(path.parent / spec["scene"]), target, progress=False, **options)
    r = d.report
    v = r["verification"]
    verified = f", verified {100 * v['rms_relative']:.3f}%" if v else ""
    title = f"{path.name}: {r['target']}; RMS {100 * r['fit']['rms_relative']:.3f}% of the radius{verified}"
    plot.design(d, title=title).savefig(figure, dpi=110)
    print(f"wrote {figure} ({r['forward']['solves']} forward solves, {r['wall_time_s']:.1f} s)")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
