//! The corrections of one detection pass, solved together.
//!
//! Every penetration the pass found is a row: two features A = Σ α·x and B = Σ β·x (a vertex
//! and a panel point, or two edge points) whose separation along the unit normal n must change
//! by −δ (the depth plus the push of 2·tolerance). With the correction Δx = M⁻¹·Jᵀ·μ, where row
//! k of J holds c·n for each of its particles (c = α on A's side, −β on B's), all rows hold at
//! once when (J·M⁻¹·Jᵀ)·μ = −δ. A row alone gives μ = −δ/(Σ c²/m): eqs. (8)–(9) with the
//! virtual particle's effective mass ([`super::response`]). Rows sharing particles (a vertex
//! wedged between closing panels, a panel pressed by several vertices, the coincident vertices
//! of the folded Resch state) are coupled; the system is solved by conjugate gradients, which
//! treats every row alike (order-independent, so a symmetric unfolding stays symmetric) and
//! converges in a few iterations where scaling each row's own correction down by its load (an
//! under-relaxed Jacobi step) needs hundreds of passes. Contact only pushes: a row whose
//! multiplier comes out pulling (μ > 0) is dropped, and the next pass re-detects.
//!
//! With a mobility (rigid bars, which couple every particle) the last pass's contacts join a
//! pass's solve as kept inequalities ([`Rows::add_kept`]): one that holds enters the active
//! set only when the other rows' correction would break it, one broken again starts in it.
//! That limits how far a pass undoes the last one's events (to the regularisation's share,
//! along their linearised normals).

use super::probe::{count, Count};
use nalgebra::Vector3;

/// How particles respond to a push when something else constrains their motion (rigid bars):
/// it turns the free response u = M⁻¹·f (m per unit multiplier, every particle) into the
/// constrained one in place. Solving the rows with it corrects contact and that constraint
/// together, where alternating the two converges slowly on nearly conflicting contacts.
pub(crate) trait Mobility {
    /// u ← the constrained response to the forces whose free response is u.
    fn constrain(&mut self, u: &mut [Vector3<f64>]);
}

/// Most conjugate-gradient iterations per pass (the next pass continues from the result).
const MAX_ITERATIONS: usize = 200;

/// Most active-set rounds per pass.
const MAX_ROUNDS: usize = 8;

/// Relative residual at which the iterations stop.
const RELATIVE_TOLERANCE: f64 = 1e-10;

/// The same with a mobility, whose iterations each cost a bar solve. The regularisation
/// leaves every row a few per cent unmet anyway, for the next pass to remove, so iterating
/// further would only refine what the next pass corrects again.
const MOBILITY_TOLERANCE: f64 = 1e-6;

/// Tikhonov term, relative to each row's own Σc²/m: rows that are nearly the same constraint
/// with slightly different targets (a touch seen by a vertex–panel and an edge–edge pair)
/// would otherwise need huge opposite multipliers. Each row is then met to within this
/// fraction per pass; the next pass removes the rest.
const REGULARISATION: f64 = 0.05;

/// One row: `len` entries from `first`, depth δ to remove, m (> 0 except for a kept row).
#[derive(Clone, Copy, Debug)]
struct Row {
    first: u32,
    len: u32,
    delta: f64,
    /// Σ |j|²/m of the row (its diagonal entry), 1/kg.
    diag: f64,
    /// A kept inequality of an earlier pass: one that holds now (δ ≤ 0: it may close by up
    /// to −δ) joins the active set when the others' correction would break it; one broken
    /// again (δ > 0) starts in it, like a new row.
    kept: bool,
}

/// The rows of a pass and the buffers of their solve.
#[derive(Clone, Debug, Default)]
pub(crate) struct Rows {
    rows: Vec<Row>,
    /// (entries) particle and its block j of the row (c·n for a pair row, c = α or −β;
    /// dimensionless).
    entries: Vec<(u32, Vector3<f64>)>,
    /// (particles) M⁻¹·Jᵀ·v for the current vector v, m per unit multiplier.
    u: Vec<Vector3<f64>>,
    /// (particles) Jᵀ·μ of the solution on the rows' particles, kg·m.
    force: Vec<Vector3<f64>>,
    /// Particles that appear in some row, each once, in first-seen order.
    particles: Vec<u32>,
    /// (particles) whether a particle is in `particles`.
    seen: Vec<bool>,
    /// (rows) multipliers μ and the CG vectors.
    mu: Vec<f64>,
    /// (rows) whether a row is in the active set.
    active: Vec<bool>,
    r: Vec<f64>,
    /// (rows) the preconditioned residual D⁻¹·r (also the buffer of `activate_broken`), and
    /// D⁻¹ (empty without a preconditioner).
    z: Vec<f64>,
    inv_diag: Vec<f64>,
    p: Vec<f64>,
    ap: Vec<f64>,
}

impl Rows {
    /// Adds the row "move A − B by −gap", gap = n·δ, for A and B given as (particle, weight).
    pub(crate) fn add(&mut self, a: &[(u32, f64)], b: &[(u32, f64)], gap: Vector3<f64>) {
        let delta = gap.norm();
        if !(delta > 0.0 && delta.is_finite()) {
            return;
        }
        self.add_pair(a, b, gap / delta, delta, false);
    }

    /// Adds the inequality "A − B may move by at most −δ along the unit `direction`" for a
    /// contact that an earlier pass of the round solved: δ ≤ 0 where it holds now (it may
    /// close by up to −δ), and then it stays out of the solve unless the other rows'
    /// correction would break it ([`Rows::solve`]); δ > 0 where it is broken again, and then
    /// it starts in the active set.
    pub(crate) fn add_kept(&mut self, a: &[(u32, f64)], b: &[(u32, f64)], direction: Vector3<f64>, delta: f64) {
        if delta.is_finite() && direction.iter().all(|c| c.is_finite()) {
            self.add_pair(a, b, direction, delta, true);
        }
    }

    fn add_pair(&mut self, a: &[(u32, f64)], b: &[(u32, f64)], n: Vector3<f64>, delta: f64, kept: bool) {
        let first = self.entries.len() as u32;
        self.entries.extend(a.iter().map(|&(p, w)| (p, n * w)));
        self.entries.extend(b.iter().map(|&(p, w)| (p, n * -w)));
        self.rows.push(Row {
            first,
            len: (a.len() + b.len()) as u32,
            delta,
            diag: 0.0,
            kept,
        });
    }

    /// Adds the row "raise g by δ" (δ > 0, m) for a constraint g ≥ target whose gradient
    /// ∂g/∂x (dimensionless) is given per particle: one row for a constraint that moves every
    /// particle in its own direction (a closing hinge's dihedral, scaled to a length).
    /// With `kept`, an inequality of an earlier pass, as in [`Rows::add_kept`] (any δ).
    pub(crate) fn add_gradient(&mut self, gradient: &[(u32, Vector3<f64>)], delta: f64, kept: bool) {
        let ok = if kept {
            delta.is_finite()
        } else {
            delta > 0.0 && delta.is_finite()
        };
        if !ok || gradient.iter().any(|(_, g)| !g.iter().all(|c| c.is_finite())) {
            return;
        }
        let first = self.entries.len() as u32;
        // J·Δx = −δ with J = −∂g/∂x: the same sign convention as a pair row.
        self.entries.extend(gradient.iter().map(|&(p, g)| (p, -g)));
        self.rows.push(Row {
            first,
            len: gradient.len() as u32,
            delta,
            diag: 0.0,
            kept,
        });
    }

    /// Solves the rows with inverse masses `inv_mass` (1/kg, per particle), constrained by
    /// `mobility` if given, and calls `apply(particle, Δx, Jᵀ·μ)` once per moved particle, in
    /// a fixed order (rows' particles first, then, with a mobility, the others by id); Jᵀ·μ
    /// (kg·m) is the row forces' share of the particle, c1·f_con. Clears the rows.
    pub(crate) fn solve(
        &mut self,
        inv_mass: &[f64],
        mut mobility: Option<&mut dyn Mobility>,
        mut apply: impl FnMut(u32, Vector3<f64>, Vector3<f64>),
    ) {
        let n = inv_mass.len();
        count(Count::Solves, 1);
        count(Count::Rows, self.rows.len());
        if self.u.len() != n {
            self.u = vec![Vector3::zeros(); n];
            self.force = vec![Vector3::zeros(); n];
            self.seen = vec![false; n];
        }
        for &(p, _) in &self.entries {
            if !self.seen[p as usize] {
                self.seen[p as usize] = true;
                self.particles.push(p);
            }
        }
        for row in self.rows.iter_mut() {
            let e = &self.entries[row.first as usize..(row.first + row.len) as usize];
            row.diag = e.iter().map(|&(q, j)| j.norm_squared() * inv_mass[q as usize]).sum();
        }
        let m = self.rows.len();
        self.mu.clear();
        self.mu.resize(m, 0.0);
        self.active.clear();
        // A row whose particles are all held cannot move (the other rows can still); a kept
        // inequality that holds starts out of the set.
        self.active
            .extend(self.rows.iter().map(|r| r.diag > 0.0 && (!r.kept || r.delta > 0.0)));
        let inequalities = self.rows.iter().any(|r| r.kept);
        // Active set: solve the active rows, drop those that come out pulling, add the kept
        // inequalities the solution breaks, solve again. The test for broken rows uses the
        // multipliers of the solve the dropped rows were still in, so a dropped kept row can
        // come straight back, and such a solve cycles between two sets until MAX_ROUNDS ends
        // it. Testing for broken rows only in rounds that dropped nothing would end the cycles
        // sooner, but leaves more steps to the impact zones and a larger energy-balance error
        // (docs/design/decisions.md, "Rigid bars with contact").
        for _ in 0..MAX_ROUNDS {
            self.conjugate_gradients(inv_mass, &mut mobility);
            let mut changed = false;
            for k in 0..m {
                if self.active[k] && self.mu[k] > 0.0 {
                    self.active[k] = false;
                    changed = true;
                }
            }
            if inequalities {
                changed |= self.activate_broken(inv_mass, &mut mobility);
            }
            if !changed {
                break;
            }
        }
        for (mu, &on) in self.mu.iter_mut().zip(&self.active) {
            if !on || *mu > 0.0 {
                *mu = 0.0;
            }
        }
        let Rows {
            rows,
            entries,
            u,
            particles,
            mu,
            seen,
            force,
            ..
        } = self;
        scatter(rows, entries, inv_mass, particles, u, mu, &mut mobility);
        let ok = |dx: &Vector3<f64>| *dx != Vector3::zeros() && dx.iter().all(|c| c.is_finite());
        // The row forces Jᵀ·μ on the rows' particles; with a mobility the others only follow.
        for &q in particles.iter() {
            force[q as usize] = Vector3::zeros();
        }
        for (row, &m) in rows.iter().zip(mu.iter()) {
            for &(q, j) in &entries[row.first as usize..(row.first + row.len) as usize] {
                force[q as usize] += j * m;
            }
        }
        for &q in particles.iter() {
            if ok(&u[q as usize]) {
                apply(q, u[q as usize], force[q as usize]);
            }
        }
        if mobility.is_some() {
            for q in 0..u.len() {
                if !seen[q] && ok(&u[q]) {
                    apply(q as u32, u[q], Vector3::zeros());
                }
            }
        }
        for &q in particles.iter() {
            self.seen[q as usize] = false;
        }
        self.particles.clear();
        self.rows.clear();
        self.entries.clear();
    }
}

impl Rows {
    /// Adds to the active set the kept inequalities that the correction of the current μ
    /// (pulling rows counted as zero) breaks, J·Δx > −δ; true if any was added.
    fn activate_broken(&mut self, inv_mass: &[f64], mobility: &mut Option<&mut dyn Mobility>) -> bool {
        self.z.clear();
        let v = self.mu.iter().zip(&self.active);
        self.z
            .extend(v.map(|(&mu, &on)| if on && mu <= 0.0 { mu } else { 0.0 }));
        let Rows {
            rows,
            entries,
            u,
            particles,
            active,
            z,
            ..
        } = self;
        scatter(rows, entries, inv_mass, particles, u, z, mobility);
        let mut added = false;
        for (k, row) in rows.iter().enumerate() {
            if active[k] || !row.kept || row.diag <= 0.0 {
                continue;
            }
            let e = &entries[row.first as usize..(row.first + row.len) as usize];
            let s: f64 = e.iter().map(|&(q, j)| j.dot(&u[q as usize])).sum();
            if s + row.delta > 0.0 {
                active[k] = true;
                added = true;
            }
        }
        added
    }

    /// μ for the active rows by conjugate gradients (inactive rows: μ = 0). With a mobility,
    /// preconditioned by the rows' free diagonals Σ|j|²/m (Jacobi): each iteration then costs
    /// a bar solve, and the scaling saves iterations; without one the iterations are cheap and
    /// unpreconditioned.
    fn conjugate_gradients(&mut self, inv_mass: &[f64], mobility: &mut Option<&mut dyn Mobility>) {
        let m = self.rows.len();
        let jacobi = mobility.is_some();
        let tolerance = if jacobi { MOBILITY_TOLERANCE } else { RELATIVE_TOLERANCE };
        self.r.clear();
        for (row, &on) in self.rows.iter().zip(&self.active) {
            self.r.push(if on { -row.delta } else { 0.0 });
        }
        for k in 0..m {
            self.mu[k] = 0.0;
        }
        self.inv_diag.clear();
        if jacobi {
            let d = self.rows.iter().map(|row| 1.0 / ((1.0 + REGULARISATION) * row.diag));
            self.inv_diag.extend(d);
        }
        // z = D⁻¹·r; without the preconditioner z is r itself, and rz = rr.
        let precondition = |r: &[f64], inv_diag: &[f64], z: &mut Vec<f64>| {
            z.clear();
            z.extend(
                r.iter()
                    .zip(inv_diag)
                    .map(|(r, d)| if d.is_finite() { r * d } else { 0.0 }),
            );
        };
        if jacobi {
            precondition(&self.r, &self.inv_diag, &mut self.z);
            self.p.clone_from(&self.z);
        } else {
            self.p.clone_from(&self.r);
        }
        self.ap.resize(m, 0.0);
        let bnorm = self.r.iter().map(|x| x * x).sum::<f64>().sqrt();
        let mut rr: f64 = self.r.iter().map(|x| x * x).sum();
        let mut rz: f64 = if jacobi {
            self.r.iter().zip(&self.z).map(|(x, z)| x * z).sum()
        } else {
            rr
        };
        for _ in 0..MAX_ITERATIONS.min(2 * m + 10) {
            if rr.sqrt() <= tolerance * bnorm {
                break;
            }
            count(Count::Iterations, 1);
            let Rows {
                rows,
                entries,
                u,
                particles,
                p,
                ap,
                active,
                ..
            } = self;
            multiply(rows, entries, inv_mass, particles, active, u, p, ap, mobility);
            let pap: f64 = p.iter().zip(ap.iter()).map(|(x, y)| x * y).sum();
            if pap.is_nan() || pap <= 0.0 {
                break;
            }
            let alpha = rz / pap;
            for (mu, &p) in self.mu.iter_mut().zip(self.p.iter()) {
                *mu += alpha * p;
            }
            for (r, &ap) in self.r.iter_mut().zip(self.ap.iter()) {
                *r -= alpha * ap;
            }
            rr = self.r.iter().map(|x| x * x).sum();
            let rz_new = if jacobi {
                precondition(&self.r, &self.inv_diag, &mut self.z);
                self.r.iter().zip(&self.z).map(|(x, z)| x * z).sum()
            } else {
                rr
            };
            let beta = rz_new / rz;
            rz = rz_new;
            let z = if jacobi { &self.z } else { &self.r };
            for (p, &z) in self.p.iter_mut().zip(z.iter()) {
                *p = z + beta * *p;
            }
        }
    }
}

/// u = M⁻¹·Jᵀ·v over the rows' particles; with a mobility, its constrained response over all
/// particles.
fn scatter(
    rows: &[Row],
    entries: &[(u32, Vector3<f64>)],
    inv_mass: &[f64],
    particles: &[u32],
    u: &mut [Vector3<f64>],
    v: &[f64],
    mobility: &mut Option<&mut dyn Mobility>,
) {
    if mobility.is_some() {
        u.fill(Vector3::zeros());
    } else {
        for &q in particles {
            u[q as usize] = Vector3::zeros();
        }
    }
    for (row, &vk) in rows.iter().zip(v) {
        for &(q, j) in &entries[row.first as usize..(row.first + row.len) as usize] {
            u[q as usize] += j * (vk * inv_mass[q as usize]);
        }
    }
    if let Some(m) = mobility {
        m.constrain(u);
    }
}

/// out = J·M⁻¹·Jᵀ·v.
#[allow(clippy::too_many_arguments)]
fn multiply(
    rows: &[Row],
    entries: &[(u32, Vector3<f64>)],
    inv_mass: &[f64],
    particles: &[u32],
    active: &[bool],
    u: &mut [Vector3<f64>],
    v: &[f64],
    out: &mut [f64],
    mobility: &mut Option<&mut dyn Mobility>,
) {
    scatter(rows, entries, inv_mass, particles, u, v, mobility);
    for (k, (row, o)) in rows.iter().zip(out.iter_mut()).enumerate() {
        if !active[k] {
            *o = 0.0;
            continue;
        }
        let mut s = 0.0;
        for &(q, j) in &entries[row.first as usize..(row.first + row.len) as usize] {
            s += j.dot(&u[q as usize]);
        }
        *o = s + REGULARISATION * row.diag * v[k];
    }
}

#[cfg(test)]
mod tests {
    use super::{Mobility, Rows};
    use nalgebra::Vector3;

    /// A rigid bar along x between particles 0 and 3 (equal masses): the constrained response
    /// keeps their x displacements equal (the mean of the free ones); y and z stay free.
    struct BarAlongX;

    impl Mobility for BarAlongX {
        fn constrain(&mut self, u: &mut [Vector3<f64>]) {
            let mean = 0.5 * (u[0].x + u[3].x);
            (u[0].x, u[3].x) = (mean, mean);
        }
    }

    #[test]
    fn with_a_mobility_the_rows_meet_the_constrained_response_and_the_others_follow() {
        // Row A pushes particle 0 (1 kg) 1 m along +x off a fixed wall (particle 2); row B
        // pushes particle 1 (1 kg) 0.5 m along +y off it. The bar makes particle 0 answer a
        // push along x as 2 kg: (0.5 + 0.05·1)·μ_A = −1, so particles 0 and 3 move 0.5·|μ_A| =
        // 1/1.1 m along x, particle 3 in no row. Row B meets the free response: (1 + 0.05)·μ_B
        // = −0.5. The preconditioner (rows' free diagonals) leaves the solution as it is.
        let (x, y) = (Vector3::x(), Vector3::y());
        let mut rows = Rows::default();
        rows.add(&[(0, 1.0)], &[(2, 1.0)], -x);
        rows.add(&[(1, 1.0)], &[(2, 1.0)], -0.5 * y);
        let mut moved = [Vector3::zeros(); 4];
        let mut force = [Vector3::zeros(); 4];
        let mut bar = BarAlongX;
        rows.solve(&[1.0, 1.0, 0.0, 1.0], Some(&mut bar), |p, dx, f| {
            moved[p as usize] = dx;
            force[p as usize] = f;
        });
        let close = |a: Vector3<f64>, b: Vector3<f64>| (a - b).norm() < 1e-9;
        assert!(close(moved[0], x / 1.1), "{:?}", moved[0]);
        assert!(close(moved[3], x / 1.1), "{:?}", moved[3]);
        assert!(close(moved[1], y * (0.5 / 1.05)), "{:?}", moved[1]);
        assert_eq!(moved[2], Vector3::zeros());
        // The row forces Jᵀ·μ only on the rows' particles (the bar's share is not contact).
        assert!(close(force[0], x * (1.0 / 0.55)), "{:?}", force[0]);
        assert_eq!(force[3], Vector3::zeros());
    }

    /// Particle 0 (1 kg) is pushed 1 m along +x off a fixed wall (particle 2); particle 1
    /// (1 kg) sits ahead of it, and a kept inequality lets the gap from 0 to 1 shrink by at
    /// most `slack`. Returns how far 0 and 1 moved along x.
    fn push_with_kept(slack: f64) -> (f64, f64) {
        let x = Vector3::x();
        let mut rows = Rows::default();
        rows.add(&[(0, 1.0)], &[(2, 1.0)], -x);
        rows.add_kept(&[(1, 1.0)], &[(0, 1.0)], -x, -slack);
        let mut moved = [0.0; 3];
        rows.solve(&[1.0, 1.0, 0.0], None, |p, dx, _| moved[p as usize] = dx.x);
        (moved[0], moved[1])
    }

    #[test]
    fn a_kept_inequality_joins_the_solve_only_when_the_others_would_break_it() {
        // Loose: the push alone closes the gap by 1/(1 + 0.05) m (the regularisation), within
        // the 2 m allowed, so particle 1 stays.
        let (a, b) = push_with_kept(2.0);
        assert!((a - 1.0 / 1.05).abs() < 1e-9, "{a}");
        assert_eq!(b, 0.0);
        // Tight: the gap may close by 0.1 m only, so the push carries particle 1 along. Both
        // rows active, (J·M⁻¹·Jᵀ + 0.05·diag)·μ = −δ: [[1.05, −1], [−1, 2.1]]·μ = [−1, 0.1],
        // and Δx0 = μ_B − μ_A, Δx1 = −μ_B (the regularisation lets the gap close by 0.174).
        let (a, b) = push_with_kept(0.1);
        let mu_a = -2.0 / (2.1 * 1.05 - 1.0);
        let mu_b = 1.05 * mu_a + 1.0;
        assert!((a - (mu_b - mu_a)).abs() < 1e-9, "{a}");
        assert!((b + mu_b).abs() < 1e-9, "{b}");
        assert!(a - b > 0.1 && a - b < 0.18, "gap closed by {}", a - b);
    }
}
