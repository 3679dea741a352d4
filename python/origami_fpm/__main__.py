"""``python -m origami_fpm run SCENE.toml [--summary OUT.json] [--state OUT.json]``: the CLI's
``run``, from Python. Outputs are written to a temporary name and renamed."""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
from typing import List, Optional

from .errors import OrigamiError, UnstableError
from .runner import Result, run
from .scene import Scene


def _write_atomic(path: str, text: str) -> None:
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".tmp-", suffix=os.path.basename(path))
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _outputs(result: Result, args: argparse.Namespace) -> None:
    if args.summary:
        _write_atomic(args.summary, json.dumps(result.summary, indent=2))
    if args.state:
        _write_atomic(args.state, json.dumps(result.state_dict()))
    s, e = result.summary["solver"], result.summary["energy"]
    print(
        f"stopped: {s['stop_reason']} after {s['steps']} steps, t = {s['sim_time']:.4f} s simulated, "
        f"{s['wall_time_s']:.2f} s wall; balance error {e['balance_error']:.3e}"
    )


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m origami_fpm", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run", help="run a scene to rest or t_end")
    p.add_argument("scene", help="scene file (TOML)")
    p.add_argument("--summary", help="write the JSON summary here")
    p.add_argument("--state", help="write the final state (positions, panels) as JSON here")
    p.add_argument("--threads", type=int, help="worker threads (0 = all cores)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    try:
        scene = Scene.load(args.scene)
        if args.threads is not None:
            scene = scene.with_(**{"solver.threads": args.threads})
        try:
            result = run(scene, progress=False if args.quiet else None)
        except UnstableError as err:
            if err.result is not None:
                _outputs(err.result, args)
            raise
        _outputs(result, args)
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130
    except (OrigamiError, OSError) as err:
        print(f"error: {err}".replace("\n", " "), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
