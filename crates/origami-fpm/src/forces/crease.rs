//! Rotational springs on creases (paper §3.2, eqs. 3–5): U = ½·k·ℓ·(θ − θN)², moment
//! M = k·ℓ·(θ − θN), particle forces f = −M·∂θ/∂x. (App. C drops the ½ of U; we keep it so that
//! M = ∂U/∂θ holds, and use the same U in the energy bookkeeping.)

use super::dihedral::{dihedral_and_gradient, unwrap_near};
use crate::model::Model;
use nalgebra::Vector3;

/// Forces of creases `first..first + energy.len()` into their four slots each (i, j, k, l),
/// their spring energies, and their tracked angles θ (updated in place).
///
/// Temporary guard until panel contact exists: θ is tracked continuously (the 2π branch
/// nearest the previous value), so a crease closing through 0 reads negative and its spring
/// pushes it back open instead of wrapping to 2π and driving the panels through each other.
pub fn forces(
    model: &Model,
    x: &[Vector3<f64>],
    first: usize,
    slots: &mut [Vector3<f64>],
    energy: &mut [f64],
    theta: &mut [f64],
) {
    for (o, (e, th)) in energy.iter_mut().zip(theta.iter_mut()).enumerate() {
        let c = first + o;
        let [i, j, k, l] = model.crease_nodes[c];
        let (raw, grad) = dihedral_and_gradient(
            &x[i as usize],
            &x[j as usize],
            &x[k as usize],
            &x[l as usize],
        );
        let t = unwrap_near(raw, *th);
        *th = t;
        let kl = model.crease_stiffness[c] * model.crease_length[c];
        let dev = t - model.crease_neutral[c];
        let moment = kl * dev;
        for s in 0..4 {
            slots[4 * o + s] = grad[s] * (-moment);
        }
        *e = 0.5 * kl * dev * dev;
    }
}
