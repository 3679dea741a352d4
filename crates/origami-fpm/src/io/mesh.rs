//! Meshes of one frame for ParaView, PyVista, Blender: Wavefront OBJ, and legacy VTK
//! (unstructured grid, ASCII) with per-panel and per-vertex fields; and triangle meshes read
//! from and written to OBJ (the target surfaces of an inverse design).

use crate::analysis::curvature::curvature;
use crate::error::{Error, Result};
use crate::model::Model;
use crate::pattern::CreaseKind;
use nalgebra::Vector3;
use std::fmt::Write;
use std::path::Path;

/// OBJ text of the panels at positions `x` (m).
pub fn obj(model: &Model, x: &[Vector3<f64>]) -> String {
    let mut s = String::from("# origami-fpm: panels (triangles), metres\n");
    for p in x {
        let _ = writeln!(s, "v {:e} {:e} {:e}", p.x, p.y, p.z);
    }
    for t in &model.panel_nodes {
        let _ = writeln!(s, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    s
}

/// (panels) the tuck of each panel that borders one of its Y creases (a tuck panel of a
/// Resch pattern), `None` for the others.
pub fn panel_tucks(model: &Model) -> Vec<Option<u32>> {
    let mut edge = std::collections::BTreeMap::new();
    for (c, n) in model.crease_nodes.iter().enumerate() {
        if let (CreaseKind::Y, Some(t)) = (model.crease_kind[c], model.crease_tuck[c]) {
            edge.insert(crate::pattern::edge_key(n[1], n[2]), t);
        }
    }
    model
        .panel_nodes
        .iter()
        .map(|t| (0..3).find_map(|k| edge.get(&crate::pattern::edge_key(t[k], t[(k + 1) % 3])).copied()))
        .collect()
}

/// Per panel: 1 if it borders a Y crease (a tuck panel of a Resch pattern), else 0.
pub(crate) fn panel_in_tuck(model: &Model) -> Vec<u8> {
    panel_tucks(model).iter().map(|t| t.is_some() as u8).collect()
}

/// Legacy VTK text of the panels at positions `x` (m): cell fields `panel_kind` (1 = tuck
/// panel, 0 = other) and `panel_id`; point fields `gaussian_curvature` (1/m², angle defect of
/// the panel mesh, 0 on the boundary) and `mean_curvature` (1/m, 0 on the boundary).
pub fn vtk(model: &Model, x: &[Vector3<f64>], title: &str) -> String {
    let np = x.len();
    let nf = model.panels();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# vtk DataFile Version 3.0\n{}\nASCII\nDATASET UNSTRUCTURED_GRID",
        title.replace('\n', " ")
    );
    let _ = writeln!(s, "POINTS {np} double");
    for p in x {
        let _ = writeln!(s, "{:e} {:e} {:e}", p.x, p.y, p.z);
    }
    let _ = writeln!(s, "CELLS {nf} {}", 4 * nf);
    for t in &model.panel_nodes {
        let _ = writeln!(s, "3 {} {} {}", t[0], t[1], t[2]);
    }
    let _ = writeln!(s, "CELL_TYPES {nf}");
    for _ in 0..nf {
        s.push_str("5\n");
    }
    let _ = writeln!(s, "CELL_DATA {nf}\nSCALARS panel_kind int 1\nLOOKUP_TABLE default");
    for k in panel_in_tuck(model) {
        let _ = writeln!(s, "{k}");
    }
    let _ = writeln!(s, "SCALARS panel_id int 1\nLOOKUP_TABLE default");
    for f in 0..nf {
        let _ = writeln!(s, "{f}");
    }
    let c = curvature(x, &model.panel_nodes);
    let _ = writeln!(
        s,
        "POINT_DATA {np}\nSCALARS gaussian_curvature double 1\nLOOKUP_TABLE default"
    );
    for k in &c.gaussian {
        let _ = writeln!(s, "{:e}", if k.is_finite() { *k } else { 0.0 });
    }
    let _ = writeln!(s, "SCALARS mean_curvature double 1\nLOOKUP_TABLE default");
    for h in &c.mean {
        let _ = writeln!(s, "{:e}", if h.is_finite() { *h } else { 0.0 });
    }
    s
}

/// A triangle mesh: (vertices) positions, m, and (faces × 3) 0-based vertex indices.
pub type TriangleMesh = (Vec<Vector3<f64>>, Vec<[u32; 3]>);

/// Whether the triangle (a, b, c) is degenerate: repeated or collinear vertices, or
/// |(b − a) × (c − a)| below 1e-12 of its longest side squared (about the sine of its smallest
/// angle), where its normal and the projection onto it are undefined.
pub fn degenerate(a: &Vector3<f64>, b: &Vector3<f64>, c: &Vector3<f64>) -> bool {
    let longest = [b - a, c - b, a - c]
        .iter()
        .map(|e| e.norm_squared())
        .fold(0.0, f64::max);
    longest == 0.0 || (b - a).cross(&(c - a)).norm() <= 1e-12 * longest
}

/// The triangle mesh in Wavefront OBJ `text`: the vertices of its `v` lines (m) and the faces of
/// its `f` lines (0-based vertex indices), polygons fan-triangulated from their first vertex.
/// Face vertices may be written `i`, `i/t`, `i//n` or `i/t/n`; negative indices count back from
/// the last vertex defined before the face. Other lines (`vt`, `vn`, `o`, `g`, `usemtl`,
/// comments) are ignored. Refused, with `source` and the line named: malformed numbers,
/// non-finite coordinates, faces with fewer than three vertices or an index out of range,
/// degenerate triangles (repeated or collinear vertices), and a file with no faces.
pub fn read_obj(text: &str, source: &str) -> Result<TriangleMesh> {
    let error = |line: usize, message: String| Error::SceneSyntax {
        path: source.into(),
        field: None,
        message: if line == 0 {
            message
        } else {
            format!("line {line}: {message}")
        },
    };
    let mut vertices: Vec<Vector3<f64>> = Vec::new();
    // (faces) the face's line and its vertices, indices checked once all vertices are read.
    let mut polygons: Vec<(usize, Vec<i64>)> = Vec::new();
    for (n, raw) in text.lines().enumerate() {
        let line = n + 1;
        let content = raw.split('#').next().unwrap_or("");
        let mut words = content.split_whitespace();
        match words.next() {
            Some("v") => {
                let coords: Vec<&str> = words.collect();
                // A fourth value (the optional weight w) is allowed and ignored.
                if coords.len() < 3 || coords.len() > 4 {
                    return Err(error(
                        line,
                        format!("a vertex is `v x y z`, found `{}`", content.trim()),
                    ));
                }
                let mut v = [0.0; 3];
                for (k, word) in coords.iter().take(3).enumerate() {
                    let value: f64 = word
                        .parse()
                        .map_err(|_| error(line, format!("vertex coordinate `{word}` is not a number")))?;
                    if !value.is_finite() {
                        return Err(error(
                            line,
                            format!("vertex coordinate `{word}` is not a finite number"),
                        ));
                    }
                    v[k] = value;
                }
                vertices.push(Vector3::from(v));
            }
            Some("f") => {
                let mut indices = Vec::new();
                for word in words {
                    let head = word.split('/').next().unwrap_or("");
                    let i: i64 = head.parse().map_err(|_| {
                        error(
                            line,
                            format!("face vertex `{word}` is not an index (`f 1 2 3` or `f 1/1/1 2/2/2 3/3/3`)"),
                        )
                    })?;
                    let resolved = match i {
                        0 => {
                            return Err(error(
                                line,
                                "face index 0: OBJ indices start at 1 (or count back from -1)".into(),
                            ))
                        }
                        i if i < 0 => {
                            let back = vertices.len() as i64 + i;
                            if back < 0 {
                                return Err(error(
                                    line,
                                    format!(
                                        "face index {i} reaches before the first vertex ({} defined so far)",
                                        vertices.len()
                                    ),
                                ));
                            }
                            back
                        }
                        i => i - 1,
                    };
                    indices.push(resolved);
                }
                if indices.len() < 3 {
                    return Err(error(
                        line,
                        format!("a face needs at least three vertices, found {}", indices.len()),
                    ));
                }
                polygons.push((line, indices));
            }
            _ => {}
        }
    }
    if polygons.is_empty() {
        return Err(error(
            0,
            "no faces (`f i j k` lines): a target mesh needs triangles".into(),
        ));
    }
    let mut faces = Vec::new();
    for (line, indices) in polygons {
        if let Some(&i) = indices.iter().find(|&&i| i >= vertices.len() as i64) {
            return Err(error(
                line,
                format!(
                    "face index {} is out of range: the file has {} vertices",
                    i + 1,
                    vertices.len()
                ),
            ));
        }
        for k in 1..indices.len() - 1 {
            let face = [indices[0], indices[k], indices[k + 1]].map(|i| i as u32);
            let [a, b, c] = face.map(|i| vertices[i as usize]);
            if degenerate(&a, &b, &c) {
                return Err(error(
                    line,
                    format!(
                        "degenerate triangle (vertices {}, {}, {} are repeated or collinear)",
                        face[0] + 1,
                        face[1] + 1,
                        face[2] + 1
                    ),
                ));
            }
            faces.push(face);
        }
    }
    Ok((vertices, faces))
}

/// OBJ text of a triangle mesh: `vertices` (m) and `faces` (0-based vertex indices), written
/// so that [`read_obj`] gives back the same numbers bit for bit.
pub fn target_obj(vertices: &[Vector3<f64>], faces: &[[u32; 3]]) -> String {
    let mut s = String::from("# origami-fpm: target mesh (triangles), metres\n");
    for p in vertices {
        let _ = writeln!(s, "v {:e} {:e} {:e}", p.x, p.y, p.z);
    }
    for f in faces {
        let _ = writeln!(s, "f {} {} {}", f[0] + 1, f[1] + 1, f[2] + 1);
    }
    s
}

/// Writes [`target_obj`] of the mesh to `path` (through a temporary file and a rename).
pub fn write_target_obj(path: &Path, vertices: &[Vector3<f64>], faces: &[[u32; 3]]) -> Result<()> {
    super::write_atomic(path, target_obj(vertices, faces).as_bytes())
}
