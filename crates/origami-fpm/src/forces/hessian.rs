//! Second derivatives of the element energies, the implicit solver's Newton matrix: the bar's
//! (the potential of app. A) and the dihedral's (app. B), both in closed form.
//!
//! The dihedral Hessian is the derivative of app. B's gradient as the code writes it
//! (`geometry::crease_lane`): with e = |r_kj|, g_i = e·m/|m|², g_l = −e·n/|n|²,
//! a = r_ij·r_kj/e², b = r_kl·r_kj/e², g_j = (a − 1)·g_i − b·g_l and g_k = (b − 1)·g_l − a·g_i
//! (the arrangement of Liu & Paulino 2017, Proc. R. Soc. A, app. C, in this project's signs).

use nalgebra::{Matrix3, SMatrix, Vector3};

/// A crease's 12×12 block over its particles (i, j, k, l), three rows per particle.
pub type Matrix12 = SMatrix<f64, 12, 12>;

/// The bar's stiffness K = ∂²U/∂d², N/m, of U = ½·(EA/ℓ0)·(ℓ − ℓ0)² with d = x_q − x_p; the
/// Hessian on (p, q) is [[K, −K], [−K, K]]. K = (EA/ℓ0)·(n·nᵀ + (1 − ℓ0/ℓ)·(I − n·nᵀ)): its
/// transverse term is negative in compression, and `definite` clamps it at 0 (a positive
/// semi-definite K, for a Newton matrix).
pub fn bar_stiffness(xp: &Vector3<f64>, xq: &Vector3<f64>, ea: f64, rest: f64, definite: bool) -> Matrix3<f64> {
    let d = xq - xp;
    let len = d.norm();
    let n = d / len;
    let nn = n * n.transpose();
    let mut transverse = 1.0 - rest / len;
    if definite {
        transverse = transverse.max(0.0);
    }
    (nn + (Matrix3::identity() - nn) * transverse) * (ea / rest)
}

/// The bar's stiffness with its tension `tension` (N) given rather than taken from its length:
/// K = (EA/ℓ0)·n·nᵀ + (tension/ℓ)·(I − n·nᵀ), N/m. With tension = (EA/ℓ0)·(ℓ − ℓ0) it is
/// [`bar_stiffness`]; `definite` clamps a compressive tension at 0.
pub fn bar_stiffness_at_tension(
    xp: &Vector3<f64>,
    xq: &Vector3<f64>,
    ea: f64,
    rest: f64,
    tension: f64,
    definite: bool,
) -> Matrix3<f64> {
    let d = xq - xp;
    let len = d.norm();
    let n = d / len;
    let nn = n * n.transpose();
    let mut transverse = tension / len;
    if definite {
        transverse = transverse.max(0.0);
    }
    nn * (ea / rest) + (Matrix3::identity() - nn) * transverse
}

/// The cross-product matrix [v]×, with [v]×·w = v × w.
fn cross_matrix(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// ∂θ/∂x (rad/m, particles i, j, k, l) and ∂²θ/∂x² (rad/m², symmetric) of the crease
/// (i, j, k, l), for non-degenerate panels (|m|, |n| > 0).
pub fn dihedral_hessian(
    xi: &Vector3<f64>,
    xj: &Vector3<f64>,
    xk: &Vector3<f64>,
    xl: &Vector3<f64>,
) -> ([Vector3<f64>; 4], Matrix12) {
    let (r_ij, r_kj, r_kl) = (xi - xj, xk - xj, xk - xl);
    let m = r_ij.cross(&r_kj);
    let n = r_kj.cross(&r_kl);
    let (mm, nn, e2) = (m.norm_squared(), n.norm_squared(), r_kj.norm_squared());
    let e = e2.sqrt();
    let u = r_kj / e;
    let gi = m * (e / mm);
    let gl = -n * (e / nn);
    let a = r_ij.dot(&r_kj) / e2;
    let b = r_kl.dot(&r_kj) / e2;
    let gj = gi * (a - 1.0) - gl * b;
    let gk = gl * (b - 1.0) - gi * a;
    // ∂(v/|v|²)/∂v = (I − 2·v·vᵀ/|v|²)/|v|².
    let pm = (Matrix3::identity() - m * m.transpose() * (2.0 / mm)) / mm;
    let pn = (Matrix3::identity() - n * n.transpose() * (2.0 / nn)) / nn;
    // dm = −[r_kj]×·dx_i + [r_ij]×·dx_k (+ the j term that translation invariance gives);
    // dn = [r_kl]×·dx_j − [r_kj]×·dx_l; de = u·(dx_k − dx_j).
    let (c_kj, c_ij, c_kl) = (cross_matrix(&r_kj), cross_matrix(&r_ij), cross_matrix(&r_kl));
    let zero = Matrix3::zeros();
    // Rows: ∂g_i/∂x_p and ∂g_l/∂x_p for p = i, j, k, l.
    let gi_i = -(pm * c_kj) * e;
    let gi_k = m * u.transpose() / mm + pm * c_ij * e;
    let gi_j = -(gi_i + gi_k);
    let gl_l = pn * c_kj * e;
    let gl_j = n * u.transpose() / nn - pn * c_kl * e;
    let gl_k = -(gl_l + gl_j);
    let dgi = [gi_i, gi_j, gi_k, zero];
    let dgl = [zero, gl_j, gl_k, gl_l];
    // ∂a/∂x_p and ∂b/∂x_p.
    let a_i = r_kj / e2;
    let a_k = r_ij / e2 - r_kj * (2.0 * a / e2);
    let da = [a_i, -(a_i + a_k), a_k, Vector3::zeros()];
    let b_l = -r_kj / e2;
    let b_k = (r_kj + r_kl) / e2 - r_kj * (2.0 * b / e2);
    let db = [Vector3::zeros(), -(b_l + b_k), b_k, b_l];
    let mut h = Matrix12::zeros();
    for p in 0..4 {
        let rows = [
            dgi[p],
            gi * da[p].transpose() + dgi[p] * (a - 1.0) - gl * db[p].transpose() - dgl[p] * b,
            gl * db[p].transpose() + dgl[p] * (b - 1.0) - gi * da[p].transpose() - dgi[p] * a,
            dgl[p],
        ];
        for (q, block) in rows.iter().enumerate() {
            h.fixed_view_mut::<3, 3>(3 * q, 3 * p).copy_from(block);
        }
    }
    // The exact Hessian is symmetric; its two rounded halves are averaged.
    let h = (h + h.transpose()) * 0.5;
    ([gi, gj, gk, gl], h)
}
