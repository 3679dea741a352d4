"""Ctrl-C (SIGINT) during a long run raises KeyboardInterrupt in well under a second; the run
stops cleanly, as the CLI's does, and leaves no half-written output."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time

LONG_RUN = textwrap.dedent(
    """
    import sys, time
    import origami_fpm as of
    scene = of.Scene.resch(loops=4, **{"solver.dt": 5e-6, "solver.t_end": 1e4, "solver.threads": 1, "contact.mode": "off"})
    print("started", flush=True)
    try:
        of.run(scene, progress=False)
    except KeyboardInterrupt:
        print("interrupted", time.monotonic(), flush=True)
        sys.exit(7)
    """
)


def _default_sigint():
    # A shell without job control starts background jobs with SIGINT ignored, and a Python
    # started so never installs its KeyboardInterrupt handler: give the child the default, as
    # an interactive terminal would, so the test also holds when the suite runs in background.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start(args):
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.Popen(
        args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, preexec_fn=_default_sigint
    )


def test_sigint_raises_keyboard_interrupt_within_a_second():
    proc = _start([sys.executable, "-c", LONG_RUN])
    assert proc.stdout.readline().strip() == "started"
    time.sleep(1.0)  # well inside the run (it would take hours)
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=30)
    assert proc.returncode == 7, (out, err)
    caught = float(out.split()[1])
    assert caught - sent < 1.0, f"KeyboardInterrupt after {caught - sent:.3f} s"


def test_sigint_during_python_m_run_writes_the_interrupted_run_whole(tmp_path):
    scene = tmp_path / "long.toml"
    # (Contact off: samples, where a signal is acted on, come 2000 steps apart.)
    scene.write_text('[pattern]\nkind = "resch"\nloops = 4\nside = 0.03\n[solver]\ndt = 5e-6\nt_end = 1e4\nthreads = 1\n[contact]\nmode = "off"\n')
    summary = tmp_path / "summary.json"
    proc = _start([sys.executable, "-m", "origami_fpm", "run", "--quiet", "--summary", str(summary), str(scene)])
    time.sleep(2.0)
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=30)
    assert time.monotonic() - sent < 5.0
    assert proc.returncode == 130, (out, err)
    assert "interrupted" in err
    # The outputs are of the run up to the interrupt, each written whole (temporary name, rename).
    assert json.loads(summary.read_text())["solver"]["stop_reason"] == "interrupted"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["long.toml", "summary.json"]
