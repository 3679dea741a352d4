//! Exact narrow phase over one step (linear motion in t ∈ [0, 1]): a moving vertex against a
//! moving triangle, and a moving edge against a moving edge. Features can only pass through
//! each other when they are coplanar, at a root of a cubic coplanarity function; every root in
//! the step is found, and the distance between the features there decides.

use nalgebra::Vector3;

/// Start and end positions of one vertex and one triangle over a step, m.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Sweep {
    /// Vertex at t = 0 and t = 1.
    pub(crate) p: [Vector3<f64>; 2],
    /// Triangle corners (a, b, c) at t = 0 and t = 1.
    pub(crate) tri: [[Vector3<f64>; 2]; 3],
}

impl Sweep {
    fn at(&self, t: f64) -> (Vector3<f64>, [Vector3<f64>; 3]) {
        let lerp = |s: &[Vector3<f64>; 2]| s[0] + (s[1] - s[0]) * t;
        (
            lerp(&self.p),
            [lerp(&self.tri[0]), lerp(&self.tri[1]), lerp(&self.tri[2])],
        )
    }

    /// Barycentric weights of the triangle's point closest to the vertex at time t, and their
    /// distance, m.
    pub(crate) fn closest_at(&self, t: f64) -> ([f64; 3], f64) {
        let (p, [a, b, c]) = self.at(t);
        let (w, q) = closest_point(&p, &a, &b, &c);
        (w, (p - q).norm())
    }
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

/// Two features moving linearly over a step (a vertex and a triangle, or two edges), as the
/// detection sees them.
pub(crate) trait Swept {
    /// Where on the features their closest points lie: barycentric weights on the triangle, or
    /// the parameters (s, u) along the two edges.
    type At: Copy;
    /// The features' closest points and their distance (m) at time t.
    fn closest(&self, t: f64) -> (Self::At, f64);
    /// The two edge vectors whose cross product is the features' normal, and the offset the
    /// normal is dotted with in their coplanarity function, each as (value at t = 0, change
    /// over the step), m: (b − a, c − a, p − a) for a vertex p and a triangle (a, b, c),
    /// (p1 − p0, q1 − q0, q0 − p0) for edges (p0, p1) and (q0, q1).
    fn frame(&self) -> [[Vector3<f64>; 2]; 3];
    /// The features' normal and coplanarity function over the step.
    fn cubic(&self) -> Cubic {
        Cubic::new(self.frame())
    }
}

/// The normal n(t) = e1(t) × e2(t) (quadratic in t) and the coplanarity function
/// f(t) = n(t)·r(t) (cubic; zero when the features are coplanar, its sign says on which side
/// they are) of two features moving linearly over a step, as power coefficients.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Cubic {
    /// n₀, n₁, n₂ with n(t) = n₀ + n₁·t + n₂·t², m².
    pub(crate) n: [Vector3<f64>; 3],
    /// f₀ … f₃ with f(t) = Σ fᵢ·tⁱ, m³.
    pub(crate) f: [f64; 4],
}

impl Cubic {
    /// From e1, e2 and r, each as (value at t = 0, change over the step) ([`Swept::frame`]).
    pub(crate) fn new([e1, e2, r]: [[Vector3<f64>; 2]; 3]) -> Cubic {
        let n = [
            e1[0].cross(&e2[0]),
            e1[0].cross(&e2[1]) + e1[1].cross(&e2[0]),
            e1[1].cross(&e2[1]),
        ];
        let f = [
            n[0].dot(&r[0]),
            n[0].dot(&r[1]) + n[1].dot(&r[0]),
            n[1].dot(&r[1]) + n[2].dot(&r[0]),
            n[2].dot(&r[1]),
        ];
        Cubic { n, f }
    }

    /// The coplanarity function at time t, m³.
    pub(crate) fn f(&self, t: f64) -> f64 {
        let f = &self.f;
        f[0] + t * (f[1] + t * (f[2] + t * f[3]))
    }

    /// The normal at time t (not normalised), m².
    pub(crate) fn normal(&self, t: f64) -> Vector3<f64> {
        self.n[0] + (self.n[1] + self.n[2] * t) * t
    }

    /// Whether σ·f(t) ≥ near·|n(t)| for all t ∈ [0, 1], σ the sign of f(0): then one feature
    /// stays at least `near` (m) beyond the other's plane (or line) on its start side, and the
    /// features stay at least that far apart. A sufficient test: |n(t)| ≤ |n₀| + |n₁|·t + |n₂|·t²,
    /// and the cubic σ·f minus `near` times that bound is shown nonnegative by its Bernstein
    /// coefficients on [0, 1] or, failing that, on both halves. It lets pairs that rest h apart
    /// and slide along each other skip the conservative advancement, whose steps shrink with
    /// their tangential motion.
    pub(crate) fn stays_beyond(&self, near: f64) -> bool {
        let (f, n) = (&self.f, &self.n);
        if !(f[0] != 0.0) {
            return false;
        }
        let sigma = f[0].signum();
        // Power coefficients of g(t) = σ·f(t) − near·(|n₀| + |n₁|·t + |n₂|·t²).
        let g = [
            sigma * f[0] - near * n[0].norm(),
            sigma * f[1] - near * n[1].norm(),
            sigma * f[2] - near * n[2].norm(),
            sigma * f[3],
        ];
        let b = [
            g[0],
            g[0] + g[1] / 3.0,
            g[0] + (2.0 * g[1] + g[2]) / 3.0,
            g[0] + g[1] + g[2] + g[3],
        ];
        if b.iter().all(|&c| c >= 0.0) {
            return true;
        }
        if b[0] < 0.0 || b[3] < 0.0 {
            return false;
        }
        // De Casteljau at t = ½: the Bernstein coefficients of the two halves.
        let (m01, m12, m23) = (0.5 * (b[0] + b[1]), 0.5 * (b[1] + b[2]), 0.5 * (b[2] + b[3]));
        let (l2, r1) = (0.5 * (m01 + m12), 0.5 * (m12 + m23));
        [m01, l2, 0.5 * (l2 + r1), r1, m23].iter().all(|&c| c >= 0.0)
    }
}

impl Swept for Sweep {
    type At = [f64; 3];
    fn closest(&self, t: f64) -> ([f64; 3], f64) {
        self.closest_at(t)
    }
    fn frame(&self) -> [[Vector3<f64>; 2]; 3] {
        let [a, b, c] = self.tri;
        [span(&b, &a), span(&c, &a), span(&self.p, &a)]
    }
}

impl Swept for EdgeSweep {
    type At = (f64, f64);
    fn closest(&self, t: f64) -> ((f64, f64), f64) {
        let (s, u, d) = self.closest_at(t);
        ((s, u), d)
    }
    fn frame(&self) -> [[Vector3<f64>; 2]; 3] {
        let ([p0, p1], [q0, q1]) = (self.p, self.q);
        [span(&p1, &p0), span(&q1, &q0), span(&q0, &p0)]
    }
}

/// x − o over a step, as (value at t = 0, change over the step).
fn span(x: &[Vector3<f64>; 2], o: &[Vector3<f64>; 2]) -> [Vector3<f64>; 2] {
    [x[0] - o[0], (x[1] - x[0]) - (o[1] - o[0])]
}

/// Start and end positions of two edges over a step, m.
#[derive(Clone, Copy, Debug)]
pub(crate) struct EdgeSweep {
    /// Edge p's ends at t = 0 and t = 1.
    pub(crate) p: [[Vector3<f64>; 2]; 2],
    /// Edge q's ends at t = 0 and t = 1.
    pub(crate) q: [[Vector3<f64>; 2]; 2],
}

impl EdgeSweep {
    fn at(&self, t: f64) -> [Vector3<f64>; 4] {
        let lerp = |s: &[Vector3<f64>; 2]| s[0] + (s[1] - s[0]) * t;
        [lerp(&self.p[0]), lerp(&self.p[1]), lerp(&self.q[0]), lerp(&self.q[1])]
    }

    /// Parameters (s, u) of the closest points of the two segments at time t, and their
    /// distance, m.
    pub(crate) fn closest_at(&self, t: f64) -> (f64, f64, f64) {
        let [p0, p1, q0, q1] = self.at(t);
        segment_closest(&p0, &p1, &q0, &q1)
    }
}

/// A bound on the relative displacement over the step of two features whose particles move by
/// `a` and by `b` (m): the largest |a_i − b_j|, as a distance changes at most by it. (One square
/// root, of the largest square: the same number as the largest of the norms.)
pub fn relative_motion<const N: usize, const M: usize>(a: [Vector3<f64>; N], b: [Vector3<f64>; M]) -> f64 {
    let mut largest: f64 = 0.0;
    for da in &a {
        for db in &b {
            largest = largest.max((da - db).norm_squared());
        }
    }
    largest.sqrt()
}

/// Parameters (s, u) of the closest points of two segments (`segment_params`) and their
/// distance, m.
pub fn segment_closest(p0: &Vector3<f64>, p1: &Vector3<f64>, q0: &Vector3<f64>, q1: &Vector3<f64>) -> (f64, f64, f64) {
    let (s, u) = segment_params(p0, p1, q0, q1);
    (s, u, ((p0 + (p1 - p0) * s) - (q0 + (q1 - q0) * u)).norm())
}

/// Parameters (s, u) ∈ [0, 1]² of the closest points p0 + s·(p1 − p0) and q0 + u·(q1 − q0) of
/// two segments (Ericson, *Real-Time Collision Detection*, 5.1.9).
pub(crate) fn segment_params(p0: &Vector3<f64>, p1: &Vector3<f64>, q0: &Vector3<f64>, q1: &Vector3<f64>) -> (f64, f64) {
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

/// The roots in [0, 1] of a cubic f, ascending. The cubic's coefficients come from its values
/// at t = 0, ⅓, ⅔, 1; the zeros of its derivative split [0, 1] into monotone pieces, and each
/// piece whose ends differ in sign holds one root, refined on f itself.
pub(crate) fn cubic_roots(f: impl Fn(f64) -> f64) -> ([f64; 3], usize) {
    let (f0, f1, f2, f3) = (f(0.0), f(1.0 / 3.0), f(2.0 / 3.0), f(1.0));
    // Forward differences with s = 3t: f = f0 + d1·s + d2·s(s−1)/2 + d3·s(s−1)(s−2)/6.
    let (d1, d2, d3) = (f1 - f0, f2 - 2.0 * f1 + f0, f3 - 3.0 * f2 + 3.0 * f1 - f0);
    let c1 = 3.0 * (d1 - d2 / 2.0 + d3 / 3.0);
    let c2 = 9.0 * (d2 - d3) / 2.0;
    let c3 = 27.0 * d3 / 6.0;
    // f'(t) = 3c3·t² + 2c2·t + c1.
    let mut cuts = [0.0, 1.0, 1.0, 1.0];
    let mut n = 1;
    let (qa, qb, qc) = (3.0 * c3, 2.0 * c2, c1);
    let scale = qa.abs().max(qb.abs()).max(qc.abs());
    if scale > 0.0 {
        if qa.abs() > 1e-12 * scale {
            let disc = qb * qb - 4.0 * qa * qc;
            if disc > 0.0 {
                let r = disc.sqrt();
                let q = -0.5 * (qb + qb.signum() * r);
                let (mut t1, mut t2) = (q / qa, if q != 0.0 { qc / q } else { q / qa });
                if t1 > t2 {
                    std::mem::swap(&mut t1, &mut t2);
                }
                for t in [t1, t2] {
                    if t > 0.0 && t < 1.0 {
                        cuts[n] = t;
                        n += 1;
                    }
                }
            }
        } else if qb != 0.0 {
            let t = -qc / qb;
            if t > 0.0 && t < 1.0 {
                cuts[n] = t;
                n += 1;
            }
        }
    }
    cuts[n] = 1.0;
    let (mut roots, mut count) = ([0.0; 3], 0);
    let mut f_lo = f0;
    for k in 0..n {
        let (lo, hi) = (cuts[k], cuts[k + 1]);
        let f_hi = if hi == 1.0 { f3 } else { f(hi) };
        let root = if f_lo == 0.0 {
            Some(lo)
        } else if (f_lo > 0.0) != (f_hi > 0.0) && f_hi != 0.0 {
            Some(regula_falsi(&f, lo, hi, f_lo, f_hi))
        } else if f_hi == 0.0 && hi == 1.0 {
            Some(1.0)
        } else {
            None
        };
        if let Some(t) = root {
            if count < 3 && (count == 0 || t > roots[count - 1]) {
                roots[count] = t;
                count += 1;
            }
        }
        f_lo = f_hi;
    }
    (roots, count)
}

/// The root in [lo, hi] of f, which has opposite signs f_lo and f_hi at the ends: safeguarded
/// regula falsi (Illinois) to 1e-15.
fn regula_falsi(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64, mut f_lo: f64, mut f_hi: f64) -> f64 {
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

#[cfg(test)]
mod tests {
    use super::cubic_roots;

    #[test]
    fn a_cubic_with_three_roots_in_the_step_gives_all_three() {
        let (r, n) = cubic_roots(|t| (t - 0.1) * (t - 0.5) * (t - 0.9));
        assert_eq!(n, 3);
        for (got, want) in r.iter().zip([0.1, 0.5, 0.9]) {
            assert!((got - want).abs() < 1e-14, "{got} vs {want}");
        }
    }

    #[test]
    fn roots_outside_the_step_and_double_roots_are_left_out_or_found_once() {
        assert_eq!(cubic_roots(|t| (t + 1.0) * (t - 2.0) * (t - 3.0)).1, 0);
        // Touching zero without crossing (a double root) is not a sign change.
        assert_eq!(cubic_roots(|t| (t - 0.4) * (t - 0.4) + 1e-9).1, 0);
        let (r, n) = cubic_roots(|t| 2.0 * (t - 0.25));
        assert_eq!(n, 1);
        assert!((r[0] - 0.25).abs() < 1e-15);
        let (r, n) = cubic_roots(|t| t * (t - 0.7));
        assert_eq!(n, 2);
        assert!(r[0] == 0.0 && (r[1] - 0.7).abs() < 1e-15, "{r:?}");
    }
}
