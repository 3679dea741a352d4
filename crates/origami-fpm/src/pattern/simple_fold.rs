//! The simple fold of the paper's Fig. 3: two equilateral triangles sharing one crease.

use super::{edge_key, Assignment, CreaseInfo, CreaseKind, Pattern};
use nalgebra::Vector3;
use std::collections::BTreeMap;

/// Two equilateral triangles of side `side` (m) hinged on the crease from particle 1 to
/// particle 2, with particle 0 and particle 3 the wing tips, opened to the internal dihedral
/// `dihedral` (rad, π = flat, folding towards +z lowers it).
pub fn build(side: f64, dihedral: f64) -> Pattern {
    let h = side * 3f64.sqrt() / 2.0;
    let flat = vec![
        Vector3::new(side / 2.0, h, 0.0),
        Vector3::zeros(),
        Vector3::new(side, 0.0, 0.0),
        Vector3::new(side / 2.0, -h, 0.0),
    ];
    let mut initial = flat.clone();
    initial[3] = Vector3::new(side / 2.0, h * dihedral.cos(), h * dihedral.sin());
    let panels = vec![[0, 1, 2], [3, 2, 1]];
    let mut creases = BTreeMap::new();
    creases.insert(
        edge_key(1, 2),
        CreaseInfo {
            kind: CreaseKind::Fold,
            assignment: Assignment::Valley,
            tuck: None,
            neutral: None,
        },
    );
    Pattern {
        flat,
        folded: initial.clone(),
        initial,
        panels,
        creases,
        tucks: Vec::new(),
        symmetries: Vec::new(),
    }
}
