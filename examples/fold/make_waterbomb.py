"""Writes examples/fold/waterbomb.fold: a waterbomb base (a square of side 2 with its two
diagonals and two midlines, 8 triangles around the centre) whose edges_foldAngle are those of
its symmetric rigid folding at midline depression alpha = 25 deg (centre up, midpoints and
corners down: diagonals mountain, midlines valley seen from the top). BASES > 1 writes a
BASES x BASES tessellation with the same angles in every base; that one is not rigid-foldable
to this state (neighbouring bases fight along their shared edges, measured: up to 23 deg off),
so the example is the single base.

    python examples/fold/make_waterbomb.py
"""

import json
import math
import pathlib

ALPHA = math.radians(25.0)
BASES = 1


def solve_beta(alpha):
    # |M - C| = half side with corners at depression beta: 1 = cos(a)cos(b) + sqrt2 sin(a) sin(b).
    lo, hi = 0.0, math.pi / 2
    f = lambda b: math.cos(alpha) * math.cos(b) + math.sqrt(2) * math.sin(alpha) * math.sin(b) - 1.0
    # f(0) = cos a - 1 < 0; find the root on (0, pi/2] by bisection.
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if f(mid) < 0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


BETA = solve_beta(ALPHA)


def base_folded():
    """One base of side 2 centred at the origin: centre, 4 midpoints, 4 corners (folded)."""
    lm, lc = 1.0, math.sqrt(2.0)
    pts = [[0.0, 0.0, 0.0]]
    for k in range(4):
        psi = math.radians(90 * k)
        pts.append([lm * math.cos(ALPHA) * math.cos(psi), lm * math.cos(ALPHA) * math.sin(psi), -lm * math.sin(ALPHA)])
    for k in range(4):
        psi = math.radians(45 + 90 * k)
        pts.append([lc * math.cos(BETA) * math.cos(psi), lc * math.cos(BETA) * math.sin(psi), -lc * math.sin(BETA)])
    return pts


def dihedral_fold_angle(xa, xb, xl, xr):
    """Signed FOLD fold angle of hinge a-b with wing tips l (left of a->b in the flat pattern)
    and r, + valley."""
    sub = lambda p, q: [p[k] - q[k] for k in range(3)]
    cross = lambda p, q: [p[1] * q[2] - p[2] * q[1], p[2] * q[0] - p[0] * q[2], p[0] * q[1] - p[1] * q[0]]
    dot = lambda p, q: sum(p[k] * q[k] for k in range(3))
    e = sub(xb, xa)
    n1 = cross(e, sub(xl, xa))
    n2 = cross(sub(xr, xa), e)
    c = dot(n1, n2) / math.sqrt(dot(n1, n1) * dot(n2, n2))
    rho = math.degrees(math.acos(max(-1.0, min(1.0, c))))
    return rho if dot(cross(n1, n2), e) < 0 else -rho


# One base's fold angles: midline (centre -> midpoint 1) and diagonal (centre -> corner 5).
b = base_folded()
midline = dihedral_fold_angle(b[0], b[1], b[5], b[8])
diagonal = dihedral_fold_angle(b[0], b[5], b[2], b[1])

# The tessellation on a (2·BASES + 1)² vertex grid of spacing 1 (bases of side 2).
index = {}
coords = []
for j in range(2 * BASES + 1):
    for i in range(2 * BASES + 1):
        index[(i, j)] = len(coords)
        coords.append([float(i), float(j)])
faces, folds = [], {}
for cj in range(1, 2 * BASES, 2):
    for ci in range(1, 2 * BASES, 2):
        c = index[(ci, cj)]
        ring = [(ci + 1, cj), (ci + 1, cj + 1), (ci, cj + 1), (ci - 1, cj + 1), (ci - 1, cj), (ci - 1, cj - 1), (ci, cj - 1), (ci + 1, cj - 1)]
        ids = [index[p] for p in ring]
        for k in range(8):
            faces.append([c, ids[k], ids[(k + 1) % 8]])
            key = (min(c, ids[k]), max(c, ids[k]))
            folds[key] = midline if k % 2 == 0 else diagonal
edges = {}
for f in faces:
    for k in range(3):
        a, b2 = f[k], f[(k + 1) % 3]
        edges.setdefault((min(a, b2), max(a, b2)), 0)
        edges[(min(a, b2), max(a, b2))] += 1
ev, letters, angles = [], [], []
for (a, b2), count in sorted(edges.items()):
    ev.append([a, b2])
    if (a, b2) in folds:
        angle = folds[(a, b2)]
        letters.append("V" if angle > 0 else "M")
        angles.append(round(angle, 9))
    elif count == 2:
        letters.append("F")  # the square outlines shared by two bases stay flat
        angles.append(0.0)
    else:
        letters.append("B")
        angles.append(0.0)
doc = {
    "file_spec": 1.2,
    "file_creator": "examples/fold/make_waterbomb.py",
    "file_classes": ["singleModel"],
    "file_title": f"waterbomb {BASES} x {BASES}, fold angles of alpha = {math.degrees(ALPHA):g} deg",
    "frame_classes": ["creasePattern"],
    "vertices_coords": coords,
    "faces_vertices": faces,
    "edges_vertices": ev,
    "edges_assignment": letters,
    "edges_foldAngle": angles,
}
out = pathlib.Path(__file__).with_name("waterbomb.fold")
out.write_text(json.dumps(doc, indent=1))
print(f"wrote {out}: midlines {midline:.3f} deg, diagonals {diagonal:.3f} deg")
