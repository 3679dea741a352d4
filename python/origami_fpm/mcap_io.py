"""Reading an MCAP log back (the ``mcap`` extra: ``pip install '.[mcap]'`` from a clone): :func:`load_mcap` gives the
arrays a live :func:`origami_fpm.run` gives for the same frames."""

from __future__ import annotations

import json
import os
from typing import Any, Callable, Dict, List, Optional, TypedDict

import numpy as np

from ._extras import needs_extra
from .types import CreaseKind, EnergyHistory, FloatArray, IntArray

ENERGY_KEYS = ("stored", "released", "remaining", "strain", "kinetic", "damping", "contact", "actuation", "numerical")


class McapCrease(TypedDict):
    """One crease of the ``model`` metadata record: wing tips and hinge particles in ``nodes``
    (i, j, k, l: hinge j-k)."""

    id: int
    kind: CreaseKind
    tuck: Optional[int]
    nodes: List[int]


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

    def __init__(
        self,
        *,
        time: FloatArray,
        positions: FloatArray,
        dihedral_deg: FloatArray,
        energy: EnergyHistory,
        panels: IntArray,
        creases: List[McapCrease],
    ) -> None:
        self.time = time
        self.positions = positions
        self.dihedral_deg = dihedral_deg
        self.energy = energy
        self.panels = panels
        self.creases = creases

    @property
    def frames(self) -> int:
        """Number of logged frames."""
        return int(self.time.shape[0])


def load_mcap(path: "os.PathLike[str] | str") -> McapResult:
    """Reads a log written by ``[output] mcap`` (complete, or cut short by a kill: then the
    complete chunks)."""
    with needs_extra("mcap", "load_mcap"):
        from mcap.reader import make_reader
        from mcap_protobuf.decoder import DecoderFactory

    decode_protobuf = DecoderFactory()
    decoders: Dict[int, Callable[[bytes], Any]] = {}
    with open(path, "rb") as f:
        reader = make_reader(f)
        meta = {m.name: m.metadata for m in reader.iter_metadata()}["model"]
        panels = np.array(json.loads(meta["panels"]), dtype=np.int64)
        n = int(meta["particles"])
        sheet: List[FloatArray] = []
        times: List[float] = []
        dihedral: List[List[float]] = []
        energy: Dict[str, List[float]] = {k: [] for k in ENERGY_KEYS + ("time",)}
        for schema, channel, message in reader.iter_messages(log_time_order=True):
            t = message.log_time / 1e9
            if channel.topic == "/sheet":
                if schema is None:
                    raise ValueError(f"{os.fspath(path)}: /sheet has no schema")
                if schema.id not in decoders:
                    found = decode_protobuf.decoder_for(channel.message_encoding, schema)
                    if found is None:
                        raise ValueError(f"{os.fspath(path)}: no decoder for /sheet's {schema.name}")
                    decoders[schema.id] = found
                tri = decoders[schema.id](message.data).entities[0].triangles
                xyz = np.array([[p.x, p.y, p.z] for p in tri[0].points], dtype=np.float64)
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
                    # "numerical" is optional in a log: absent, it is 0 (an explicit run).
                    energy[k].append(e.get(k, 0.0) if k == "numerical" else e[k])
    columns = {k: np.array(v, dtype=np.float64) for k, v in energy.items()}
    return McapResult(
        time=np.array(times, dtype=np.float64),
        positions=np.array(sheet, dtype=np.float64),
        dihedral_deg=np.array(dihedral, dtype=np.float64),
        energy={
            "time": columns["time"],
            "stored": columns["stored"],
            "released": columns["released"],
            "remaining": columns["remaining"],
            "strain": columns["strain"],
            "kinetic": columns["kinetic"],
            "damping": columns["damping"],
            "contact": columns["contact"],
            "actuation": columns["actuation"],
            "numerical": columns["numerical"],
        },
        panels=panels,
        creases=json.loads(meta["creases"]),
    )
