//! `origami-fpm tradeoff`: the speed–accuracy study. Runs the paper's Resch scene (Ice paper,
//! θN = 104.05°, μ = 1.6/s, masses ×4e4) across the solver's knobs, each to rest, and compares
//! the final Y-crease dihedrals with a converged reference run of the same model (elastic bars
//! at Δt = 0.25 ms). Writes a Markdown table, a CSV file and a log-log SVG plot of the error
//! against the wall time. The Markdown file's first line says how to regenerate it, when, at
//! which commit and on which machine.

use crate::plot::{self, Point};
use crate::provenance::{commit, machine, provenance, today};
use origami_fpm::error::count;
use origami_fpm::io::write_atomic;
use origami_fpm::model::ContactMode;
use origami_fpm::pattern::CreaseKind;
use origami_fpm::scene::{BarMode, Method, OrAuto, PatternKind, PatternSpec, Scene};
use origami_fpm::{analysis, run, Model, NoObserver, State};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One configuration of the study.
struct Case {
    /// Which knob the case turns.
    knob: &'static str,
    /// The setting, for the table.
    setting: String,
    scene: Scene,
}

/// What one case measured.
struct Row {
    loops: u32,
    knob: &'static str,
    setting: String,
    dt: f64,
    steps: u64,
    wall_s: f64,
    /// Largest |θ − θ_ref| over the Y creases, degrees.
    error_deg: f64,
    peak_strain: f64,
    stop: &'static str,
}

/// What the table holds, said above it: the scene, the settings every case shares, and what
/// the error is measured against.
const PREAMBLE: &str = "# Speed against accuracy\n\n\
Each row is one run of the paper's Resch scene (θN = 104.05°, masses ×4e4 unless the row \
says \"masses auto\", damping 1.6 1/s) to rest (`rest_tolerance` 1e-8, at most `t_end` = \
400 s), with contact off except in the \"contact\" rows. *max Y error* is the largest \
difference of a Y crease's final dihedral from the reference run (elastic bars at Δt = \
0.25 ms, contact off), in degrees; *peak bar strain* is the largest bar strain of the run. A \
row that stops at `t_end` has not come to rest, and its error is that of a shape still \
moving (mass scaling by \"auto\" at large Δt slows the unfolding so much that 8 loops are \
far from rest at 400 s).";

/// The paper's scene with the given loops, run to rest, without contact (the "contact" cases
/// turn it on; the reference is without it).
fn base(loops: u32) -> Scene {
    let mut s = Scene {
        pattern: PatternSpec {
            kind: PatternKind::Resch,
            loops: Some(loops),
            ..PatternSpec::default()
        },
        ..Scene::default()
    };
    s.solver.dt = 1e-3.into();
    s.solver.mass_scaling = 4e4.into();
    s.solver.rest_tolerance = 1e-8;
    s.solver.t_end = 400.0;
    s.solver.threads = 0;
    s.contact.mode = ContactMode::Off;
    s
}

fn cases(loops: u32) -> Vec<Case> {
    let mut out = Vec::new();
    let mut add = |knob: &'static str, setting: String, f: &dyn Fn(&mut Scene)| {
        let mut scene = base(loops);
        f(&mut scene);
        out.push(Case { knob, setting, scene });
    };
    add("reference", "elastic, dt 0.25 ms".into(), &|s| {
        s.solver.dt = 2.5e-4.into()
    });
    for dt in [1e-3, 2e-3] {
        add("time step", format!("elastic, dt {} ms", dt * 1e3), &|s| {
            s.solver.dt = dt.into()
        });
    }
    for scale in [0.1, 0.01] {
        add("bar stiffness", format!("EA x{scale}, dt auto"), &|s| {
            s.solver.bar_stiffness_scale = scale;
            s.solver.dt = OrAuto::Auto;
        });
    }
    for dt in [3e-3, 1e-2] {
        add(
            "mass scaling",
            format!("elastic, dt {} ms, masses auto", dt * 1e3),
            &|s| {
                s.solver.dt = dt.into();
                s.solver.mass_scaling = OrAuto::Auto;
            },
        );
    }
    for dt in [5e-3, 1e-2, 2e-2, 5e-2, 1e-1] {
        add("rigid bars", format!("rigid, dt {} ms", dt * 1e3), &|s| {
            s.solver.bars = BarMode::Rigid;
            s.solver.dt = dt.into();
        });
    }
    // Backward Euler from 1 ms, its step growing to dt_max (contact off, like the reference).
    for dt_max in [1.0, 10.0, 100.0] {
        add("implicit", format!("implicit, dt 1 ms to {dt_max} s"), &|s| {
            s.solver.method = Method::Implicit;
            s.solver.dt_max = dt_max;
        });
    }
    // Contact is off in every other case: these show what keeping panels apart costs, and
    // how far it moves the final shape (the hinge layer alone is O(creases) per step).
    add("contact", "elastic, dt 1 ms, contact auto".into(), &|s| {
        s.contact.mode = ContactMode::Auto
    });
    add("contact", "elastic, dt 1 ms, hinge layer only".into(), &|s| {
        s.contact.mode = ContactMode::On;
        s.contact.vertex_panel = Some(false);
    });
    // (Rigid bars with contact solve the bars inside every contact iteration: fast to rest on
    // 3 loops, too slow to rest on 8, so only small patterns.)
    if loops <= 4 {
        add("contact", "rigid, dt 20 ms, contact auto".into(), &|s| {
            s.solver.bars = BarMode::Rigid;
            s.solver.dt = 2e-2.into();
            s.contact.mode = ContactMode::Auto;
        });
    }
    for interval in [1e-3, 1.0] {
        add(
            "output interval",
            format!("elastic, dt 1 ms, samples every {interval} s"),
            &|s| s.solver.sample_interval = interval,
        );
    }
    out
}

/// Y-crease dihedrals of a state, radians.
fn y_angles(model: &Model, state: &State) -> Vec<f64> {
    let theta = analysis::crease_angles(model, state);
    (0..model.creases())
        .filter(|&c| model.crease_kind[c] == CreaseKind::Y)
        .map(|c| theta[c])
        .collect()
}

/// Runs the study for each pattern size and writes `tradeoff.md`, `tradeoff.csv` and
/// `tradeoff.svg` into `out` (default: a new `out/tradeoff-N`, see [`fresh_folder`]). The
/// folder is made and checked before the first run: the study takes minutes.
pub fn study(loops: &[u32], out: Option<&Path>, quiet: bool) -> Result<(), String> {
    let out = match out {
        Some(dir) => dir.to_path_buf(),
        None => fresh_folder(Path::new("out"))?,
    };
    std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    // The run path's own check that the folder takes new files.
    origami_fpm::Outputs {
        summary: Some(out.join("tradeoff.md")),
        ..Default::default()
    }
    .check()
    .map_err(|e| e.to_string())?;
    let command = format!(
        "origami-fpm tradeoff{} --out {}",
        loops.iter().map(|n| format!(" --loops {n}")).collect::<String>(),
        out.display()
    );
    let mut rows = Vec::new();
    for &n in loops {
        let mut reference: Option<Vec<f64>> = None;
        for case in cases(n) {
            let model = origami_fpm::compile(&case.scene).map_err(|e| format!("{}: {e}", case.setting))?;
            let mut state = State::new(&model);
            let report = run(&model, &mut state, &mut NoObserver).map_err(|e| e.to_string())?;
            let angles = y_angles(&model, &state);
            let reference = reference.get_or_insert_with(|| angles.clone());
            let error_deg = angles
                .iter()
                .zip(reference.iter())
                .map(|(a, b)| (a - b).abs().to_degrees())
                .fold(0.0, f64::max);
            let row = Row {
                loops: n,
                knob: case.knob,
                setting: case.setting,
                dt: model.opt.dt,
                steps: report.steps,
                wall_s: report.wall_time_s,
                error_deg,
                peak_strain: report.peak_bar_strain,
                stop: report.stop_reason.name(),
            };
            if !quiet {
                eprintln!(
                    "{}, {:<40} {:>14} {:>8.3} s  error {:.2e} deg  ({})",
                    count(n.into(), "loop", "loops"),
                    row.setting,
                    count(row.steps, "step", "steps"),
                    row.wall_s,
                    row.error_deg,
                    row.stop
                );
            }
            rows.push(row);
        }
    }
    let write = |name: &str, text: String| write_atomic(&out.join(name), text.as_bytes()).map_err(|e| e.to_string());
    let header = provenance(&command, &today(), &commit(), &machine());
    write("tradeoff.md", format!("{header}\n\n{PREAMBLE}\n\n{}", table(&rows)))?;
    write("tradeoff.csv", csv(&rows))?;
    let points: Vec<Point> = rows
        .iter()
        .filter(|r| r.knob != "reference")
        .map(|r| Point {
            x: r.wall_s,
            y: r.error_deg.max(1e-6),
            series: r.knob.to_string(),
            shape: if r.loops == loops[0] { 0 } else { 1 },
            label: String::new(),
        })
        .collect();
    let shapes: Vec<String> = loops.iter().map(|&n| count(n.into(), "loop", "loops")).collect();
    write(
        "tradeoff.svg",
        plot::log_log_svg(
            &points,
            "wall time to rest [s]",
            "max Y-crease error vs reference [deg] (floor 1e-6)",
            &shapes,
        ),
    )?;
    let runs = count(rows.len() as u64, "run", "runs");
    say!("wrote {} (the table of {runs})", out.join("tradeoff.md").display());
    say!("wrote {}", out.join("tradeoff.csv").display());
    say!("wrote {}", out.join("tradeoff.svg").display());
    Ok(())
}

/// `parent/tradeoff-N` for the first N = 1, 2, ... that does not exist yet.
fn fresh_folder(parent: &Path) -> Result<PathBuf, String> {
    (1..=10_000)
        .map(|n| parent.join(format!("tradeoff-{n}")))
        .find(|p| !p.exists())
        .ok_or_else(|| {
            format!(
                "{}: tradeoff-1 .. tradeoff-10000 are all taken; give --out",
                parent.display()
            )
        })
}

fn table(rows: &[Row]) -> String {
    let mut t = String::from(
        "| loops | knob | setting | dt [s] | steps | wall [s] | max Y error [deg] | peak bar strain | end |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let _ = writeln!(
            t,
            "| {} | {} | {} | {:.3e} | {} | {:.3} | {:.2e} | {:.1e} | {} |",
            r.loops, r.knob, r.setting, r.dt, r.steps, r.wall_s, r.error_deg, r.peak_strain, r.stop
        );
    }
    t
}

fn csv(rows: &[Row]) -> String {
    let mut t = String::from("loops,knob,setting,dt_s,steps,wall_s,max_y_error_deg,peak_bar_strain,end\n");
    for r in rows {
        let _ = writeln!(
            t,
            "{},{},\"{}\",{:e},{},{},{:e},{:e},{}",
            r.loops, r.knob, r.setting, r.dt, r.steps, r.wall_s, r.error_deg, r.peak_strain, r.stop
        );
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_folder_is_the_first_free_one() {
        let parent = std::env::temp_dir().join(format!("origami-fpm-fresh-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&parent);
        assert_eq!(fresh_folder(&parent).unwrap(), parent.join("tradeoff-1"));
        std::fs::create_dir_all(parent.join("tradeoff-1")).unwrap();
        std::fs::create_dir_all(parent.join("tradeoff-3")).unwrap();
        assert_eq!(fresh_folder(&parent).unwrap(), parent.join("tradeoff-2"));
        std::fs::remove_dir_all(&parent).unwrap();
    }
}
