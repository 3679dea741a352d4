//! Exact narrow phase over one step (linear motion in t ∈ [0, 1]): a moving vertex against a
//! moving triangle, and a moving edge against a moving edge. Both reduce to the first root of a
//! cubic coplanarity function, then a test of where the features meet.

use nalgebra::Vector3;

/// Start and end positions of one vertex and one triangle over a step, m.
#[derive(Clone, Copy, Debug)]
pub struct Sweep {
    /// Vertex at t = 0 and t = 1.
    pub p: [Vector3<f64>; 2],
    /// Triangle corners (a, b, c) at t = 0 and t = 1.
    pub tri: [[Vector3<f64>; 2]; 3],
}

impl Sweep {
    fn at(&self, t: f64) -> (Vector3<f64>, [Vector3<f64>; 3]) {
        let lerp = |s: &[Vector3<f64>; 2]| s[0] + (s[1] - s[0]) * t;
        (
            lerp(&self.p),
            [lerp(&self.tri[0]), lerp(&self.tri[1]), lerp(&self.tri[2])],
        )
    }

    /// Coplanarity function f(t) = ((b − a) × (c − a))·(p − a): cubic in t, zero when the vertex
    /// lies in the triangle's plane.
    pub fn coplanarity(&self, t: f64) -> f64 {
        let (p, [a, b, c]) = self.at(t);
        (b - a).cross(&(c - a)).dot(&(p - a))
    }

    /// The time at which the vertex crosses the triangle's plane, given that f changes sign over
    /// the step (f(0)·f(1) ≤ 0).
    pub fn crossing_time(&self) -> f64 {
        regula_falsi(|t| self.coplanarity(t))
    }

    /// Barycentric coordinates of the vertex in the triangle at time t (both in its plane).
    pub fn weights_at(&self, t: f64) -> [f64; 3] {
        let (p, [a, b, c]) = self.at(t);
        barycentric(&p, &a, &b, &c)
    }
}

/// Barycentric coordinates (wa, wb, wc) of the projection of p on the plane of (a, b, c).
pub fn barycentric(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>, c: &Vector3<f64>) -> [f64; 3] {
    let (v0, v1, v2) = (b - a, c - a, p - a);
    let (d00, d01, d11) = (v0.dot(&v0), v0.dot(&v1), v1.dot(&v1));
    let (d20, d21) = (v2.dot(&v0), v2.dot(&v1));
    let denom = d00 * d11 - d01 * d01;
    let wb = (d11 * d20 - d01 * d21) / denom;
    let wc = (d00 * d21 - d01 * d20) / denom;
    [1.0 - wb - wc, wb, wc]
}

/// Barycentric coordinates of the point of triangle (a, b, c) closest to p (Ericson,
/// *Real-Time Collision Detection*, 5.1.5), and that point.
pub fn closest_point(
    p: &Vector3<f64>,
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    c: &Vector3<f64>,
) -> ([f64; 3], Vector3<f64>) {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(&ap), ac.dot(&ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return ([1.0, 0.0, 0.0], *a);
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(&bp), ac.dot(&bp));
    if d3 >= 0.0 && d4 <= d3 {
        return ([0.0, 1.0, 0.0], *b);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return ([1.0 - v, v, 0.0], a + ab * v);
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(&cp), ac.dot(&cp));
    if d6 >= 0.0 && d5 <= d6 {
        return ([0.0, 0.0, 1.0], *c);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return ([1.0 - w, 0.0, w], a + ac * w);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return ([0.0, 1.0 - w, w], b + (c - b) * w);
    }
    let denom = 1.0 / (va + vb + vc);
    let (v, w) = (vb * denom, vc * denom);
    ([1.0 - v - w, v, w], a + ab * v + ac * w)
}

/// Whether barycentric weights lie in the triangle, with a relative slack.
pub fn inside(w: &[f64; 3], slack: f64) -> bool {
    w.iter().all(|&x| x >= -slack)
}

/// Start and end positions of two edges over a step, m.
#[derive(Clone, Copy, Debug)]
pub struct EdgeSweep {
    /// Edge p's ends at t = 0 and t = 1.
    pub p: [[Vector3<f64>; 2]; 2],
    /// Edge q's ends at t = 0 and t = 1.
    pub q: [[Vector3<f64>; 2]; 2],
}

impl EdgeSweep {
    fn at(&self, t: f64) -> [Vector3<f64>; 4] {
        let lerp = |s: &[Vector3<f64>; 2]| s[0] + (s[1] - s[0]) * t;
        [lerp(&self.p[0]), lerp(&self.p[1]), lerp(&self.q[0]), lerp(&self.q[1])]
    }

    /// Coplanarity function of the two edges, ((p1 − p0) × (q1 − q0))·(q0 − p0): cubic in t.
    pub fn coplanarity(&self, t: f64) -> f64 {
        let [p0, p1, q0, q1] = self.at(t);
        (p1 - p0).cross(&(q1 - q0)).dot(&(q0 - p0))
    }

    /// The time at which the edges become coplanar, given a sign change over the step.
    pub fn crossing_time(&self) -> f64 {
        regula_falsi(|t| self.coplanarity(t))
    }

    /// Parameters (s, u) of the closest points of the two segments at time t.
    pub fn params_at(&self, t: f64) -> (f64, f64) {
        let [p0, p1, q0, q1] = self.at(t);
        segment_params(&p0, &p1, &q0, &q1)
    }
}

/// Parameters (s, u) ∈ [0, 1]² of the closest points p0 + s·(p1 − p0) and q0 + u·(q1 − q0) of
/// two segments (Ericson, *Real-Time Collision Detection*, 5.1.9).
pub fn segment_params(p0: &Vector3<f64>, p1: &Vector3<f64>, q0: &Vector3<f64>, q1: &Vector3<f64>) -> (f64, f64) {
    let (d1, d2, r) = (p1 - p0, q1 - q0, p0 - q0);
    let (a, e, f) = (d1.norm_squared(), d2.norm_squared(), d2.dot(&r));
    let c = d1.dot(&r);
    let b = d1.dot(&d2);
    let denom = a * e - b * b;
    let mut s = if denom > 1e-30 * a * e {
        ((b * f - c * e) / denom).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let mut u = (b * s + f) / e;
    if u < 0.0 {
        u = 0.0;
        s = (-c / a).clamp(0.0, 1.0);
    } else if u > 1.0 {
        u = 1.0;
        s = ((b - c) / a).clamp(0.0, 1.0);
    }
    (s, u)
}

/// A root in [0, 1] of a function that changes sign there: safeguarded regula falsi
/// (Illinois) to 1e-15; 1 if it does not change sign.
fn regula_falsi(f: impl Fn(f64) -> f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 1.0);
    let (mut f_lo, mut f_hi) = (f(0.0), f(1.0));
    if f_lo == 0.0 {
        return 0.0;
    }
    if (f_lo > 0.0) == (f_hi > 0.0) {
        return 1.0; // no crossing in the step: the features meet (if at all) at its end
    }
    let mut side = 0;
    for _ in 0..100 {
        if hi - lo < 1e-15 {
            break;
        }
        let mut t = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
        if !(t > lo && t < hi) {
            t = 0.5 * (lo + hi);
        }
        let ft = f(t);
        if ft == 0.0 {
            return t;
        }
        if (ft > 0.0) == (f_lo > 0.0) {
            lo = t;
            f_lo = ft;
            if side == -1 {
                f_hi *= 0.5;
            }
            side = -1;
        } else {
            hi = t;
            f_hi = ft;
            if side == 1 {
                f_lo *= 0.5;
            }
            side = 1;
        }
    }
    0.5 * (lo + hi)
}
