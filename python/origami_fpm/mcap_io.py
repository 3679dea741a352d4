"""Reading an MCAP log back (``pip install 'origami-fpm[mcap]'``): :func:`load_mcap` gives the
arrays a live :func:`origami_fpm.run` gives for the same frames."""

from __future__ import annotations

import json
import os
from typing import Any, Dict, List

import numpy as np

ENERGY_KEYS = ("stored", "released", "remaining", "strain", "kinetic", "damping", "contact", "actuation")


class McapResult:
    """What an MCAP log holds.

    Attributes:
        time: (frames,) simulated time, s.
        positions: (frames, particles, 3) particle positions, m (from the ``/sheet`` triangles).
        dihedral_deg: (frames, creases) dihedrals, paper's convention, degrees.
        energy: named (frames,) arrays, J (``time`` included).
        panels: (panels, 3) particle indices of each triangle.
        creases: the crease table of the ``model`` metadata record.
    """

    def __init__(self, **fields: Any) -> None:
        for k, v in fields.items():
            setattr(self, k, v)

    @property
    def frames(self) -> int:
        return int(self.time.shape[0])


def load_mcap(path: "os.PathLike[str] | str") -> McapResult:
    """Reads a log written by ``[output] mcap`` (complete, or cut short by a kill: then the
    complete chunks)."""
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory

    decode_protobuf = DecoderFactory()
    decoders: Dict[int, Any] = {}
    with open(path, "rb") as f:
        reader = make_reader(f)
        meta = {m.name: m.metadata for m in reader.iter_metadata()}["model"]
        panels = np.array(json.loads(meta["panels"]), dtype=np.int64)
        n = int(meta["particles"])
        sheet: List[np.ndarray] = []
        times: List[float] = []
        dihedral: List[List[float]] = []
        energy: Dict[str, List[float]] = {k: [] for k in ENERGY_KEYS + ("time",)}
        for schema, channel, message in reader.iter_messages(log_time_order=True):
            t = message.log_time / 1e9
            if channel.topic == "/sheet":
                if schema.id not in decoders:
                    decoders[schema.id] = decode_protobuf.decoder_for(channel.message_encoding, schema)
                tri = decoders[schema.id](message.data).entities[0].triangles
                xyz = np.array([[p.x, p.y, p.z] for p in tri[0].points])
                if len(tri[0].indices):  # shared points: every particle in model order
                    pos = xyz
                else:  # three points per panel
                    pos = np.zeros((n, 3))
                    pos[panels] = xyz.reshape(-1, 3, 3)
                sheet.append(pos)
                times.append(t)
            elif channel.topic == "/dihedrals":
                dihedral.append(json.loads(message.data)["deg"])
            elif channel.topic == "/energy":
                e = json.loads(message.data)
                energy["time"].append(t)
                for k in ENERGY_KEYS:
                    energy[k].append(e[k])
    return McapResult(
        time=np.array(times),
        positions=np.array(sheet),
        dihedral_deg=np.array(dihedral),
        energy={k: np.array(v) for k, v in energy.items()},
        panels=panels,
        creases=json.loads(meta["creases"]),
    )
