"""python -m origami_fpm run mirrors the CLI."""

from __future__ import annotations

import json
import subprocess
import sys

from conftest import ROOT


def test_python_m_run_writes_the_cli_summary(tmp_path, cli):
    scene = ROOT / "examples" / "resch-1-paper.toml"
    ours, theirs = tmp_path / "py.json", tmp_path / "cli.json"
    state = tmp_path / "state.json"
    done = subprocess.run(
        [sys.executable, "-m", "origami_fpm", "run", "--quiet", "--summary", str(ours), "--state", str(state), str(scene)],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("stopped:")
    subprocess.run([str(cli), "run", "--quiet", "--summary", str(theirs), str(scene)], check=True, capture_output=True)
    a, b = json.loads(ours.read_text()), json.loads(theirs.read_text())
    assert a["creases"] == b["creases"] and a["energy"] == b["energy"]
    s = json.loads(state.read_text())
    assert len(s["positions"]) == 13 and len(s["panels"]) == 12


def test_python_m_run_reports_a_bad_scene_in_one_line(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[pattern]\nkind = "resch"\nloops = 0\nside = 0.03\n')
    done = subprocess.run([sys.executable, "-m", "origami_fpm", "run", str(bad)], capture_output=True, text=True)
    assert done.returncode == 1
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "pattern.loops" in lines[0]
