//! `origami-fpm`: run, check and draw origami unfolding scenes from the command line.
//!
//! Every failure ends the process with a non-zero status and one line on stderr.

/// `println!` that ignores a closed stdout (`origami-fpm run ... | head` must not panic).
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout().lock(), $($arg)*);
    }};
}

mod plot;
mod progress;
mod tradeoff;

use clap::{Parser, Subcommand};
use origami_fpm::contact::ContactMode;
use origami_fpm::integrator::critical_dt;
use origami_fpm::io::{scene::PatternKind, summary, svg, write_atomic};
use origami_fpm::{Model, Scene, State, StopReason};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

#[derive(Parser)]
#[command(
    name = "origami-fpm",
    version,
    about = "Free unfolding of origami tessellations (bar-and-particle FPM)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene to rest or t_end; prints a short summary on stdout.
    Run {
        /// Scene file (TOML).
        scene: PathBuf,
        /// Write the full summary as JSON here.
        #[arg(long)]
        summary: Option<PathBuf>,
        /// Write the final state (positions, panels) as JSON here.
        #[arg(long)]
        state: Option<PathBuf>,
        /// Write the pattern and its start and final states as FOLD 1.2 here.
        #[arg(long)]
        fold: Option<PathBuf>,
        /// Write the final shape as a Wavefront OBJ mesh here.
        #[arg(long)]
        obj: Option<PathBuf>,
        /// Write the final shape as a legacy VTK mesh (panel kinds, curvature) here.
        #[arg(long)]
        vtk: Option<PathBuf>,
        /// Worker threads (overrides solver.threads; 0 = all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Validate a scene; print model sizes and the critical time step.
    Check {
        /// Scene file (TOML).
        scene: PathBuf,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// The speed-accuracy study: the paper's Resch scene across the solver's knobs, each
    /// compared with a converged reference; writes tradeoff.{md,csv,svg}.
    Tradeoff {
        /// Pattern sizes (loops), e.g. `--loops 3 --loops 8`.
        #[arg(long, default_values_t = [3u32, 8])]
        loops: Vec<u32>,
        /// Output folder.
        #[arg(long, default_value = "docs")]
        out: PathBuf,
        /// No progress lines.
        #[arg(long)]
        quiet: bool,
    },
    /// Generate a crease pattern.
    Pattern {
        #[command(subcommand)]
        kind: PatternCommand,
    },
}

#[derive(Subcommand)]
enum PatternCommand {
    /// The triangular Resch pattern.
    Resch {
        /// Number of loops (>= 1).
        #[arg(long)]
        loops: u32,
        /// Top-triangle side, m.
        #[arg(long, default_value_t = 0.03)]
        side: f64,
        /// Write the crease pattern as SVG here.
        #[arg(long)]
        svg: Option<PathBuf>,
        /// Write the crease pattern and its fully folded state as FOLD 1.2 here.
        #[arg(long)]
        fold: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            let text = e.render().to_string();
            eprintln!("{}", text.lines().next().unwrap_or("error: bad arguments"));
            return ExitCode::from(2);
        }
    };
    match execute(cli.command) {
        Ok(code) => code,
        Err(message) => {
            eprintln!("error: {}", message.replace('\n', " "));
            ExitCode::FAILURE
        }
    }
}

fn execute(command: Command) -> Result<ExitCode, String> {
    match command {
        Command::Run {
            scene,
            summary: summary_path,
            state: state_path,
            fold,
            obj,
            vtk,
            threads,
            quiet,
        } => {
            let mut scene = Scene::load(&scene).map_err(|e| e.to_string())?;
            if let Some(t) = threads {
                scene.solver.threads = t;
            }
            let model = Model::build(&scene).map_err(|e| e.to_string())?;
            for w in &model.warnings {
                eprintln!("warning: {w}");
            }
            let mut state = State::new(&model);
            let interrupted = Arc::new(AtomicBool::new(false));
            let flag = interrupted.clone();
            ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst))
                .map_err(|e| format!("cannot install the Ctrl-C handler: {e}"))?;
            let mut bar = progress::Progress::new(model.opt.t_end, !quiet, interrupted);
            let mut log = origami_fpm::io::mcap_log::McapLog::from_scene(&model, &scene).map_err(|e| e.to_string())?;
            if let Some(log) = log.as_mut() {
                log.start(&model, &state);
            }
            let report = match log.as_mut() {
                Some(log) => origami_fpm::run(&model, &mut state, &mut origami_fpm::Both(&mut bar, log)),
                None => origami_fpm::run(&model, &mut state, &mut bar),
            }
            .map_err(|e| e.to_string());
            bar.finish();
            if let Some(mut log) = log {
                // The final state is the last frame, even if it falls between frame times.
                if let Ok(r) = &report {
                    log.log(&model, &state, &r.final_energy());
                }
                log.finish().map_err(|e| e.to_string())?;
            }
            let report = report?;
            let json = summary::summary(&model, &state, &report);
            if let Some(path) = summary_path {
                let text = serde_json::to_string_pretty(&json).map_err(|e| e.to_string())?;
                write_atomic(&path, text.as_bytes()).map_err(|e| e.to_string())?;
            }
            if let Some(path) = state_path {
                let text = serde_json::to_string(&summary::state_json(&model, &state)).map_err(|e| e.to_string())?;
                write_atomic(&path, text.as_bytes()).map_err(|e| e.to_string())?;
            }
            if let Some(path) = fold {
                let end = origami_fpm::analysis::crease_angles(&model, &state);
                let states = [
                    ("start", &model.particle_initial[..], &model.crease_initial[..]),
                    ("final", &state.position[..], &end[..]),
                ];
                let text = serde_json::to_string_pretty(&origami_fpm::io::fold::fold_json(&model, &states))
                    .map_err(|e| e.to_string())?;
                write_atomic(&path, text.as_bytes()).map_err(|e| e.to_string())?;
            }
            if let Some(path) = obj {
                write_atomic(&path, origami_fpm::io::mesh::obj(&model, &state.position).as_bytes())
                    .map_err(|e| e.to_string())?;
            }
            if let Some(path) = vtk {
                let title = format!("origami-fpm final state, t = {} s", state.time);
                write_atomic(
                    &path,
                    origami_fpm::io::mesh::vtk(&model, &state.position, &title).as_bytes(),
                )
                .map_err(|e| e.to_string())?;
            }
            print_run(&json);
            // An unstable run still wrote its last good sample; the one line says why.
            let report = report.check().map_err(|e| e.to_string())?;
            Ok(if report.stop_reason == StopReason::Interrupted {
                ExitCode::from(130)
            } else {
                ExitCode::SUCCESS
            })
        }
        Command::Check { scene, json } => {
            let scene = Scene::load(&scene).map_err(|e| e.to_string())?;
            let model = Model::build(&scene).map_err(|e| e.to_string())?;
            for w in &model.warnings {
                eprintln!("warning: {w}");
            }
            if json {
                let out = summary::check_json(&model);
                say!("{}", serde_json::to_string_pretty(&out).map_err(|e| e.to_string())?);
            } else {
                let dt = critical_dt(&model);
                let kind = match scene.pattern.kind {
                    PatternKind::Resch => {
                        format!("resch, {} loops", scene.pattern.loops.unwrap_or(1))
                    }
                    PatternKind::SimpleFold => "simple fold".to_string(),
                    PatternKind::Fold => format!("FOLD file {}", scene.pattern.path.as_deref().unwrap_or("?")),
                };
                say!("scene ok: {kind}");
                say!(
                    "model: {} particles, {} bars, {} creases, {} panels, {} tucks",
                    model.particles(),
                    model.bars(),
                    model.creases(),
                    model.panels(),
                    model.tucks()
                );
                say!(
                    "dt = {:.3e} s; critical dt = {:.3e} s (bars {:.3e}, creases {:.3e}, damping {:.3e}){}",
                    model.opt.dt,
                    dt.value,
                    dt.bars,
                    dt.creases,
                    dt.damping,
                    if model.opt.dt > dt.value {
                        "  WARNING: dt is above the critical step (allow_unstable_dt)"
                    } else {
                        ""
                    }
                );
                say!(
                    "bars: {}; mass scaling: {:.4e}; steps to t_end: {:.3e}",
                    model.opt.bars.name(),
                    model.opt.mass_scaling,
                    model.opt.t_end / model.opt.dt
                );
                say!("stored spring energy = {:.6e} J", model.stored_energy());
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Tradeoff { loops, out, quiet } => {
            tradeoff::study(&loops, &out, quiet)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Pattern {
            kind:
                PatternCommand::Resch {
                    loops,
                    side,
                    svg: out,
                    fold,
                },
        } => {
            let mut scene = Scene::default();
            scene.pattern.loops = Some(loops);
            scene.pattern.side = side;
            // (Only the crease pattern is drawn: no contact topology to build.)
            scene.contact.mode = ContactMode::Off;
            let model = Model::build(&scene).map_err(|e| e.to_string())?;
            if out.is_none() && fold.is_none() {
                return Err("pattern resch: give --svg OUT.svg and/or --fold OUT.fold".into());
            }
            if let Some(out) = &out {
                write_atomic(out, svg::crease_pattern_svg(&model).as_bytes()).map_err(|e| e.to_string())?;
                say!(
                    "wrote {} ({} tucks, {} creases)",
                    out.display(),
                    model.tucks(),
                    model.creases()
                );
            }
            if let Some(path) = &fold {
                let states = [("fully folded", &model.particle_initial[..], &model.crease_initial[..])];
                let text = serde_json::to_string_pretty(&origami_fpm::io::fold::fold_json(&model, &states))
                    .map_err(|e| e.to_string())?;
                write_atomic(path, text.as_bytes()).map_err(|e| e.to_string())?;
                say!("wrote {} (FOLD 1.2)", path.display());
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// The short human summary of a run.
fn print_run(json: &serde_json::Value) {
    let s = &json["solver"];
    let e = &json["energy"];
    say!(
        "stopped: {} after {} steps, t = {:.4} s simulated, {:.2} s wall, {} thread(s)",
        s["stop_reason"].as_str().unwrap_or("?"),
        s["steps"],
        s["sim_time"].as_f64().unwrap_or(0.0),
        s["wall_time_s"].as_f64().unwrap_or(0.0),
        s["threads"]
    );
    say!(
        "energy [J]: stored {:.4e}, released {:.4e}, remaining {:.4e}, kinetic {:.3e}, damping {:.4e}; balance error {:.3e}",
        e["stored"].as_f64().unwrap_or(0.0),
        e["released"].as_f64().unwrap_or(0.0),
        e["remaining"].as_f64().unwrap_or(0.0),
        e["kinetic"].as_f64().unwrap_or(0.0),
        e["damping"].as_f64().unwrap_or(0.0),
        e["balance_error"].as_f64().unwrap_or(0.0)
    );
    let c = &json["contact"];
    say!(
        "contact: mode {}, layers {}, {} events, {} passes, {} steps in impact zones, {} unresolved, max penetration {:.3e} m",
        c["mode"].as_str().unwrap_or("?"),
        c["layers"],
        c["events"],
        c["passes"],
        c["zone_steps"],
        c["unresolved_steps"],
        c["max_penetration"].as_f64().unwrap_or(0.0)
    );
    let sym = &json["symmetry"];
    if !sym.is_null() {
        say!(
            "symmetry: final crease angles within {:.2e} rad of the 120° rotation, {:.2e} rad of the mirror",
            sym["rotation_rad"].as_f64().unwrap_or(f64::NAN),
            sym["mirror_rad"].as_f64().unwrap_or(f64::NAN)
        );
    }
    let creases = json["creases"].as_array().cloned().unwrap_or_default();
    let mut by_kind: std::collections::BTreeMap<String, (f64, f64)> = Default::default();
    for c in &creases {
        let d = c["dihedral_deg"].as_f64().unwrap_or(f64::NAN);
        let entry = by_kind
            .entry(c["kind"].as_str().unwrap_or("?").to_string())
            .or_insert((f64::MAX, f64::MIN));
        *entry = (entry.0.min(d), entry.1.max(d));
    }
    for (kind, (lo, hi)) in by_kind {
        say!("final dihedral of {kind} creases: {lo:.3}° .. {hi:.3}°");
    }
}
