//! The design variables: neutral angles of the tucks' Y creases (the paper's programming unit),
//! one per tuck or tied over rings or over the pattern's D3 orbits, within bounds.

use crate::analysis::curvature::TopMesh;
use crate::error::{Error, Result};
use crate::model::Model;
use crate::pattern::CreaseKind;
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;

/// Which tucks share a neutral angle.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Tying {
    /// One angle for every tuck (the best uniform program).
    Uniform,
    /// One angle per tuck.
    Tuck,
    /// One angle per ring (hex distance from the centre tuck).
    Ring,
    /// One angle per orbit of the pattern's D3 symmetry (the 120° rotations and the mirrors):
    /// programs that keep the pattern's symmetry.
    #[default]
    Symmetric,
}

impl Tying {
    /// The name a design file uses.
    pub fn name(self) -> &'static str {
        match self {
            Tying::Uniform => "uniform",
            Tying::Tuck => "tuck",
            Tying::Ring => "ring",
            Tying::Symmetric => "symmetric",
        }
    }
}

/// The variables of a design over one model.
#[derive(Clone, Debug, PartialEq)]
pub struct Variables {
    /// (variables) the tucks each variable programs, ascending.
    pub tucks: Vec<Vec<u32>>,
    /// (variables) the Y creases of those tucks.
    pub creases: Vec<Vec<u32>>,
    /// The bounds of every variable: the neutral angle's dihedral, rad.
    pub bounds: (f64, f64),
    /// Pairs of variables whose tucks are neighbours (share a top triangle), each pair once,
    /// with the number of neighbouring tuck pairs between them (the smoothness weights).
    pub neighbours: Vec<(usize, usize, u32)>,
}

impl Variables {
    /// The variables of `model`'s tucks for `tying` within `bounds` (rad).
    pub fn new(model: &Model, tying: Tying, bounds: (f64, f64)) -> Result<Variables> {
        let tucks = model.tucks();
        if tucks == 0 {
            return Err(Error::invalid(
                "scene.pattern.kind",
                "without tucks",
                "a design programs the tucks of a Resch pattern: use pattern.kind = \"resch\"",
            ));
        }
        let group_of: Vec<usize> = match tying {
            Tying::Uniform => vec![0; tucks],
            Tying::Tuck => (0..tucks).collect(),
            Tying::Ring => model.tuck_ring.iter().map(|&r| r as usize).collect(),
            Tying::Symmetric => orbits(model),
        };
        // Variables numbered by their first tuck, so ids follow the tucks' order.
        let mut ids = vec![usize::MAX; tucks];
        let mut by_group: Vec<(usize, usize)> = Vec::new();
        let mut variable_tucks: Vec<Vec<u32>> = Vec::new();
        for (t, &g) in group_of.iter().enumerate() {
            let v = match by_group.iter().find(|e| e.0 == g) {
                Some(&(_, v)) => v,
                None => {
                    by_group.push((g, variable_tucks.len()));
                    variable_tucks.push(Vec::new());
                    variable_tucks.len() - 1
                }
            };
            ids[t] = v;
            variable_tucks[v].push(t as u32);
        }
        let mut creases = vec![Vec::new(); variable_tucks.len()];
        for c in 0..model.creases() {
            if let (CreaseKind::Y, Some(t)) = (model.crease_kind[c], model.crease_tuck[c]) {
                creases[ids[t as usize]].push(c as u32);
            }
        }
        let mut pairs: std::collections::BTreeMap<(usize, usize), u32> = Default::default();
        let mesh = TopMesh::of(model);
        let mut seen = BTreeSet::new();
        for f in &mesh.faces {
            for k in 0..3 {
                let (a, b) = (
                    mesh.vertex_tuck[f[k] as usize],
                    mesh.vertex_tuck[f[(k + 1) % 3] as usize],
                );
                if !seen.insert(crate::pattern::edge_key(a, b)) {
                    continue;
                }
                let (va, vb) = (ids[a as usize], ids[b as usize]);
                if va != vb {
                    *pairs.entry((va.min(vb), va.max(vb))).or_default() += 1;
                }
            }
        }
        Ok(Variables {
            tucks: variable_tucks,
            creases,
            bounds,
            neighbours: pairs.into_iter().map(|((a, b), n)| (a, b, n)).collect(),
        })
    }

    /// Number of variables.
    pub fn len(&self) -> usize {
        self.tucks.len()
    }

    /// Whether there are none (never, for a valid design).
    pub fn is_empty(&self) -> bool {
        self.tucks.is_empty()
    }

    /// (creases) `base` (the model's neutral angles, rad) with each variable's Y creases set to
    /// its angle in `angles` (variables, rad).
    pub fn neutral(&self, base: &[f64], angles: &[f64]) -> Vec<f64> {
        let mut out = base.to_vec();
        for (creases, &a) in self.creases.iter().zip(angles) {
            for &c in creases {
                out[c as usize] = a;
            }
        }
        out
    }

    /// (variables) the sum over each variable's creases of a per-crease field (sensitivities
    /// dJ/dθN_c give dJ/dθN_v).
    pub fn gather(&self, per_crease: &[f64]) -> Vec<f64> {
        self.creases
            .iter()
            .map(|cs| cs.iter().map(|&c| per_crease[c as usize]).sum())
            .collect()
    }

    /// (tucks) the angle of each tuck under `angles` (variables).
    pub fn per_tuck(&self, angles: &[f64]) -> Vec<f64> {
        let n = self.tucks.iter().map(|t| t.len()).sum();
        let mut out = vec![0.0; n];
        for (tucks, &a) in self.tucks.iter().zip(angles) {
            for &t in tucks {
                out[t as usize] = a;
            }
        }
        out
    }

    /// The smoothness penalty Σ n_ab·(θ_a − θ_b)² / Σ n_ab over neighbouring variables (rad²;
    /// 0 without neighbours) and its gradient (variables).
    pub fn roughness(&self, angles: &[f64]) -> (f64, Vec<f64>) {
        let total: u32 = self.neighbours.iter().map(|e| e.2).sum();
        let mut grad = vec![0.0; angles.len()];
        if total == 0 {
            return (0.0, grad);
        }
        let mut sum = 0.0;
        for &(a, b, n) in &self.neighbours {
            let (w, d) = (n as f64 / total as f64, angles[a] - angles[b]);
            sum += w * d * d;
            grad[a] += 2.0 * w * d;
            grad[b] -= 2.0 * w * d;
        }
        (sum, grad)
    }
}

/// (tucks) an orbit id per tuck under the model's symmetry generators (the tuck of each
/// centre's image), the smallest tuck id of the orbit; each tuck its own orbit without
/// symmetries.
fn orbits(model: &Model) -> Vec<usize> {
    let tucks = model.tucks();
    let mut tuck_of_centre = std::collections::BTreeMap::new();
    for (t, &c) in model.tuck_centre.iter().enumerate() {
        tuck_of_centre.insert(c, t);
    }
    let mut orbit: Vec<usize> = (0..tucks).collect();
    // Union of each tuck with its images, to a fixed point.
    loop {
        let mut changed = false;
        for perm in &model.particle_symmetries {
            for t in 0..tucks {
                if let Some(&u) = tuck_of_centre.get(&perm[model.tuck_centre[t] as usize]) {
                    let m = orbit[t].min(orbit[u]);
                    if orbit[t] != m || orbit[u] != m {
                        orbit[t] = m;
                        orbit[u] = m;
                        changed = true;
                    }
                }
            }
        }
        if !changed {
            break;
        }
    }
    // Compress labels: every tuck points at its orbit's smallest member.
    for t in 0..tucks {
        let mut r = orbit[t];
        while orbit[r] != r {
            r = orbit[r];
        }
        orbit[t] = r;
    }
    orbit
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Scene;

    fn model(loops: u32) -> Model {
        let mut scene = Scene::default();
        scene.pattern.loops = Some(loops);
        crate::compile(&scene).unwrap()
    }

    /// 4 loops (37 tucks, rings 0–3): rings give 4 variables, D3 orbits (of 1, 3 or 6 tucks)
    /// 10, counted by Burnside's lemma below; each tuck has three Y creases.
    #[test]
    fn tying_counts_on_four_loops() {
        let m = model(4);
        assert_eq!(m.tucks(), 37);
        let per_tuck = Variables::new(&m, Tying::Tuck, (0.5, 3.0)).unwrap();
        assert_eq!(per_tuck.len(), 37);
        assert!(per_tuck.creases.iter().all(|c| c.len() == 3));
        let rings = Variables::new(&m, Tying::Ring, (0.5, 3.0)).unwrap();
        assert_eq!(
            rings.tucks.iter().map(|t| t.len()).collect::<Vec<_>>(),
            vec![1, 6, 12, 18]
        );
        let sym = Variables::new(&m, Tying::Symmetric, (0.5, 3.0)).unwrap();
        // Burnside over D3 (order 6) acting on the 37 tuck centres of a hexagon of radius 3
        // (rings 0–3): identity fixes 37, the two rotations fix the centre only (1 each), each
        // of the three mirrors fixes the tucks on its line (7 each): (37 + 2 + 21) / 6 = 10.
        assert_eq!(sym.len(), 10);
        assert!(sym.tucks.iter().all(|t| [1, 3, 6].contains(&t.len())));
        assert_eq!(sym.tucks.iter().map(|t| t.len()).sum::<usize>(), 37);
    }

    /// The roughness of a linear field over rings equals its squared step, and its gradient is
    /// that of a central difference.
    #[test]
    fn roughness_and_its_gradient() {
        let m = model(3);
        let v = Variables::new(&m, Tying::Ring, (0.5, 3.0)).unwrap();
        let a = vec![1.0, 1.1, 1.2];
        let (r, g) = v.roughness(&a);
        assert!((r - 0.01).abs() < 1e-12, "{r}");
        for i in 0..3 {
            let h = 1e-6;
            let (mut p, mut q) = (a.clone(), a.clone());
            p[i] += h;
            q[i] -= h;
            let fd = (v.roughness(&p).0 - v.roughness(&q).0) / (2.0 * h);
            assert!((fd - g[i]).abs() < 1e-8, "{i}: {fd} vs {}", g[i]);
        }
    }
}
