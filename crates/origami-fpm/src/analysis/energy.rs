//! Energy bookkeeping (eq. 10, app. C with the errata of `docs/design/paper-notes.md`).
//!
//! Spring energy per crease is U = ½·k·ℓ·(θ − θN)² (app. C drops the ½). Stored = Σ U at the
//! start; remaining = Σ U now; released = stored − remaining. Damping work is the time
//! integral Σ_q ∫ μ·m_q·v_q² dt. The balance W_rel = ΔW_strain + W_kin + W_damp (eq. 10) holds
//! for the discrete scheme up to O(Δt²); ΔW_strain is the strain energy gained since the start
//! (the opening of the folded Resch state strains the bars very slightly). Neutral-angle ramps
//! do work on the springs, W_act = Σ ∫ ∂U/∂θN dθN, which joins the released energy.

use crate::forces::Forces;
use crate::model::Model;
use crate::state::State;
use serde::Serialize;

/// The energy terms at one time, J.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct EnergySample {
    /// Time of the sample, s.
    pub time: f64,
    /// Spring energy at the start, W_spr.
    pub stored: f64,
    /// Released spring energy, W_rel = stored − remaining.
    pub released: f64,
    /// Spring energy left, W_rem.
    pub remaining: f64,
    /// Bar strain energy, W_strain.
    pub strain: f64,
    /// Kinetic energy, W_kin.
    pub kinetic: f64,
    /// Accumulated damping work, W_damp.
    pub damping: f64,
    /// Energy taken out by contact forces, W_con.
    pub contact: f64,
    /// Work put into the springs by neutral-angle ramps, W_act.
    pub actuation: f64,
    /// Energy taken out by the implicit method's numerical dissipation, W_num (0 for the
    /// explicit method).
    pub numerical: f64,
}

impl EnergySample {
    /// Takes the energies of the configuration the last step started from (t_{n−1}): the
    /// potentials the last force evaluation left in `forces`, the velocity `state.velocity`
    /// that step defined, and the damping work accumulated to that time.
    pub fn take(model: &Model, state: &State, forces: &Forces, stored: f64) -> EnergySample {
        let remaining: f64 = forces.crease_energy.iter().sum();
        let strain: f64 = forces.bar_energy.iter().sum();
        let kinetic: f64 = 0.5
            * state
                .velocity
                .iter()
                .zip(&model.particle_mass)
                .map(|(v, m)| m * v.norm_squared())
                .sum::<f64>();
        // The explicit velocity is that of t_{n−1}; the implicit one that of the state's time.
        let time = if model.implicit() {
            state.time
        } else {
            state.step.saturating_sub(1) as f64 * model.opt.dt
        };
        EnergySample {
            time,
            stored,
            released: stored - remaining,
            remaining,
            strain,
            kinetic,
            damping: state.damping_work,
            contact: state.contact_work,
            actuation: state.actuation_work,
            numerical: state.numerical_dissipation,
        }
    }

    /// Mechanical energy of the system: remaining spring + strain + kinetic, J (constant when
    /// μ = 0).
    pub fn total(&self) -> f64 {
        self.remaining + self.strain + self.kinetic
    }
}

/// Running record of the energy balance over a run.
#[derive(Clone, Debug, Default, Serialize)]
pub struct EnergyLedger {
    /// Strain energy of the start configuration, J.
    pub strain0: f64,
    /// Largest released energy seen, J.
    pub max_released: f64,
    /// Largest |W_rel − (ΔW_strain + W_kin + W_damp)| seen, J.
    pub max_imbalance: f64,
    /// Every sample, in time order.
    pub history: Vec<EnergySample>,
}

impl EnergyLedger {
    /// Records a sample; the first one fixes the start strain energy.
    pub fn record(&mut self, s: EnergySample) {
        if self.history.is_empty() {
            self.strain0 = s.strain;
        }
        self.max_released = self.max_released.max(s.released);
        self.max_imbalance = self.max_imbalance.max(self.imbalance(&s).abs());
        self.history.push(s);
    }

    /// W_rel + W_act − (ΔW_strain + W_kin + W_damp + W_con + W_num) of one sample, J.
    pub fn imbalance(&self, s: &EnergySample) -> f64 {
        s.released + s.actuation - (s.strain - self.strain0 + s.kinetic + s.damping + s.contact + s.numerical)
    }

    /// Balance error: max over time of |imbalance| / max over time of W_rel (W_rel passes
    /// through 0 when creases overshoot, so its current value is no scale). 0 if nothing was
    /// released.
    pub fn balance_error(&self) -> f64 {
        if self.max_released > 0.0 {
            self.max_imbalance / self.max_released
        } else {
            0.0
        }
    }
}
