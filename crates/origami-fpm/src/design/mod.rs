//! Inverse design: from a target surface to the crease program (per-tuck neutral angles of the
//! Y creases) whose unfolded rest shape fits it best, verified by a full unfolding.
//!
//! The pieces, in the order data flows: [`file`](mod@file) (a design file: base scene, target,
//! settings), [`target`] (the surface and the distance to it), [`variables`] (the programmed
//! angles and their tying), [`forward`] (rest shapes of programs, by continuation),
//! [`align`] and [`objective`] (the best rigid placement of the tuck axis points on the target
//! and the error left), [`optimize`] (L-BFGS with adjoint gradients), [`verify`] (the written
//! scene unfolded from the folded state), [`report`]; [`reach`] maps what a pattern can reach.

pub mod align;
pub mod file;
pub mod forward;
pub mod objective;
pub mod optimize;
pub mod reach;
pub mod report;
pub mod target;
pub mod variables;
pub mod verify;

use crate::analysis::curvature::{classify, curvature};
use crate::error::Result;
use crate::run::StopReason;
use crate::scene::Scene;
use crate::session::{Request, Simulation};
use crate::state::State;
use file::Settings;
use forward::Forward;
use objective::{Fit, Objective};
use optimize::{optimise, Evaluation};
use report::{CurvatureComparison, DesignReport, FitError, Principal, Programmed, RestStability, ShapeFit};
use std::cell::RefCell;
use std::time::Instant;
use target::Target;
use variables::Variables;

/// Most rounds of optimisation and verification (see [`design`]).
const MAX_ROUNDS: usize = 3;

/// A finished design.
pub struct Design {
    /// The runnable scene of the designed program.
    pub scene: Scene,
    /// The report.
    pub report: DesignReport,
    /// The rest state the optimisation ended on (on the forward model: implicit, contact off).
    pub rest: State,
    /// The verification's unfolding, if it ran.
    pub verification: Option<Simulation>,
}

impl Design {
    /// The designed scene as TOML, with a header naming the design file (`source`) and what it
    /// reaches; `origami-fpm run` runs it as is.
    pub fn scene_toml(&self, source: &str) -> Result<String> {
        let body = toml::to_string(&self.scene)
            .map_err(|e| crate::Error::Design(format!("the designed scene could not be written as TOML: {e}")))?;
        let r = &self.report;
        let verified = r.verification.as_ref().map_or("not verified".to_string(), |v| {
            format!("verified by a full unfolding: RMS {:.3}%", 100.0 * v.rms_relative)
        });
        Ok(format!(
            "# Crease program designed by `origami-fpm design {source}`.\n# Target: {}; fit RMS {:.3}% of \
             the pattern radius, {verified}.\n{body}",
            r.target,
            100.0 * r.fit.rms_relative
        ))
    }
}

/// What a front end asks of a design besides its inputs.
#[derive(Default)]
pub struct Hooks<'a> {
    /// Called after every forward solve of the optimisation; false stops the design
    /// ([`crate::Error::Interrupted`]).
    pub on_evaluation: Option<&'a mut dyn FnMut(&Evaluation) -> bool>,
    /// What the verification's run is asked for (progress, interrupt, output files).
    pub verification: Request<'a>,
}

/// Designs the program of `base`'s tucks whose rest shape fits `target` under `settings`:
/// L-BFGS by continuation from the uniform start, then the written scene unfolded from the
/// folded state; where that unfolding reaches another equilibrium than the continuation did,
/// the optimisation goes on from it (up to three rounds), and the best verified round is kept.
pub fn design(base: &Scene, target: Target, settings: &Settings, hooks: Hooks) -> Result<Design> {
    settings.validate()?;
    let started = Instant::now();
    let forward = Forward::new(base)?;
    let [lo, hi] = settings.bounds_deg.map(f64::to_radians);
    let vars = Variables::new(forward.model(), settings.variables, (lo, hi))?;
    let objective = RefCell::new(Objective::new(forward.model(), target));
    let mut forward = forward;
    if settings.variables != variables::Tying::Tuck {
        forward.keep_symmetric();
    }
    let forward = RefCell::new(forward);
    let start = vec![settings.start_deg.to_radians(); vars.len()];
    let mut keep_going = |_: &Evaluation| true;
    let on_evaluation = hooks.on_evaluation.unwrap_or(&mut keep_going);
    let Request {
        outputs,
        frames,
        mut progress,
        interrupt,
    } = hooks.verification;
    let mut history = Vec::new();
    // One optimisation of `vars` from `from`; its evaluations join the history.
    let mut stage = |vars: &Variables, label, from: &[f64], smoothness| {
        let mut optimum = optimise(
            &forward,
            &objective,
            (vars, label),
            (from, smoothness, settings.max_iterations),
            &mut *on_evaluation,
        )?;
        history.append(&mut optimum.history);
        Ok::<_, crate::Error>(optimum)
    };
    let mut rounds = Vec::new();
    let mut program = start;
    // The best uniform program (one angle: a cheap search along the branch the unfolding
    // from the folded state reached) is the baseline the report gives, and a second start.
    let mut uniform = None;
    let mut from_uniform = None;
    if settings.variables != variables::Tying::Uniform {
        let all = Variables::new(forward.borrow().model(), variables::Tying::Uniform, (lo, hi))?;
        let best = stage(&all, "uniform", &program[..1], 0.0)?;
        uniform = Some(report::Uniform {
            neutral_angle_deg: best.angles[0].to_degrees(),
            rms_relative: best.fit.rms_relative,
        });
        from_uniform = Some((forward.borrow().base(), vec![best.angles[0]; vars.len()]));
        // The design proper starts again from the first rest (the start program's).
        forward.borrow_mut().set_base(Some(0));
    }
    for round in 1..=MAX_ROUNDS {
        let mut optimum = stage(&vars, "program", &program, settings.smoothness)?;
        // A design that ends worse than the best uniform program is run again from that one
        // (the first round only), and the better kept.
        if let (1, Some((at, start)), Some(u)) = (round, from_uniform.take(), uniform.as_ref()) {
            if optimum.fit.rms_relative > u.rms_relative {
                forward.borrow_mut().set_base(at);
                let again = stage(&vars, "program", &start, settings.smoothness)?;
                if again.fit.rms_relative < optimum.fit.rms_relative {
                    optimum = again;
                }
            }
        }
        if !settings.verify {
            rounds.push((optimum, None));
            break;
        }
        let scene = verify::designed_scene(base, &vars, &optimum.angles);
        let request = Request {
            outputs: outputs.clone(),
            frames,
            progress: progress
                .as_mut()
                .map(|p| &mut **p as &mut (dyn FnMut(&crate::analysis::energy::EnergySample) + Send)),
            interrupt,
        };
        let checked = verify::verify(&scene, &mut objective.borrow_mut(), &optimum.rest.state, request)?;
        let again =
            !checked.0.same_equilibrium && round < MAX_ROUNDS && checked.1.report.stop_reason == StopReason::Rest;
        if again {
            forward.borrow_mut().anchor(&vars, &optimum.angles, &checked.1.state)?;
            program.clone_from(&optimum.angles);
        }
        rounds.push((optimum, Some(checked)));
        if !again {
            break;
        }
    }
    let round_count = rounds.len();
    // The round whose verified (or, unverified, continued) fit is best.
    let judged = |r: &(optimize::Optimum, Option<(verify::Verification, Simulation, Fit)>)| {
        r.1.as_ref().map_or(r.0.fit.rms_relative, |v| v.0.rms_relative)
    };
    let best = (0..rounds.len())
        .min_by(|&a, &b| judged(&rounds[a]).total_cmp(&judged(&rounds[b])))
        .expect("one round");
    let (mut optimum, checked) = rounds.swap_remove(best);
    let first = history.first().map(|e| e.rms_relative).unwrap_or(f64::NAN);
    let radius = objective.borrow().radius;
    let rest = optimum.rest.stiffness.stability().ok().map(|s| RestStability {
        stable: s.stable,
        min_eigenvalue: s.min_eigenvalue,
    });
    let scene = verify::designed_scene(base, &vars, &optimum.angles);
    let (verification, simulation, verified_fit) = match checked {
        Some((v, sim, fit)) => (Some(v), Some(sim), Some(fit)),
        None => (None, None, None),
    };
    let objective = objective.into_inner();
    let achieved_fit = verified_fit.as_ref().unwrap_or(&optimum.fit);
    let curvature = compare_curvatures(&objective, achieved_fit);
    let program: Vec<Programmed> = (vars.tucks.iter().zip(&optimum.angles))
        .map(|(tucks, &a)| Programmed {
            tucks: tucks.clone(),
            neutral_angle_deg: a.to_degrees(),
            at_bound: if (a - lo).abs() < 0.05f64.to_radians() {
                Some("lower")
            } else if (hi - a).abs() < 0.05f64.to_radians() {
                Some("upper")
            } else {
                None
            },
        })
        .collect();
    let judged = verification
        .as_ref()
        .map_or(optimum.fit.rms_relative, |v| v.rms_relative);
    let reachable = judged <= settings.tolerance;
    let limits = limits(&program, verification.as_ref(), rest.as_ref(), reachable, settings);
    let neutral_angles_deg = vars.per_tuck(&optimum.angles).iter().map(|a| a.to_degrees()).collect();
    let fw = forward.into_inner();
    let report = DesignReport {
        target: objective.target.describe(),
        variables: settings.variables.name().to_string(),
        variable_count: vars.len(),
        pattern_radius_m: radius,
        start: FitError {
            rms_m: first * radius,
            rms_relative: first,
        },
        uniform,
        fit: ShapeFit {
            rms_m: optimum.fit.rms_m,
            rms_relative: optimum.fit.rms_relative,
            corrugation_m: optimum.fit.corrugation_m,
        },
        verification,
        curvature,
        neutral_angles_deg,
        program,
        rest,
        iterations: optimum.iterations,
        forward: fw.stats,
        stopped: std::mem::take(&mut optimum.stopped),
        rounds: round_count,
        reachable,
        limits,
        wall_time_s: started.elapsed().as_secs_f64(),
        history,
    };
    Ok(Design {
        scene,
        report,
        rest: optimum.rest.state,
        verification: simulation,
    })
}

/// Target and achieved principal curvatures: the achieved from the quadric fit of the axis
/// points over the top mesh; the target's analytic ones, or those of its surface's closest
/// points to the aligned axis points.
fn compare_curvatures(objective: &Objective, fit: &Fit) -> CurvatureComparison {
    let faces = &objective.mesh.faces;
    let achieved = curvature(&fit.points, faces);
    let a = &fit.alignment;
    let target = match objective.target.principal_curvatures() {
        Some((k1, k2)) => Principal {
            k1,
            k2,
            class: classify(k1, k2, achieved.radius).to_string(),
        },
        None => {
            let feet: Vec<_> = (fit.points.iter())
                .map(|p| objective.target.closest_point(&(a.rotation * p + a.translation)))
                .collect();
            let c = curvature(&feet, faces);
            Principal {
                k1: c.k1,
                k2: c.k2,
                class: c.class.to_string(),
            }
        }
    };
    CurvatureComparison {
        target,
        achieved: Principal {
            k1: achieved.k1,
            k2: achieved.k2,
            class: achieved.class.to_string(),
        },
    }
}

/// What limits a design, in words.
fn limits(
    program: &[Programmed],
    verification: Option<&verify::Verification>,
    rest: Option<&RestStability>,
    reachable: bool,
    settings: &Settings,
) -> Vec<String> {
    let mut out = Vec::new();
    let bound: Vec<String> = (program.iter().enumerate())
        .filter_map(|(i, p)| {
            p.at_bound
                .map(|b| format!("variable {i} (tucks {:?}) at its {b} bound", p.tucks))
        })
        .collect();
    if !reachable {
        if bound.is_empty() {
            out.push(format!(
                "the fit is a local optimum with no bound active: the pattern cannot come closer under \
                 `design.variables = \"{}\"` (try a finer tying, or see the reachability map)",
                settings.variables.name()
            ));
        } else {
            out.push(format!(
                "bounds bind: {} (widen design.bounds_deg if the pattern allows)",
                bound.join("; ")
            ));
        }
    }
    if let Some(v) = verification {
        if !v.same_equilibrium {
            out.push(format!(
                "path dependence: the unfolding from the folded state ends {:.3}° (largest Y dihedral) from \
                 the continuation's equilibrium",
                v.max_y_diff_deg
            ));
        }
        if v.stop != "rest" {
            out.push(format!(
                "the verification ended at `{}` before rest: raise solver.t_end",
                v.stop
            ));
        }
        if v.stable == Some(false) {
            out.push(
                "the verified rest state is a saddle of the energy (a symmetric state a perturbation would leave)"
                    .into(),
            );
        }
    } else if rest.is_some_and(|r| !r.stable) {
        out.push("the designed rest state is a saddle of the energy".into());
    }
    out
}
