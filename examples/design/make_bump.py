"""Writes bump.csv: the Gaussian bump z = a*exp(-r^2/(2 s^2)) of bump.toml on a grid.

The format of a height-field target: the first row is an empty cell and the x values (m,
ascending); each further row is a y value (m, ascending) and the heights z (m) at the x values.
"""

import math
from pathlib import Path

A, S, HALF, N = 0.05, 0.10, 0.45, 61

axis = [-HALF + 2 * HALF * i / (N - 1) for i in range(N)]
rows = ["," + ",".join(f"{x:.6f}" for x in axis)]
for y in axis:
    z = [A * math.exp(-(x * x + y * y) / (2 * S * S)) for x in axis]
    rows.append(f"{y:.6f}," + ",".join(f"{v:.9f}" for v in z))
Path(__file__).with_name("bump.csv").write_text("\n".join(rows) + "\n")
