"""``python -m origami_fpm run|check|pattern|view``: the CLI's commands, from Python, and the view.

* ``run SCENE.toml [--summary OUT.json] [--state OUT.json] ... [--mcap LOG] [--html OUT.html]``: runs a scene;
  the output files are written by the core, as the CLI writes them; ``--html`` also writes the
  run's interactive 3D view.
* ``check SCENE.toml [--json]``: validates a scene and prints its model sizes, time step and
  critical step, as ``origami-fpm check`` prints them.
* ``pattern resch --loops N [--side M] [--svg OUT.svg] [--fold OUT.fold]``: writes a Resch
  crease pattern.
* ``view RUN.mcap -o OUT.html [--scene SCENE.toml] [--color-by MODE] [--max-frames N]``: the
  interactive 3D view of a run's MCAP log (``[output] mcap`` of the scene; the ``mcap`` extra).

An error exits with status 1 and one line on stderr.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import List, Optional

from . import _core
from .errors import OrigamiError, UnstableError
from .mcap_io import load_mcap
from .runner import Result, run
from .scene import Scene
from .view import COLOUR_MODES, MAX_FRAMES, view


def _report(result: Result, written: List[str]) -> None:
    """Prints what ``origami-fpm run`` prints of a finished run: warnings on stderr, the
    report's lines, and one ``wrote`` line per file."""
    for warning in result.summary["warnings"]:
        print(f"warning: {warning}", file=sys.stderr)
    for line in result.report:
        print(line)
    for path in written:
        print(f"wrote {path}")


def _run(args: argparse.Namespace) -> int:
    scene = Scene.load(args.scene)
    if args.threads is not None:
        scene = scene.with_(**{"solver.threads": args.threads})
    if args.mcap is not None:
        scene = scene.with_(**{"output.mcap": args.mcap})
    outputs = [args.summary, args.state, args.fold, args.obj, args.vtk, scene.tables["output"]["mcap"], args.html]
    written = [str(path) for path in outputs if path is not None]
    try:
        result: Result = run(
            scene,
            progress=False if args.quiet else None,
            summary=args.summary,
            state=args.state,
            fold=args.fold,
            obj=args.obj,
            vtk=args.vtk,
        )
    except UnstableError as err:
        if err.result is not None:
            # The view of the run up to its last good sample, like the other files.
            if args.html is not None and err.result.frames > 0:
                view(err.result).write_html(args.html)
            _report(err.result, written)
        raise
    if args.html is not None:
        view(result).write_html(args.html)
    _report(result, written)
    return 130 if result.stop_reason == "interrupted" else 0


def _check(args: argparse.Namespace) -> int:
    scene = Scene.load(args.scene)
    c = scene.check()
    for warning in c["warnings"]:
        print(f"warning: {warning}", file=sys.stderr)
    if args.json:
        record = {k: v for k, v in c.items() if k != "warnings"}
        print(json.dumps(record, indent=2))
    else:
        print("\n".join(_core.check_text(scene.tables)))
    return 0


def _pattern(args: argparse.Namespace) -> int:
    if args.svg is None and args.fold is None:
        raise OrigamiError("pattern resch: give --svg OUT.svg and/or --fold OUT.fold")
    counts = _core.resch_pattern(args.loops, args.side, svg=args.svg, fold=args.fold)
    if args.svg is not None:
        print(f"wrote {args.svg} ({counts['tucks']} tucks, {counts['creases']} creases)")
    if args.fold is not None:
        print(f"wrote {args.fold} (FOLD 1.2)")
    return 0


def _view(args: argparse.Namespace) -> int:
    log = load_mcap(args.log)
    scene = Scene.load(args.scene) if args.scene is not None else None
    v = view(log, color_by=args.color_by, max_frames=args.max_frames, scene=scene)
    v.write_html(args.out)
    print(f"wrote {args.out} ({len(v.frames)} of {log.frames} frames, {v.size_bytes / 1e6:.1f} MB)")
    return 0


def _count(text: str) -> int:
    """A whole number >= 0 (argparse type)."""
    try:
        n = int(text)
    except ValueError:
        n = -1
    if n < 0:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number >= 0")
    return n


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m origami_fpm", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("run", help="run a scene to rest or t_end")
    p.add_argument("scene", help="scene file (TOML)")
    p.add_argument("--summary", help="write the JSON summary here")
    p.add_argument("--state", help="write the final state (positions, panels) as JSON here")
    p.add_argument("--fold", help="write the pattern with its start and final states here (FOLD 1.2)")
    p.add_argument("--obj", help="write the final shape here (Wavefront OBJ)")
    p.add_argument("--vtk", help="write the final shape here (legacy VTK, panel kinds and curvature)")
    p.add_argument("--mcap", help="log the run's frames as MCAP here (instead of the scene's output.mcap)")
    p.add_argument("--html", help="write the run's interactive 3D view here (HTML)")
    p.add_argument("--threads", type=_count, help="worker threads (0 = all cores)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(action=_run)

    c = sub.add_parser("check", help="validate a scene; print model sizes and the critical time step")
    c.add_argument("scene", help="scene file (TOML)")
    c.add_argument("--json", action="store_true", help="print JSON instead of text")
    c.set_defaults(action=_check)

    g = sub.add_parser("pattern", help="generate a crease pattern")
    kinds = g.add_subparsers(dest="kind", required=True)
    r = kinds.add_parser("resch", help="the triangular Resch pattern")
    r.add_argument("--loops", type=_count, required=True, help="number of loops (>= 1)")
    r.add_argument("--side", type=float, default=0.03, help="top-triangle side, m (default 0.03)")
    r.add_argument("--svg", help="write the crease pattern as SVG here")
    r.add_argument("--fold", help="write the crease pattern and its fully folded state as FOLD 1.2 here")
    r.set_defaults(action=_pattern)

    v = sub.add_parser("view", help="write the interactive 3D view of a run's MCAP log (HTML)")
    v.add_argument("log", help="the run's MCAP log ([output] mcap of its scene)")
    v.add_argument("-o", "--out", required=True, help="write the HTML page here")
    v.add_argument("--scene", help="the run's scene file, for the caption's parameters")
    v.add_argument("--color-by", choices=COLOUR_MODES, default="kind", help="the colouring the page opens with")
    v.add_argument("--max-frames", type=_count, default=MAX_FRAMES, help=f"most frames kept (default {MAX_FRAMES})")
    v.set_defaults(action=_view)
    return parser


def main(argv: Optional[List[str]] = None) -> int:
    """Parses ``argv`` (default: the command line), runs the command and returns the exit
    status: 0, 1 with one line on stderr for an error, 130 when interrupted."""
    args = _parser().parse_args(argv)
    try:
        code: int = args.action(args)
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130
    except (OrigamiError, OSError, ValueError) as err:
        print(f"error: {err}".replace("\n", " "), file=sys.stderr)
        return 1
    return code


if __name__ == "__main__":
    sys.exit(main())
