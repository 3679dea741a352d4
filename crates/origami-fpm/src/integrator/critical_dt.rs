//! Estimate of the critical time step of the central difference, ω_max·Δt ≤ 2.

use crate::geometry::dihedral_and_gradient;
use crate::model::Model;

/// Stability bounds of one model, s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CriticalDt {
    /// Bars (infinite for rigid bars): Gershgorin bound ω² ≤ max_p 2·Σ_bars(p) (EA/ℓ0)/m_p (each row of M⁻¹K holds a
    /// particle's bar stiffnesses once on the diagonal and once off it): conservative.
    pub bars: f64,
    /// Creases: Gershgorin bound of the springs' stiffness over the masses (see the code).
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
    // Creases: Gershgorin bound of M⁻¹·Σ_c k·ℓ·g·gᵀ (g = ∂θ/∂x at the start configuration,
    // where the distances to the hinges are those of every rigid folding): row p holds
    // k·ℓ·|g_p|·Σ_q |g_q|. Scaled by 1 + |θ0 − θN|: the spring's geometric stiffness
    // k·ℓ·(θ − θN)·∂²θ/∂x² is of the same order times the angle still to unfold (to a ramp's
    // target, if that is farther).
    let x = &model.particle_initial;
    let mut crease_row = vec![0.0; model.particles()];
    for (c, n) in model.crease_nodes.iter().enumerate() {
        let [i, j, k, l] = n.map(|p| p as usize);
        let (_, g) = dihedral_and_gradient(&x[i], &x[j], &x[k], &x[l]);
        let kl = model.crease_stiffness[c] * model.crease_length[c];
        let target = model
            .crease_ramps
            .iter()
            .find(|r| r.crease as usize == c)
            .map_or(model.crease_neutral[c], |r| r.to);
        let spread = 1.0
            + (model.crease_initial[c] - model.crease_neutral[c])
                .abs()
                .max((model.crease_initial[c] - target).abs());
        let sum: f64 = g.iter().map(|v| v.norm()).sum();
        for (s, &p) in n.iter().enumerate() {
            crease_row[p as usize] += kl * spread * g[s].norm() * sum;
        }
    }
    let omega2_creases = crease_row
        .iter()
        .zip(&model.particle_mass)
        .map(|(k, m)| k / m)
        .fold(0.0, f64::max);
    let bound = |w2: f64| {
        if w2 > 0.0 {
            2.0 / w2.sqrt()
        } else {
            f64::INFINITY
        }
    };
    let bars = if model.elastic_bars() {
        bound(omega2_bars)
    } else {
        f64::INFINITY
    };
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
