"""MCAP logs: they read back into the live run's arrays, decode with the published Foxglove
schemas independently of our writer, survive SIGKILL chunk by chunk, and cost little."""

from __future__ import annotations

import os
import signal
import subprocess
import time

import numpy as np
import pytest

import origami_fpm as of
from conftest import ROOT, paper_unit

mcap = pytest.importorskip("mcap")
pytest.importorskip("mcap_protobuf")


def test_load_mcap_gives_the_live_run_arrays(tmp_path):
    log = tmp_path / "unit.mcap"
    scene = paper_unit(**{"solver.t_end": 10.0}).with_(output={"mcap": str(log), "frame_interval": 1 / 60})
    r = of.run(scene, progress=False, frame_interval=1 / 60)
    m = of.load_mcap(log)
    assert m.frames == r.frames
    assert np.abs(m.time - r.time).max() < 1e-9  # log times are whole nanoseconds
    assert np.array_equal(m.positions, r.positions)
    assert np.array_equal(m.dihedral_deg, r.dihedral_deg)
    # Energies: each frame's equals the live run's sample at that time.
    samples = {round(t, 9): k for k, t in enumerate(r.energy["time"])}
    for k, t in enumerate(m.energy["time"][:-1]):
        j = samples.get(round(t - 1e-3, 9))  # a sample is taken at the step before its state
        if j is not None:
            assert m.energy["kinetic"][k] == r.energy["kinetic"][j]
    assert len(m.creases) == 12 and m.creases[0]["kind"] in ("y", "axis", "tuck_edge")


def test_every_channel_decodes_with_the_published_schemas(tmp_path):
    from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
    from mcap.reader import make_reader

    log = tmp_path / "r3.mcap"
    scene = of.Scene.load(ROOT / "examples" / "resch-3-paper.toml").with_(
        **{"solver.t_end": 2.0}, output={"mcap": str(log), "frame_interval": 0.5}
    )
    r = of.run(scene, progress=False, frame_interval=0.5)
    panels = r.panels
    seen = set()
    with open(log, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None and summary.statistics.message_count > 0  # a complete file
        for schema, channel, message in reader.iter_messages():
            seen.add(channel.topic)
            if channel.topic == "/sheet":
                assert channel.message_encoding == "protobuf" and schema.encoding == "protobuf"
                assert schema.name == "foxglove.SceneUpdate"
                update = SceneUpdate.FromString(message.data)  # the published class, not ours
                assert update.entities[0].frame_id == "world"
                tuck, other = update.entities[0].triangles
                k = int(np.argmin(np.abs(r.time - message.log_time / 1e9)))
                xyz = np.array([[p.x, p.y, p.z] for p in tuck.points])
                assert np.array_equal(xyz, r.positions[k])  # every particle, model order
                triangles = sorted(map(tuple, np.concatenate([np.reshape(tuck.indices, (-1, 3)), np.reshape(other.indices, (-1, 3))])))
                assert triangles == sorted(map(tuple, panels))  # the model's panels, each once
                assert len(tuck.indices) == 3 * 6 * 19  # six panels per tuck
            else:
                # Numeric channels: JSON, valid against the JSON schema they carry.
                assert channel.message_encoding == "json" and schema.encoding == "jsonschema"
                import json

                js = json.loads(schema.data)
                data = json.loads(message.data)
                assert set(data) == set(js["properties"])
                for key, spec in js["properties"].items():
                    if spec["type"] == "number":
                        assert isinstance(data[key], float), key
                    else:
                        assert all(isinstance(v, float) for v in data[key]) and len(data[key]) == 228
        chunks = [c for c in summary.chunk_indexes]
        assert chunks and all(c.compression == "zstd" for c in chunks)
    assert seen == {"/sheet", "/energy", "/dihedrals"}


def test_a_killed_run_leaves_readable_complete_chunks(tmp_path, cli):
    from mcap.stream_reader import StreamReader
    from mcap.records import Message

    scene = tmp_path / "long.toml"
    log = tmp_path / "killed.mcap"
    scene.write_text(
        '[pattern]\nkind = "resch"\nloops = 4\nside = 0.03\n[solver]\ndt = 5e-6\nt_end = 1e4\n[contact]\nmode = "off"\n'
        f'[output]\nmcap = "{log}"\nframe_interval = 1e-4\n'
    )
    proc = subprocess.Popen([str(cli), "run", "--quiet", str(scene)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 20
    while time.time() < deadline and (not log.exists() or log.stat().st_size < 2_000_000):
        time.sleep(0.2)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    count = 0
    with open(log, "rb") as f:
        try:
            for record in StreamReader(f, skip_magic=False).records:
                if isinstance(record, Message):
                    count += 1
        except Exception:  # the cut-off tail
            pass
    print(f"killed log: {log.stat().st_size} bytes, {count} complete messages")
    assert count >= 3


def test_logging_is_cheap(tmp_path):
    scene = of.Scene.load(ROOT / "examples" / "resch-3-paper.toml").with_(**{"solver.t_end": 20.0})
    walls = []
    for out in (None, str(tmp_path / "cost.mcap")):
        s = scene if out is None else scene.with_(output={"mcap": out})
        best = min(of.run(s, progress=False).summary["solver"]["wall_time_s"] for _ in range(3))
        walls.append(best)
    print(f"3 loops, 20 s simulated: {walls[0]:.3f} s without MCAP, {walls[1]:.3f} s with 60 frames/s")
    assert walls[1] < 3 * walls[0] + 0.05  # loose in a test (shared machine); the note quotes the ratio
