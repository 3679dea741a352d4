//! What a run reports: why it ended, its energy ledger and its costs.

use crate::analysis::energy::{EnergyLedger, EnergySample};
use crate::error::{Error, Instability, Result};
use crate::integrator::{ImplicitStats, RigidStats};

/// Why a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// Kinetic energy stayed below `rest_tolerance` × its peak for `rest_window` seconds
    /// (counted after the last lock release or ramp).
    Rest,
    /// Simulated time reached `t_end`.
    TEnd,
    /// The observer asked to stop (e.g. Ctrl-C).
    Interrupted,
    /// The solver stopped before producing non-finite or unphysical numbers
    /// ([`RunReport::instability`] says why).
    Unstable,
}

impl StopReason {
    /// Name used in summaries.
    pub fn name(self) -> &'static str {
        match self {
            StopReason::Rest => "rest",
            StopReason::TEnd => "t_end",
            StopReason::Interrupted => "interrupted",
            StopReason::Unstable => "unstable",
        }
    }
}

/// The summary's `rest`: whether the rest state a run stopped at is a minimum of the energy
/// (the tangent stiffness's lowest eigenvalue, [`crate::analysis::stiffness`]).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct RestCheck {
    /// The smallest eigenvalue of ∇²U at rest, the rigid-body modes removed, N/m.
    pub min_eigenvalue: f64,
    /// Pushes along an unstable mode before this rest (`solver.settle = "stable"`).
    pub perturbations: u32,
    /// Whether the rest state is a minimum (`min_eigenvalue` ≥ 0 up to rounding).
    pub stable: bool,
}

/// The outcome of a run.
#[derive(Clone, Debug)]
pub struct RunReport {
    /// Why it ended.
    pub stop_reason: StopReason,
    /// Steps taken.
    pub steps: u64,
    /// Simulated time, s.
    pub sim_time: f64,
    /// Wall-clock time of the loop, s.
    pub wall_time_s: f64,
    /// Threads of the pool the run used.
    pub threads: usize,
    /// Energy samples and the balance (finite samples only).
    pub energy: EnergyLedger,
    /// Rigid bars: what the projection cost.
    pub rigid: Option<RigidStats>,
    /// The implicit method: what its steps cost.
    pub implicit: Option<ImplicitStats>,
    /// Largest bar strain |ℓ − ℓ0|/ℓ0 over the samples.
    pub peak_bar_strain: f64,
    /// Why the run was stopped as unstable, if it was.
    pub instability: Option<Instability>,
    /// At rest: whether the state is a minimum; `None` for any other end, or where the
    /// stiffness does not apply (rigid bars).
    pub rest: Option<RestCheck>,
}

impl RunReport {
    /// `Err(Error::Unstable)` if the run was stopped as unstable, else the report.
    pub fn check(self) -> Result<RunReport> {
        match self.instability {
            Some(i) => Err(Error::Unstable(i)),
            None => Ok(self),
        }
    }

    /// The last energy sample.
    pub fn final_energy(&self) -> EnergySample {
        self.energy.history.last().copied().unwrap_or_default()
    }
}
