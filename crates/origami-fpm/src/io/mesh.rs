//! Meshes of one frame for ParaView, PyVista, Blender: Wavefront OBJ, and legacy VTK
//! (unstructured grid, ASCII) with per-panel and per-vertex fields.

use crate::analysis::curvature::curvature;
use crate::model::Model;
use crate::pattern::CreaseKind;
use nalgebra::Vector3;
use std::fmt::Write;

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
