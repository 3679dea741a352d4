//! `origami-fpm design-study`: the inverse design on analytic targets — a dome of the uniform
//! 120° program's own radius and one of another radius on 4 and 6 loops, a cylinder, a saddle
//! and a Gaussian bump on 6 loops — each designed and compared with the best uniform program
//! for the same target; writes `design.md` (and `design.json`, the reports) with provenance.

use crate::provenance::{commit, machine, provenance, today};
use origami_fpm::design::file::Settings;
use origami_fpm::design::report::DesignReport;
use origami_fpm::design::target::{Target, TargetSpec};
use origami_fpm::design::variables::Tying;
use origami_fpm::design::{design, reach, Hooks};
use origami_fpm::io::{check_writable, write_atomic};
use origami_fpm::scene::Scene;
use std::fmt::Write as _;
use std::path::Path;

/// The paper's regime (dt 1 ms with its mass scaling, contact on), run to rest.
pub fn base(loops: u32) -> Scene {
    // The default scene's pattern is the Resch pattern.
    let mut s = Scene::default();
    s.pattern.loops = Some(loops);
    s.creases.neutral_angle_deg = 120.0;
    s.solver.dt = 1e-3.into();
    s.solver.mass_scaling = 4e4.into();
    s.solver.t_end = 800.0;
    s
}

/// One target of the study.
struct Case {
    loops: u32,
    name: String,
    target: TargetSpec,
    tying: Tying,
}

/// The mean principal curvature of the uniform 120° program's axis points on `loops`, 1/m.
fn natural_curvature(loops: u32) -> Result<f64, String> {
    let map = reach::map(&base(loops), &[120.0]).map_err(|e| e.to_string())?;
    let p = map.first().ok_or("the uniform 120° program has no rest shape")?;
    Ok(0.5 * (p.k1 + p.k2))
}

/// A Gaussian bump z = a·exp(−r²/2s²) on a grid of ±`half` m (61 × 61 points).
fn bump(a: f64, s: f64, half: f64) -> TargetSpec {
    let n = 61;
    let axis: Vec<f64> = (0..n).map(|i| -half + 2.0 * half * i as f64 / (n - 1) as f64).collect();
    let z = (axis.iter())
        .map(|&y| {
            axis.iter()
                .map(|&x| a * (-(x * x + y * y) / (2.0 * s * s)).exp())
                .collect()
        })
        .collect();
    TargetSpec::HeightField {
        file: None,
        x: Some(axis.clone()),
        y: Some(axis),
        z: Some(z),
    }
}

fn cases(loops: &[u32]) -> Result<Vec<Case>, String> {
    let mut out = Vec::new();
    for &n in loops {
        let k = natural_curvature(n)?;
        let r = 1.0 / k;
        out.push(Case {
            loops: n,
            name: format!("dome r = {r:.3} m (the uniform 120° shape's 1/k̄)"),
            target: TargetSpec::Sphere { radius: r },
            tying: Tying::Symmetric,
        });
        out.push(Case {
            loops: n,
            name: format!("dome r = {:.3} m (0.6 × 1/k̄)", 0.6 * r),
            target: TargetSpec::Sphere { radius: 0.6 * r },
            tying: Tying::Symmetric,
        });
        if n >= 6 {
            // The pattern radius the errors are relative to.
            let model = origami_fpm::compile(&base(n)).map_err(|e| e.to_string())?;
            let sphere = Target::new(&TargetSpec::Sphere { radius: r }).map_err(|e| e.to_string())?;
            let radius = origami_fpm::design::objective::Objective::new(&model, sphere).radius;
            out.push(Case {
                loops: n,
                name: format!("cylinder r = {r:.3} m, axis along y"),
                target: TargetSpec::Cylinder {
                    radius: r,
                    axis_deg: 90.0,
                },
                tying: Tying::Tuck,
            });
            out.push(Case {
                loops: n,
                name: format!("saddle k1 = {k:.2}, k2 = {:.2} 1/m", -k),
                target: TargetSpec::Saddle { k1: k, k2: -k },
                tying: Tying::Tuck,
            });
            out.push(Case {
                loops: n,
                name: format!("Gaussian bump a = {:.3} m, s = {:.3} m", 0.25 * radius, 0.5 * radius),
                target: bump(0.25 * radius, 0.5 * radius, 2.0 * radius),
                tying: Tying::Symmetric,
            });
        }
    }
    Ok(out)
}

/// One table row: the best uniform program and the design for a target.
struct Row {
    loops: u32,
    name: String,
    uniform: DesignReport,
    designed: DesignReport,
}

/// Runs the study and writes `design.md` and `design.json` into `out` (created if missing).
pub fn study(loops: &[u32], out: &Path, quiet: bool) -> Result<(), String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    check_writable(&out.join("design.md")).map_err(|e| e.to_string())?;
    let command = format!(
        "origami-fpm design-study{} --out {}",
        loops.iter().map(|n| format!(" --loops {n}")).collect::<String>(),
        out.display()
    );
    let mut rows = Vec::new();
    for case in cases(loops)? {
        let scene = base(case.loops);
        let target = || case.target.load(Path::new(".")).map_err(|e| e.to_string());
        let run = |tying: Tying, target: Target| {
            let settings = Settings {
                variables: tying,
                max_iterations: 40,
                ..Settings::default()
            };
            design(&scene, target, &settings, Hooks::default())
                .map(|d| d.report)
                .map_err(|e| format!("{} loops, {}: {e}", case.loops, case.name))
        };
        let uniform = run(Tying::Uniform, target()?)?;
        let designed = run(case.tying, target()?)?;
        if !quiet {
            eprintln!(
                "{} loops, {}: uniform {:.2}%, designed {:.2}% ({:.0} s)",
                case.loops,
                case.name,
                100.0 * verified(&uniform),
                100.0 * verified(&designed),
                designed.wall_time_s
            );
        }
        rows.push(Row {
            loops: case.loops,
            name: case.name,
            uniform,
            designed,
        });
    }
    let header = provenance(&command, &today(), &commit(), &machine());
    let md = format!("{header}\n\n{PREAMBLE}\n\n{}", table(&rows));
    write_atomic(&out.join("design.md"), md.as_bytes()).map_err(|e| e.to_string())?;
    let reports: Vec<_> = (rows.iter())
        .map(|r| serde_json::json!({"loops": r.loops, "target": r.name, "uniform": r.uniform, "designed": r.designed}))
        .collect();
    let json = serde_json::to_string_pretty(&reports).map_err(|e| e.to_string())?;
    write_atomic(&out.join("design.json"), json.as_bytes()).map_err(|e| e.to_string())?;
    say!("wrote {}", out.join("design.md").display());
    say!("wrote {}", out.join("design.json").display());
    Ok(())
}

/// The verified RMS over the pattern radius (the continuation's if not verified).
fn verified(r: &DesignReport) -> f64 {
    r.verification.as_ref().map_or(r.fit.rms_relative, |v| v.rms_relative)
}

const PREAMBLE: &str = "Each target is designed twice in the paper's regime (dt 1 ms with its mass \
scaling, contact auto, runs to rest): with one angle for every tuck (the best uniform program) and \
with one angle per D3 orbit of tucks (targets with the pattern's symmetry) or per tuck (the \
cylinder and the saddle). Both start from the uniform 120° program; the RMS is that of the tuck \
axis points to the target after the best rigid alignment, over the pattern radius, measured on \
the written scene's full unfolding from the folded state (`verified`). `eq.` says whether that \
unfolding reached the continuation's equilibrium; `stable` whether its rest is a minimum of the \
energy (a symmetric saddle otherwise); `solves` counts forward rest solves.";

fn table(rows: &[Row]) -> String {
    let mut t = String::from(
        "| loops | target | best uniform | its RMS | variables | designed RMS | eq. | stable | solves | rounds | wall [s] | limits |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let d = &r.designed;
        let v = d.verification.as_ref();
        let _ = writeln!(
            t,
            "| {} | {} | {:.1}° | {:.2}% | {} ({}) | {:.2}% | {} | {} | {} | {} | {:.0} | {} |",
            r.loops,
            r.name,
            r.uniform.program.first().map_or(f64::NAN, |p| p.neutral_angle_deg),
            100.0 * verified(&r.uniform),
            d.variables,
            d.variable_count,
            100.0 * verified(d),
            v.map_or("–", |v| if v.same_equilibrium { "yes" } else { "no" }),
            v.and_then(|v| v.stable).map_or("–", |s| if s { "yes" } else { "no" }),
            d.forward.solves,
            d.rounds,
            d.wall_time_s,
            if d.limits.is_empty() {
                "–".to_string()
            } else {
                d.limits.join("; ")
            }
        );
    }
    t
}
