"""Runs the benchmarks and writes docs/results/benchmarks.md (``make bench``).

Builds the criterion benchmarks (benches/) and the CLI of this tree and, with ``--baseline
COMMIT``, of that commit too: a ``git worktree`` of it under ``target/ab/<commit>/src`` with this
tree's benches/ copied over its own, built into its own target directory
(``target/ab/<commit>/target``). Then it runs, alternating the two builds so that both see the
same machine state:

* every case of the step benchmark, one process per case: baseline, new, then the next case,
  for ``--rounds`` rounds; and the MCAP benchmark the same way;
* whole runs of the 8-loop paper scene (examples/resch-3-paper.toml with loops = 8) to rest,
  with contact ``auto`` and ``off``, on 1 thread and on 2, from the CLI's summary (steps and
  wall time of the run loop).

Raw results go to ``out/bench/`` (criterion's folders per build and round, ``runs.json``,
``meta.json``); benches/report.py turns them into the page. Standard library only.

    python3 benches/bench.py [--baseline COMMIT] [--rounds 3] [--quick] [--bench-args ARGS]
                             [--filter REGEX] [--no-runs] [--out docs/results/benchmarks.md]
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import re
import shlex
import shutil
import subprocess
import sys
from typing import Dict, List, Optional

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benches"))
import report  # noqa: E402

# criterion's arguments when none are given: 20 samples after 1 s of warm-up, 3 s of measurement
# per case and round; `--quick`: 10 samples, 0.5 s and 1 s, one round.
DEFAULT_ARGS = "--sample-size 20 --warm-up-time 1 --measurement-time 3"
QUICK_ARGS = "--sample-size 10 --warm-up-time 0.5 --measurement-time 1"

# The whole runs: (contact mode, threads).
RUNS = [("auto", 1), ("off", 1), ("auto", 2), ("off", 2)]


class Build:
    """One side of the comparison: its source tree, target directory and built programs."""

    def __init__(self, name: str, src: pathlib.Path, target: pathlib.Path) -> None:
        self.name = name
        self.src = src
        self.target = target
        self.benches: Dict[str, pathlib.Path] = {}
        self.cli = target / "release" / "origami-fpm"

    def env(self) -> Dict[str, str]:
        return dict(os.environ, CARGO_TARGET_DIR=str(self.target))

    def build(self) -> None:
        """The bench executables (cargo's JSON messages name them) and the release CLI."""
        print(f"[{self.name}] building in {self.src}", flush=True)
        out = subprocess.run(
            ["cargo", "bench", "-p", "origami-fpm-bench", "--no-run", "--message-format=json"],
            cwd=self.src, env=self.env(), check=True, stdout=subprocess.PIPE, text=True,
        ).stdout
        for line in out.splitlines():
            if not line.startswith("{"):
                continue
            msg = json.loads(line)
            if msg.get("reason") == "compiler-artifact" and msg.get("executable") and "bench" in msg["target"]["kind"]:
                self.benches[msg["target"]["name"]] = pathlib.Path(msg["executable"])
        subprocess.run(["cargo", "build", "--release", "-p", "origami-fpm-cli"], cwd=self.src, env=self.env(), check=True)

    def cases(self, bench: str) -> List[str]:
        """The benchmark ids of one bench executable (`--list`)."""
        out = subprocess.run([str(self.benches[bench]), "--bench", "--list"], check=True, stdout=subprocess.PIPE, text=True).stdout
        return [line.rsplit(": ", 1)[0] for line in out.splitlines() if line.endswith(": benchmark")]


def baseline_build(commit: str) -> Build:
    """A worktree of ``commit`` with this tree's benches/, and its own target directory."""
    full = subprocess.run(["git", "rev-parse", "--verify", commit + "^{commit}"], cwd=ROOT, check=True,
                          stdout=subprocess.PIPE, text=True).stdout.strip()
    home = ROOT / "target" / "ab" / full
    src = home / "src"
    if not (src / ".git").exists():
        home.mkdir(parents=True, exist_ok=True)
        subprocess.run(["git", "worktree", "add", "--detach", str(src), full], cwd=ROOT, check=True)
    shutil.rmtree(src / "benches")
    shutil.copytree(ROOT / "benches", src / "benches", ignore=shutil.ignore_patterns("__pycache__"))
    return Build("baseline", src, home / "target")


def run_case(build: Build, bench: str, case: str, home: pathlib.Path, args: List[str]) -> None:
    """One criterion case of one build, its results under ``home`` (CRITERION_HOME)."""
    print(f"[{build.name}] {case}", flush=True)
    env = dict(os.environ, CRITERION_HOME=str(home))
    subprocess.run([str(build.benches[bench]), "--bench", "^" + re.escape(case) + "$", *args],
                   env=env, check=True, stdout=subprocess.DEVNULL)


def scene_text(contact: str, threads: int) -> str:
    """examples/resch-3-paper.toml with 8 loops, the given contact mode and thread count."""
    text = (ROOT / "examples" / "resch-3-paper.toml").read_text()
    for pattern, value in ((r"^loops = \d+", "loops = 8"), (r'^mode = "\w+"', f'mode = "{contact}"'),
                           (r"^threads = \d+", f"threads = {threads}")):
        text, n = re.subn(pattern, value, text, count=1, flags=re.M)
        if n != 1:
            raise SystemExit(f"error: examples/resch-3-paper.toml has no line matching {pattern!r}")
    return text


def whole_run(build: Build, contact: str, threads: int, out: pathlib.Path) -> Dict[str, object]:
    """The 8-loop paper scene run to rest by a build's CLI: steps, wall time, stop reason."""
    scene = out / f"resch-8-paper-contact-{contact}-{threads}-threads.toml"
    scene.write_text(scene_text(contact, threads))
    summary = out / f"{build.name}-contact-{contact}-{threads}-threads.json"
    print(f"[{build.name}] whole run: contact {contact}, {threads} thread(s)", flush=True)
    subprocess.run([str(build.cli), "run", str(scene), "--summary", str(summary)], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    s = json.loads(summary.read_text())
    # The run's figures sit in the summary's `solver` table, or at its top level in older builds.
    s = s.get("solver", s)
    return {"build": build.name, "contact": contact, "threads": threads, "steps": s["steps"],
            "wall_time_s": s["wall_time_s"], "sim_time": s.get("sim_time"), "stop_reason": s.get("stop_reason")}


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--baseline", default="", help="a commit to compare with (built side by side)")
    parser.add_argument("--rounds", type=int, default=None, help="rounds of every case (3; 1 with --quick)")
    parser.add_argument("--quick", action="store_true", help="short criterion settings, one round, whole runs on 2 threads only")
    parser.add_argument("--bench-args", default="", help=f"criterion's arguments (default: {DEFAULT_ARGS})")
    parser.add_argument("--filter", default="", help="only the benchmark cases whose id matches this regex")
    parser.add_argument("--no-runs", action="store_true", help="skip the whole runs to rest")
    parser.add_argument("--results", default="out/bench", help="where the raw results go")
    parser.add_argument("--out", default="docs/results/benchmarks.md", help="the page to write")
    args = parser.parse_args(argv)
    rounds = args.rounds or (1 if args.quick else 3)
    bench_args = args.bench_args.strip() or (QUICK_ARGS if args.quick else DEFAULT_ARGS)
    results = (ROOT / args.results).resolve()
    if results.exists():
        shutil.rmtree(results)
    results.mkdir(parents=True)

    # The commit the figures belong to, taken before the runs: the page may be written later.
    revision = report.commit()
    new = Build("new", ROOT, pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")).resolve())
    builds = [baseline_build(args.baseline), new] if args.baseline else [new]
    for b in builds:
        b.build()

    criterion_args = shlex.split(bench_args)
    for bench in ("step", "mcap"):
        cases = [c for c in new.cases(bench) if re.search(args.filter, c)]
        for b in builds[:-1]:
            theirs = set(b.cases(bench))
            cases = [c for c in cases if c in theirs]
        for r in range(1, rounds + 1):
            for case in cases:
                for b in builds:
                    run_case(b, bench, case, results / b.name / f"round-{r}", criterion_args)

    runs: List[Dict[str, object]] = []
    if not args.no_runs:
        for contact, threads in RUNS:
            if args.quick and threads == 1:
                continue
            for b in builds:
                runs.append(whole_run(b, contact, threads, results))
    (results / "runs.json").write_text(json.dumps(runs, indent=1))

    meta = {"commit": revision, "rounds": rounds, "bench_args": bench_args, "quick": args.quick,
            "baseline": args.baseline, "baseline_commit": report.short_commit(args.baseline) if args.baseline else "",
            "command": "make bench" + (f" BASELINE={args.baseline}" if args.baseline else "")
            + (" QUICK=1" if args.quick else "") + (f" ROUNDS={args.rounds}" if args.rounds else "") + (f' BENCH_ARGS="{args.bench_args}"' if args.bench_args.strip() else "")
            + (f' BENCH_FILTER="{args.filter}"' if args.filter else "")}
    (results / "meta.json").write_text(json.dumps(meta, indent=1))
    return report.main(["--results", str(results), "--out", args.out])


if __name__ == "__main__":
    sys.exit(main())
