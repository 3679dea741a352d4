//! `origami-fpm design`: a design file in, the runnable scene of the designed crease program
//! out (and the report as JSON), with a progress line per forward solve and a bar for the
//! verifying unfolding; Ctrl-C stops cleanly (exit 130) without writing.

use crate::progress::Progress;
use origami_fpm::design::file::DesignFile;
use origami_fpm::design::{design, Design, Hooks};
use origami_fpm::io::{check_writable, write_atomic};
use origami_fpm::{Error, Request};
use std::io::IsTerminal;
use std::path::Path;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Runs the design file at `path`; writes the scene to `out` and the report to `report`.
pub fn run(path: &Path, out: &Path, report: Option<&Path>, quiet: bool) -> Result<ExitCode, String> {
    let file = DesignFile::load(path).map_err(|e| e.to_string())?;
    let target = file.target.load(&file.folder).map_err(|e| e.to_string())?;
    for p in std::iter::once(out).chain(report) {
        check_writable(p).map_err(|e| e.to_string())?;
    }
    let interrupted = Arc::new(AtomicBool::new(false));
    let flag = interrupted.clone();
    ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst))
        .map_err(|e| format!("cannot install the Ctrl-C handler: {e}"))?;
    let lines = !quiet && std::io::stderr().is_terminal();
    let mut solves = 0u32;
    let stop = interrupted.clone();
    let mut on_evaluation = |e: &origami_fpm::design::optimize::Evaluation| {
        solves += 1;
        if lines {
            eprint!(
                "\rforward solve {solves:3}: rms {:.3}% of the pattern radius   ",
                100.0 * e.rms_relative
            );
        }
        !stop.load(Ordering::SeqCst)
    };
    let mut bar = Progress::new(file.scene.solver.t_end, !quiet);
    let mut draw = |sample: &_| bar.draw(sample);
    let hooks = Hooks {
        on_evaluation: Some(&mut on_evaluation),
        verification: Request {
            progress: Some(&mut draw),
            interrupt: Some(&interrupted),
            ..Request::default()
        },
    };
    let result = design(&file.scene, target, &file.settings, hooks);
    if lines {
        eprint!("\r{:79}\r", "");
    }
    let designed = match result {
        Err(Error::Interrupted(_)) => return Ok(ExitCode::from(130)),
        other => other.map_err(|e| e.to_string())?,
    };
    if designed
        .verification
        .as_ref()
        .is_some_and(|v| v.report.stop_reason == origami_fpm::StopReason::Interrupted)
    {
        return Ok(ExitCode::from(130));
    }
    let text = designed
        .scene_toml(&path.display().to_string())
        .map_err(|e| e.to_string())?;
    write_atomic(out, text.as_bytes()).map_err(|e| e.to_string())?;
    if let Some(p) = report {
        let json = serde_json::to_string_pretty(&designed.report).map_err(|e| e.to_string())?;
        write_atomic(p, json.as_bytes()).map_err(|e| e.to_string())?;
    }
    for line in summary_lines(&designed) {
        say!("{line}");
    }
    say!("wrote {}", out.display());
    if let Some(p) = report {
        say!("wrote {}", p.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// The design's short summary.
fn summary_lines(d: &Design) -> Vec<String> {
    let r = &d.report;
    let mut out = vec![
        format!(
            "design: {} variables ({}), {} forward solves, {} iterations, {:.1} s",
            r.variable_count, r.variables, r.forward.solves, r.iterations, r.wall_time_s
        ),
        format!(
            "fit: RMS {:.3}% of the pattern radius ({:.3e} m; start {:.3}%), top surface corrugation {:.3e} m",
            100.0 * r.fit.rms_relative,
            r.fit.rms_m,
            100.0 * r.start.rms_relative,
            r.fit.corrugation_m
        ),
    ];
    if let Some(v) = &r.verification {
        out.push(format!(
            "verified: RMS {:.3}% after a full unfolding (ended at {}, Y dihedrals within {:.3}° of the \
             continuation: {})",
            100.0 * v.rms_relative,
            v.stop,
            v.max_y_diff_deg,
            if v.same_equilibrium {
                "same equilibrium"
            } else {
                "another equilibrium"
            }
        ));
    }
    let c = &r.curvature;
    out.push(format!(
        "curvature: target {} (k1 {:.3}, k2 {:.3} 1/m), achieved {} (k1 {:.3}, k2 {:.3} 1/m)",
        c.target.class, c.target.k1, c.target.k2, c.achieved.class, c.achieved.k1, c.achieved.k2
    ));
    out.push(format!("reachable: {}", if r.reachable { "yes" } else { "no" }));
    out.extend(r.limits.iter().map(|l| format!("limit: {l}")));
    out
}

/// `origami-fpm reach`: the map of uniform and ring-graded programs of `scene` over
/// `angles_deg`, as a table on stdout and JSON in `out`.
pub fn reach(scene: &Path, angles_deg: &[f64], out: Option<&Path>) -> Result<ExitCode, String> {
    let scene = origami_fpm::Scene::load(scene).map_err(|e| e.to_string())?;
    if let Some(p) = out {
        check_writable(p).map_err(|e| e.to_string())?;
    }
    let points = origami_fpm::design::reach::map(&scene, angles_deg).map_err(|e| e.to_string())?;
    say!("inner°  outer°  k1 (1/m)  k2 (1/m)  class     stable");
    for p in &points {
        say!(
            "{:6.1}  {:6.1}  {:8.3}  {:8.3}  {:8}  {}",
            p.inner_deg,
            p.outer_deg,
            p.k1,
            p.k2,
            p.class,
            if p.stable { "yes" } else { "no" }
        );
    }
    match origami_fpm::design::reach::dome_range(&points) {
        Some((a, b)) => say!(
            "domes: mean curvature {a:.3} to {b:.3} 1/m (sphere radius {:.3} to {:.3} m)",
            1.0 / b,
            1.0 / a
        ),
        None => say!("domes: none among these programs"),
    }
    if let Some(p) = out {
        let json = serde_json::to_string_pretty(&points).map_err(|e| e.to_string())?;
        write_atomic(p, json.as_bytes()).map_err(|e| e.to_string())?;
        say!("wrote {}", p.display());
    }
    Ok(ExitCode::SUCCESS)
}
