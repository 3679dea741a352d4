"""Writes docs/results/benchmarks.md from the raw results benches/bench.py leaves in out/bench/.

Reads ``meta.json`` (command, the commit measured, rounds, criterion's arguments, the baseline), ``runs.json`` (the
whole runs to rest) and, per build (``new``, ``baseline``) and round, criterion's last result of
every case (``<build>/round-<r>/<group>/<case>/new/{benchmark,estimates,sample}.json``). A case's
figure is the median over the rounds of criterion's mean. The page starts with the command, the
date, the commit and the machine. Standard library only.

    python3 benches/report.py [--results out/bench] [--out docs/results/benchmarks.md]
"""

from __future__ import annotations

import argparse
import datetime
import json
import pathlib
import re
import statistics
import subprocess
import sys
from typing import Dict, List, Optional, Tuple

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "tools"))
from provenance import commit, machine  # noqa: E402

# Steps in one window of the step benchmark (benches/step.rs, `WINDOW`).
WINDOW = 1000


def short_commit(rev: str) -> str:
    """``rev`` as a 12-digit commit hash (``rev`` itself when git does not know it)."""
    out = subprocess.run(["git", "rev-parse", "--short=12", "--verify", rev + "^{commit}"], capture_output=True, text=True)
    return out.stdout.strip() or rev


class Round:
    """One case's result in one round: criterion's mean and 95% interval (s), the steps it timed."""

    def __init__(self, folder: pathlib.Path) -> None:
        meta = json.loads((folder / "benchmark.json").read_text())
        estimates = json.loads((folder / "estimates.json").read_text())
        self.group = str(meta["group_id"])
        self.name = "/".join(str(meta[k]) for k in ("function_id", "value_str") if meta.get(k))
        mean = estimates["mean"]
        # criterion reports nanoseconds.
        self.mean = float(mean["point_estimate"]) * 1e-9
        self.low = float(mean["confidence_interval"]["lower_bound"]) * 1e-9
        self.high = float(mean["confidence_interval"]["upper_bound"]) * 1e-9
        throughput = meta.get("throughput")
        self.elements: Optional[int] = None
        if isinstance(throughput, dict) and "Elements" in throughput:
            self.elements = int(throughput["Elements"])
        sample = folder / "sample.json"
        self.iterations = int(sum(json.loads(sample.read_text())["iters"])) if sample.exists() else 0


class Case:
    """One case of one build over the rounds."""

    def __init__(self, rounds: List[Round]) -> None:
        self.rounds = rounds
        self.group = rounds[0].group
        self.name = rounds[0].name
        self.elements = rounds[0].elements
        self.median = statistics.median(r.mean for r in rounds)
        self.least = min(r.mean for r in rounds)
        self.most = max(r.mean for r in rounds)
        self.iterations = min(r.iterations for r in rounds)


def collect(build: pathlib.Path) -> Dict[Tuple[str, str], Case]:
    """Every case of one build's rounds, by (group, name)."""
    by_case: Dict[Tuple[str, str], List[Round]] = {}
    for folder in sorted(build.glob("round-*/**/new")):
        if (folder / "estimates.json").exists():
            r = Round(folder)
            by_case.setdefault((r.group, r.name), []).append(r)
    return {key: Case(rounds) for key, rounds in by_case.items()}


def duration(seconds: float) -> str:
    """A time with three significant digits in the unit that suits it."""
    for unit, scale in (("s", 1.0), ("ms", 1e-3), ("µs", 1e-6), ("ns", 1e-9)):
        if seconds >= scale or unit == "ns":
            return f"{seconds / scale:.3g} {unit}"
    return f"{seconds:.3g} s"


def step_key(name: str) -> Tuple[int, int, int, str]:
    """Sort key of a step case: the paper's regime after the physical masses, loops, label, threads."""
    m = re.match(r"(\d+)-loop/(\d+)-threads/(.*)", name)
    if not m:
        return (0, 0, 0, name)
    return (int("paper" in m.group(3)), int(m.group(1)), int(m.group(2)), m.group(3))


def spread(c: Case) -> str:
    """The rounds' range, or criterion's 95% interval with one round."""
    if len(c.rounds) > 1:
        return f"{duration(c.least)} – {duration(c.most)}"
    return f"{duration(c.rounds[0].low)} – {duration(c.rounds[0].high)}"


def partial(c: Case) -> str:
    """A mark on a step case whose timed steps do not fill one window."""
    return " ¹" if c.iterations and c.iterations < WINDOW else ""


def ratio(a: Optional[Case], b: Optional[Case]) -> str:
    return f"{a.median / b.median:.2f}×" if a is not None and b is not None else ""


def pairs(names: List[str]) -> List[Tuple[str, str]]:
    """(with contact, without) for every window measured both ways."""
    out = []
    for name in names:
        for with_contact, without in (("/paper-contact-1ms", "/paper-elastic-1ms"), ("/contact", "/no-contact")):
            if with_contact in name and name.replace(with_contact, without) in names:
                out.append((name, name.replace(with_contact, without)))
    return out


def step_section(new: Dict[str, Case], base: Optional[Dict[str, Case]], meta: Dict[str, object]) -> List[str]:
    names = sorted(new, key=step_key)
    lines = [
        "## One time step (`benches/step.rs`)",
        "",
        "Each case steps the Resch pattern from a snapshot at the start of a window of 1000 steps",
        "and goes back to it at the window's end, so every sample measures the same phase of the",
        "unfolding. `no-contact`/`contact`: physical masses, Δt = 5 µs, window from 1 to 6 ms;",
        "`paper-…`: the paper's regime (masses ×4e4), elastic bars at 1 ms or rigid bars at 20 ms,",
        "from the start or from the time after `@`, for 1 s. `N-threads`: a rayon pool of N.",
        "Elements are bars + creases.",
        "",
    ]
    head = "| case | elements | step | range | per element |"
    rule = "|---|---|---|---|---|"
    if base is not None:
        head += " baseline | new / baseline |"
        rule += "---|---|"
    lines += [head, rule]
    for name in names:
        c = new[name]
        per = duration(c.median / c.elements) if c.elements else ""
        row = f"| `{name}` | {c.elements or ''} | {duration(c.median)}{partial(c)} | {spread(c)} | {per} |"
        if base is not None:
            b = base.get(name)
            row += f" {duration(b.median) + partial(b) if b else ''} | {ratio(c, b)} |"
        lines.append(row)
    if any(partial(c) for c in list(new.values()) + list((base or {}).values())):
        lines += ["", "¹ The steps criterion timed (in the round that timed fewest) cover less than one window:",
                  "the figure is the mean over part of it. A longer `--measurement-time` covers it."]

    lines += ratio_table(
        "What contact costs",
        "The same window with contact (`auto`) against without, per step.",
        ("with contact", "without"),
        pairs(names),
        new,
        base,
    )
    threads = [(n, n.replace("/2-threads/", "/1-threads/")) for n in names
               if "/2-threads/" in n and n.replace("/2-threads/", "/1-threads/") in new]
    lines += ratio_table(
        "What the second thread buys",
        "The step on a pool of 2 threads against a pool of 1 (below 1: faster on 2).",
        ("2 threads", "1 thread"),
        threads,
        new,
        base,
    )
    return lines


def ratio_table(title: str, intro: str, columns: Tuple[str, str], cases: List[Tuple[str, str]],
                new: Dict[str, Case], base: Optional[Dict[str, Case]]) -> List[str]:
    """A section comparing each pair (a, b) of ``cases`` by the ratio a / b, with the baseline's
    ratio beside it when there is a baseline; nothing when there are no pairs."""
    if not cases:
        return []
    lines = ["", f"### {title}", "", intro, ""]
    head, rule = f"| case | {columns[0]} | {columns[1]} | ratio |", "|---|---|---|---|"
    if base is not None:
        head += " baseline ratio |"
        rule += "---|"
    lines += [head, rule]
    for a, b in cases:
        row = f"| `{a}` | {duration(new[a].median)} | {duration(new[b].median)} | {ratio(new[a], new[b])} |"
        if base is not None:
            row += f" {ratio(base.get(a), base.get(b))} |"
        lines.append(row)
    return lines


def other_section(group: str, new: Dict[str, Case], base: Optional[Dict[str, Case]]) -> List[str]:
    lines = [f"## `{group}`", ""]
    if group.startswith("run-3-loop-paper"):
        lines += [
            "What MCAP logging costs a run (`benches/mcap.rs`): 3 loops in the paper's regime for",
            "20 s simulated, on 1 thread, without a log and with 60 frames per simulated second.",
            "",
        ]
    head, rule = "| case | run | range |", "|---|---|---|"
    if base is not None:
        head += " baseline | new / baseline |"
        rule += "---|---|"
    lines += [head, rule]
    for name in sorted(new):
        c = new[name]
        row = f"| `{name}` | {duration(c.median)} | {spread(c)} |"
        if base is not None:
            row += f" {duration(base[name].median) if name in base else ''} | {ratio(c, base.get(name))} |"
        lines.append(row)
    if "no-log" in new and "mcap-60-frames-per-s" in new:
        log, bare = new["mcap-60-frames-per-s"], new["no-log"]
        extra = log.median / bare.median - 1.0
        lo = min(r.low for r in log.rounds) if len(log.rounds) == 1 else log.least
        hi = max(r.high for r in log.rounds) if len(log.rounds) == 1 else log.most
        blo = min(r.low for r in bare.rounds) if len(bare.rounds) == 1 else bare.least
        bhi = max(r.high for r in bare.rounds) if len(bare.rounds) == 1 else bare.most
        if lo <= bhi and blo <= hi:
            lines += ["", f"The log's cost is within this measurement's noise ({extra * 100:+.1f}%, the two "
                      "ranges overlap)."]
        else:
            lines += ["", f"The log costs {extra * 100:+.1f}% of the run."]
    return lines


def runs_section(runs: List[Dict[str, object]], has_base: bool) -> List[str]:
    if not runs:
        return []

    def per_step(r: Dict[str, object]) -> float:
        return float(r["wall_time_s"]) / max(int(r["steps"]), 1)  # type: ignore[arg-type]

    def find(build: str, contact: str, threads: int) -> Optional[Dict[str, object]]:
        for r in runs:
            if r["build"] == build and r["contact"] == contact and r["threads"] == threads:
                return r
        return None

    lines = [
        "## The 8-loop paper scene to rest (`origami-fpm run`)",
        "",
        "examples/resch-3-paper.toml with `loops = 8`, run to rest or its `t_end` (60 s) by the",
        "release CLI with contact `auto` and `off`, on 1 thread and on 2 (`solver.threads`): steps",
        "and the wall time of the run loop from the run's summary (`steps`, `wall_time_s`), one run",
        "each, the builds in alternation.",
        "",
    ]
    head = "| contact | threads | stop | steps | wall time | per step |"
    rule = "|---|---|---|---|---|---|"
    if has_base:
        head += " baseline per step | new / baseline |"
        rule += "---|---|"
    lines += [head, rule]
    configs = sorted({(str(r["contact"]), int(r["threads"])) for r in runs}, key=lambda k: (k[1], k[0]))  # type: ignore[arg-type]
    for contact, threads in configs:
        r = find("new", contact, threads)
        if r is None:
            continue
        row = (f"| {contact} | {threads} | {r['stop_reason']} at {float(r['sim_time'] or 0):.1f} s | {r['steps']} | "  # type: ignore[arg-type]
               f"{float(r['wall_time_s']):.1f} s | {duration(per_step(r))} |")  # type: ignore[arg-type]
        if has_base:
            b = find("baseline", contact, threads)
            row += f" {duration(per_step(b)) if b else ''} | {f'{per_step(r) / per_step(b):.2f}×' if b else ''} |"
        lines.append(row)

    builds = ["new", "baseline"] if has_base else ["new"]
    lines += ["", "Contact `auto` against `off`, and 2 threads against 1, per step:", ""]
    lines += ["| ratio | " + " | ".join(builds) + " |", "|---|" + "---|" * len(builds)]
    for threads in (1, 2):
        cells = []
        for build in builds:
            a, o = find(build, "auto", threads), find(build, "off", threads)
            cells.append(f"{per_step(a) / per_step(o):.2f}×" if a and o else "")
        lines.append(f"| contact / off, {threads} thread{'s' if threads > 1 else ''} | " + " | ".join(cells) + " |")
    for contact in ("auto", "off"):
        cells = []
        for build in builds:
            two, one = find(build, contact, 2), find(build, contact, 1)
            cells.append(f"{per_step(two) / per_step(one):.2f}×" if two and one else "")
        lines.append(f"| 2 threads / 1, contact {contact} | " + " | ".join(cells) + " |")
    return lines


def report(results: pathlib.Path, today: str, revision: str, host: str) -> str:
    meta = json.loads((results / "meta.json").read_text())
    runs = json.loads((results / "runs.json").read_text()) if (results / "runs.json").exists() else []
    new = collect(results / "new")
    base = collect(results / "baseline") if (results / "baseline").exists() else None
    against = f" against baseline {meta['baseline_commit']}" if base is not None else ""
    lines = [
        f"Written by `{meta['command']}` on {today}, commit {revision}{against}, on {host}.",
        "",
        "# Benchmarks",
        "",
        f"Each case ran in a process of its own, {meta['rounds']} round(s), with criterion's arguments "
        f"`{meta['bench_args']}`;",
        "a case's figure is the median over the rounds of criterion's mean, its range the lowest and",
        "highest of the rounds' means (with one round, criterion's 95% interval of the mean).",
    ]
    if base is not None:
        lines += [
            f"The baseline is commit {meta['baseline_commit']} built from a worktree with this tree's",
            "benches/ folder, each build with its own tree's profiles; the two builds ran in",
            "alternation, case by case (baseline, new, next case), so both saw the same machine.",
        ]
    lines += [
        "Ratios between rows are meaningful within one run of this page only: the machine's load",
        "moves every absolute figure.",
        "",
    ]
    groups = sorted({g for g, _ in new}, key=lambda g: (g != "step", g))
    for group in groups:
        mine = {n: c for (g, n), c in new.items() if g == group}
        theirs = {n: c for (g, n), c in base.items() if g == group} if base is not None else None
        section = step_section(mine, theirs, meta) if group == "step" else other_section(group, mine, theirs)
        lines += section + [""]
    lines += runs_section(runs, base is not None)
    return "\n".join(lines).rstrip("\n") + "\n"


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--results", default="out/bench", help="benches/bench.py's raw results")
    parser.add_argument("--out", default="docs/results/benchmarks.md", help="the page to write")
    args = parser.parse_args(argv)
    results = pathlib.Path(args.results)
    if not (results / "meta.json").exists():
        print(f"error: no benchmark results in {results}: run `make bench` first", file=sys.stderr)
        return 1
    today = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d")
    text = report(results, today, str(json.loads((results / "meta.json").read_text()).get("commit") or commit()), machine())
    out = pathlib.Path(args.out)
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_text(text)
    tmp.replace(out)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
