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
/// `dir = (cos θ_prev, sin θ_prev)`, in (−π, π], and updates `dir` to the new θ.
#[inline]
pub(crate) fn tracked_dihedral_and_gradient(
    xi: &Vector3<f64>,
    xj: &Vector3<f64>,
    xk: &Vector3<f64>,
    xl: &Vector3<f64>,
    dir: &mut [f64; 2],
) -> (f64, [Vector3<f64>; 4]) {
    let (r_ij, r_kj, r_kl) = (xi - xj, xk - xj, xk - xl);
    let d = crease_lane(
        [r_ij.x, r_ij.y, r_ij.z],
        [r_kj.x, r_kj.y, r_kj.z],
        [r_kl.x, r_kl.y, r_kl.z],
        *dir,
    );
    *dir = d.dir;
    let delta = if d.turn[0] > SERIES_COS {
        d.delta
    } else {
        d.turn[1].atan2(d.turn[0])
    };
    (delta, d.grad.map(|g| Vector3::new(g[0], g[1], g[2])))
}

/// Below this cosine of a step's change of θ, [`crease_lane`]'s series is not used: the
/// change is taken with a full atan2.
pub(crate) const SERIES_COS: f64 = 0.99995;

/// One crease's dihedral and gradient from its wing and hinge vectors (see [`crease_lane`]).
pub(crate) struct CreaseLane {
    /// (cos θ, sin θ) of the new θ.
    pub dir: [f64; 2],
    /// (cos, sin) of the change of θ since the previous direction.
    pub turn: [f64; 2],
    /// The change of θ by its series, rad: valid where `turn[0] > SERIES_COS`.
    pub delta: f64,
    /// ∂θ/∂x of particles i, j, k, l, rad/m.
    pub grad: [[f64; 3]; 4],
}

/// The dihedral of a crease and its gradient (eqs. B.1, B.2 a–d with B.2 b's sign corrected)
/// from r_ij, r_kj, r_kl (m) and the previous direction `dir` = (cos θ_prev, sin θ_prev).
///
/// Branch-free and inlined, so that the element kernel's loop over many creases vectorises.
///
/// With m = r_ij × r_kj and n = r_kj × r_kl: θ = atan2(|r_kj|·(m·r_kl), m·n), and
/// (m·n)² + (|r_kj|·m·r_kl)² = |m|²·|n|² (Lagrange's identity, as m × n = (m·r_kl)·r_kj), so
/// one reciprocal 1/(|r_kj|·|m|·|n|) gives (cos θ, sin θ), ∂θ/∂x_i = |r_kj|·m/|m|²,
/// ∂θ/∂x_l = −|r_kj|·n/|n|² and the projections on the hinge. The change of θ since `dir` is
/// the angle δ between two unit vectors; for the small δ of a time step the series
/// asin(sin δ) = s·(1 + s²/6 + 3s⁴/40 + 5s⁶/112) (error below 1e-19 rad where it is used)
/// replaces atan2 and needs no division.
#[inline(always)]
pub(crate) fn crease_lane(a: [f64; 3], b: [f64; 3], c: [f64; 3], dir: [f64; 2]) -> CreaseLane {
    let m = [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ];
    let n = [
        b[1] * c[2] - b[2] * c[1],
        b[2] * c[0] - b[0] * c[2],
        b[0] * c[1] - b[1] * c[0],
    ];
    let dot = |u: [f64; 3], v: [f64; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    let (len2, mm, nn) = (dot(b, b), dot(m, m), dot(n, n));
    let (len, mn) = (len2.sqrt(), (mm * nn).sqrt());
    let inv = 1.0 / (len * mn);
    // 1/|r_kj| and 1/(|m|·|n|).
    let (inv_len, inv_mn) = (inv * mn, inv * len);
    let (cos, sin) = (dot(m, n) * inv_mn, len * dot(m, c) * inv_mn);
    let turn = [cos * dir[0] + sin * dir[1], sin * dir[0] - cos * dir[1]];
    let s2 = turn[1] * turn[1];
    let poly = 3.0 / 40.0 + s2 * (5.0 / 112.0);
    let delta = turn[1] * (1.0 + s2 * (1.0 / 6.0 + s2 * poly));
    let inv_mn2 = inv_mn * inv_mn;
    let (fi, fl) = (len * nn * inv_mn2, -(len * mm * inv_mn2));
    let gi = [m[0] * fi, m[1] * fi, m[2] * fi];
    let gl = [n[0] * fl, n[1] * fl, n[2] * fl];
    let inv_len2 = inv_len * inv_len;
    let (pa, pb) = (dot(a, b) * inv_len2, dot(c, b) * inv_len2);
    let gj = [0, 1, 2].map(|e| gi[e] * (pa - 1.0) - gl[e] * pb);
    let gk = [0, 1, 2].map(|e| gl[e] * (pb - 1.0) - gi[e] * pa);
    CreaseLane {
        dir: [cos, sin],
        turn,
        delta,
        grad: [gi, gj, gk, gl],
    }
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
