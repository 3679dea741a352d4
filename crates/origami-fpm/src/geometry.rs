//! Crease geometry shared by the forces, contact and analysis: the dihedral angle of a crease
//! and its singularity-free gradient (paper app. B, with the sign of eq. B.2 b corrected).
//!
//! A crease is the hinge j–k between panels (i, j, k) and (l, k, j). With `r_pq = x_p − x_q`,
//! `m = r_ij × r_kj` and `n = r_kj × r_kl` are the panel normals, and
//! `θ = atan2(|r_kj|·(m·r_kl), m·n)` mapped to [0, 2π): π is a flat sheet, 0 two panels
//! pressed together on the side the crease is oriented to fold towards.

use nalgebra::Vector3;
use std::f64::consts::TAU;

/// The dihedral angle θ ∈ [0, 2π) of the crease (i, j, k, l) (eq. B.1, atan2 form), rad.
#[inline]
pub fn dihedral(xi: &Vector3<f64>, xj: &Vector3<f64>, xk: &Vector3<f64>, xl: &Vector3<f64>) -> f64 {
    let r_ij = xi - xj;
    let r_kj = xk - xj;
    let r_kl = xk - xl;
    let m = r_ij.cross(&r_kj);
    let n = r_kj.cross(&r_kl);
    wrap(f64::atan2(r_kj.norm() * m.dot(&r_kl), m.dot(&n)))
}

/// θ and ∂θ/∂x for the four particles (i, j, k, l) (eqs. B.1 and B.2 a–d; B.2 b with its sign
/// corrected). Rad and rad/m. The gradients stay finite as θ → 0 or π; only a degenerate
/// panel (|m| or |n| → 0) makes them blow up.
#[inline]
pub fn dihedral_and_gradient(
    xi: &Vector3<f64>,
    xj: &Vector3<f64>,
    xk: &Vector3<f64>,
    xl: &Vector3<f64>,
) -> (f64, [Vector3<f64>; 4]) {
    let mut dir = [1.0, 0.0];
    let (delta, grad) = tracked_dihedral_and_gradient(xi, xj, xk, xl, &mut dir);
    (wrap(delta), grad)
}

/// Like [`dihedral_and_gradient`], but returns the change of θ since the direction
/// `dir = (cos θ_prev, sin θ_prev)`, in (−π, π], and updates `dir` to the new θ. The change is
/// the angle between two unit vectors; for the small changes of one time step a 4-term
/// arctangent series replaces the far slower atan2 (error below 1e-17 rad).
#[inline]
pub(crate) fn tracked_dihedral_and_gradient(
    xi: &Vector3<f64>,
    xj: &Vector3<f64>,
    xk: &Vector3<f64>,
    xl: &Vector3<f64>,
    dir: &mut [f64; 2],
) -> (f64, [Vector3<f64>; 4]) {
    let r_ij = xi - xj;
    let r_kj = xk - xj;
    let r_kl = xk - xl;
    let m = r_ij.cross(&r_kj);
    let n = r_kj.cross(&r_kl);
    let len_kj2 = r_kj.norm_squared();
    let len_kj = len_kj2.sqrt();
    let (y, x) = (len_kj * m.dot(&r_kl), m.dot(&n));
    let r = (x * x + y * y).sqrt();
    let (c, s) = (x / r, y / r);
    let (cd, sd) = (c * dir[0] + s * dir[1], s * dir[0] - c * dir[1]);
    let delta = if cd > 0.99995 {
        let z = sd / cd;
        let z2 = z * z;
        z * (1.0 - z2 * (1.0 / 3.0 - z2 * (1.0 / 5.0 - z2 / 7.0)))
    } else {
        sd.atan2(cd)
    };
    *dir = [c, s];
    let gi = m * (len_kj / m.norm_squared());
    let gl = n * (-len_kj / n.norm_squared());
    let a = r_ij.dot(&r_kj) / len_kj2;
    let b = r_kl.dot(&r_kj) / len_kj2;
    let gj = gi * (a - 1.0) - gl * b;
    let gk = gl * (b - 1.0) - gi * a;
    (delta, [gi, gj, gk, gl])
}

/// Maps an atan2 result from (−π, π] to [0, 2π).
#[inline]
fn wrap(angle: f64) -> f64 {
    if angle < 0.0 {
        angle + TAU
    } else {
        angle
    }
}

/// The branch of `raw` (any 2π multiple) nearest to `previous`: continuous angle tracking,
/// so that a crease closing through 0 reads slightly negative instead of jumping to 2π.
#[inline]
pub fn unwrap_near(raw: f64, previous: f64) -> f64 {
    raw + TAU * ((previous - raw) / TAU).round()
}
