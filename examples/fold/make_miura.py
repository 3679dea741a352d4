"""Writes examples/fold/miura.fold: a 4 x 4 Miura-ori (parallelograms of sides a = b = 1 and
angle gamma = 60 deg) as a FOLD crease pattern whose edges_foldAngle are those of the rigidly
folded state at fold parameter theta = 40 deg (Schenk & Guest 2013 parametrisation, in which
every facet stays a rigid parallelogram), plus that folded state as a foldedForm frame.

    python examples/fold/make_miura.py

Faces are quadrilaterals: origami-fpm triangulates them (the diagonals become stiff facets).
Fold angles are FOLD's: signed, + valley seen from the crease pattern's +z side.
"""

import json
import math
import pathlib

M, N = 4, 4  # cells along x (zigzag direction) and y
A = B = 1.0
GAMMA = math.radians(60.0)
THETA = math.radians(40.0)


def nodes(theta):
    s = B * math.cos(theta) * math.tan(GAMMA) / math.sqrt(1 + (math.cos(theta) * math.tan(GAMMA)) ** 2)
    length = A * math.sqrt(1 - (math.sin(theta) * math.sin(GAMMA)) ** 2)
    v = B / math.sqrt(1 + (math.cos(theta) * math.tan(GAMMA)) ** 2)
    h = A * math.sin(theta) * math.sin(GAMMA)
    return [
        [i * s, j * length + (v if i % 2 else 0.0), h if j % 2 else 0.0]
        for j in range(N + 1)
        for i in range(M + 1)
    ]


def idx(i, j):
    return j * (M + 1) + i


flat = nodes(0.0)
folded = nodes(THETA)
faces = [[idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)] for j in range(N) for i in range(M)]


def sub(p, q):
    return [p[k] - q[k] for k in range(3)]


def cross(p, q):
    return [p[1] * q[2] - p[2] * q[1], p[2] * q[0] - p[0] * q[2], p[0] * q[1] - p[1] * q[0]]


def dot(p, q):
    return sum(p[k] * q[k] for k in range(3))


def normal(face, x):
    n = cross(sub(x[face[1]], x[face[0]]), sub(x[face[2]], x[face[0]]))
    r = math.sqrt(dot(n, n))
    return [c / r for c in n]


# Edges with their faces (each face counter-clockwise in the flat pattern).
edge_faces = {}
for f, face in enumerate(faces):
    for k in range(4):
        a, b = face[k], face[(k + 1) % 4]
        edge_faces.setdefault((min(a, b), max(a, b)), []).append((f, a, b))
edges, letters, angles = [], [], []
for (a, b), fs in sorted(edge_faces.items()):
    edges.append([a, b])
    if len(fs) == 1:
        letters.append("B")
        angles.append(0.0)
        continue
    (f1, u, v), (f2, _, _) = fs
    n1, n2 = normal(faces[f1], folded), normal(faces[f2], folded)
    e = sub(folded[v], folded[u])
    rho = math.degrees(math.acos(max(-1.0, min(1.0, dot(n1, n2)))))
    # The face on whose boundary u -> v runs counter-clockwise lies left of the edge; a valley
    # (both sides rising towards +z) gives (n1 x n2) . e < 0.
    valley = dot(cross(n1, n2), e) < 0
    letters.append("V" if valley else "M")
    angles.append(round(rho if valley else -rho, 9))

doc = {
    "file_spec": 1.2,
    "file_creator": "examples/fold/make_miura.py",
    "file_classes": ["singleModel"],
    "file_title": "Miura-ori 4 x 4, gamma = 60 deg, folded to theta = 40 deg",
    "frame_classes": ["creasePattern"],
    "vertices_coords": [[round(c, 12) for c in p[:2]] for p in flat],
    "faces_vertices": faces,
    "edges_vertices": edges,
    "edges_assignment": letters,
    "edges_foldAngle": angles,
    "file_frames": [
        {
            "frame_title": "rigidly folded, theta = 40 deg",
            "frame_classes": ["foldedForm"],
            "frame_attributes": ["3D"],
            "frame_parent": 0,
            "frame_inherit": True,
            "vertices_coords": [[round(c, 12) for c in p] for p in folded],
        }
    ],
}
out = pathlib.Path(__file__).with_name("miura.fold")
out.write_text(json.dumps(doc, indent=1))
print(f"wrote {out}: {len(flat)} vertices, {len(faces)} faces, {sum(l in 'MV' for l in letters)} folds")
