//! Estimate of the critical time step of the central difference, ω_max·Δt ≤ 2.

use crate::model::Model;

/// Stability bounds of one model, s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CriticalDt {
    /// Bars: Gershgorin bound ω² ≤ max_p 2·Σ_bars(p) (EA/ℓ0)/m_p (each row of M⁻¹K holds a
    /// particle's bar stiffnesses once on the diagonal and once off it): conservative.
    pub bars: f64,
    /// Creases: ω² = k·ℓ·(1/I_i + 1/I_l), with I = m·d² the wing tip's inertia about the hinge.
    pub creases: f64,
    /// Damping: μ·Δt < 2 (infinite without damping).
    pub damping: f64,
    /// The smallest of the three.
    pub value: f64,
}

/// The critical time step of `model` at its start configuration.
pub fn critical_dt(model: &Model) -> CriticalDt {
    let mut stiffness = vec![0.0; model.particles()];
    for (b, n) in model.bar_nodes.iter().enumerate() {
        let k = model.bar_ea[b] / model.bar_rest_length[b];
        stiffness[n[0] as usize] += k;
        stiffness[n[1] as usize] += k;
    }
    let omega2_bars = stiffness
        .iter()
        .zip(&model.particle_mass)
        .map(|(k, m)| 2.0 * k / m)
        .fold(0.0, f64::max);
    let x = &model.particle_flat;
    let mut omega2_creases: f64 = 0.0;
    for (c, n) in model.crease_nodes.iter().enumerate() {
        let (j, k) = (x[n[1] as usize], x[n[2] as usize]);
        let axis = (k - j).normalize();
        let inertia = |p: u32| {
            let r = x[p as usize] - j;
            model.particle_mass[p as usize] * (r - axis * r.dot(&axis)).norm_squared()
        };
        let kl = model.crease_stiffness[c] * model.crease_length[c];
        omega2_creases = omega2_creases.max(kl * (1.0 / inertia(n[0]) + 1.0 / inertia(n[3])));
    }
    let bound = |w2: f64| {
        if w2 > 0.0 {
            2.0 / w2.sqrt()
        } else {
            f64::INFINITY
        }
    };
    let bars = bound(omega2_bars);
    let creases = bound(omega2_creases);
    let damping = if model.opt.damping > 0.0 {
        2.0 / model.opt.damping
    } else {
        f64::INFINITY
    };
    CriticalDt {
        bars,
        creases,
        damping,
        value: bars.min(creases).min(damping),
    }
}
