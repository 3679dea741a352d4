//! The report of a design (`origami-fpm design --report`, the Python `design(...).report`):
//! the fit reached, its verification, curvatures, the program and what limited it.

use super::forward::ForwardStats;
use super::optimize::Evaluation;
use super::verify::Verification;
use serde::Serialize;

/// A fit's error.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FitError {
    /// RMS distance of the tuck axis points to the target after alignment, m.
    pub rms_m: f64,
    /// `rms_m` over the pattern radius.
    pub rms_relative: f64,
}

/// The fit of the designed shape.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ShapeFit {
    /// RMS distance of the tuck axis points to the target after alignment, m.
    pub rms_m: f64,
    /// `rms_m` over the pattern radius.
    pub rms_relative: f64,
    /// The top surface's corrugation: the RMS about their mean of the top-triangle vertices'
    /// distances to the aligned target, m.
    pub corrugation_m: f64,
}

/// The best uniform program, the design's first stage.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Uniform {
    /// Its neutral angle, degrees.
    pub neutral_angle_deg: f64,
    /// Its fit (by continuation) over the pattern radius.
    pub rms_relative: f64,
}

/// Principal curvatures of a surface (the quadric fit of `analysis::curvature`'s convention:
/// a dome bulging towards +z has k1, k2 > 0).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Principal {
    /// Larger principal curvature, 1/m.
    pub k1: f64,
    /// Smaller principal curvature, 1/m.
    pub k2: f64,
    /// `"dome"`, `"saddle"`, `"cylinder"` or `"flat"`.
    pub class: String,
}

/// Target against achieved curvature.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CurvatureComparison {
    /// The target's (analytic, or of its surface under the aligned axis points).
    pub target: Principal,
    /// The achieved shape's axis points (the verified unfolding's where there is one).
    pub achieved: Principal,
}

/// One programmed variable.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Programmed {
    /// Its tucks.
    pub tucks: Vec<u32>,
    /// Its neutral angle, degrees.
    pub neutral_angle_deg: f64,
    /// `"lower"` or `"upper"` when it ends at a bound (within 0.05°).
    pub at_bound: Option<&'static str>,
}

/// The rest shape the optimisation ended on.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RestStability {
    /// Whether it is a minimum of the energy.
    pub stable: bool,
    /// The tangent stiffness's lowest eigenvalue (rigid-body modes removed), N/m.
    pub min_eigenvalue: f64,
}

/// Everything a design reports.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DesignReport {
    /// The target, in words.
    pub target: String,
    /// The tying of the variables.
    pub variables: String,
    /// Number of variables.
    pub variable_count: usize,
    /// The pattern radius the errors are relative to, m.
    pub pattern_radius_m: f64,
    /// The fit of the start program (uniform `design.start_deg`).
    pub start: FitError,
    /// The best uniform program (the first stage; none when the variables are uniform).
    pub uniform: Option<Uniform>,
    /// The fit of the designed program's rest shape reached by continuation.
    pub fit: ShapeFit,
    /// The full unfolding of the designed scene from the folded state.
    pub verification: Option<Verification>,
    /// Target against achieved curvature.
    pub curvature: CurvatureComparison,
    /// (tucks) the designed neutral angle of each tuck's Y creases, degrees.
    pub neutral_angles_deg: Vec<f64>,
    /// The variables' values and which end at a bound.
    pub program: Vec<Programmed>,
    /// Stability of the continuation's rest shape.
    pub rest: Option<RestStability>,
    /// L-BFGS iterations.
    pub iterations: u64,
    /// Forward solves and their cost.
    pub forward: ForwardStats,
    /// Why the optimiser stopped (in the round kept).
    pub stopped: String,
    /// Rounds of optimisation and verification (a round after the first goes on from the
    /// equilibrium the previous verification reached).
    pub rounds: usize,
    /// Whether the (verified) RMS is within `design.tolerance` of the pattern radius.
    pub reachable: bool,
    /// What limits the fit, in words (bounds that bind, a path-dependent or unstable end state).
    pub limits: Vec<String>,
    /// Wall time of the whole design, verification included, s.
    pub wall_time_s: f64,
    /// Every evaluation of the optimisation, in order, over all rounds.
    pub history: Vec<Evaluation>,
}
