//! `origami-fpm`: run, check and draw origami unfolding scenes from the command line.
//!
//! A failed run ends the process with a non-zero status and one line on stderr; an argument
//! error shows clap's whole message (what is wrong, the usage) and exits with 2.

/// `println!` that ignores a closed stdout (`origami-fpm run ... | head` must not panic).
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout().lock(), $($arg)*);
    }};
}

mod design;
mod design_study;
mod plot;
mod progress;
mod provenance;
mod tradeoff;

use clap::{Parser, Subcommand};
use origami_fpm::error::count;
use origami_fpm::io::summary;
use origami_fpm::io::{fold, report, svg, write_atomic};
use origami_fpm::model::ContactMode;
use origami_fpm::{compile, simulate, Model, Outputs, Request, Scene, StopReason};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

#[derive(Parser)]
#[command(
    name = "origami-fpm",
    version,
    about = "Free unfolding of origami tessellations (bar-and-particle FPM)",
    arg_required_else_help = true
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
        /// Write the tuck axis points over the top triangles as an OBJ mesh here (the
        /// mid-surface a design measures; a design's mesh target).
        #[arg(long)]
        axis_obj: Option<PathBuf>,
        /// Log the run's frames as MCAP here (instead of the scene's output.mcap): for Foxglove,
        /// and for `python -m origami_fpm view` to make the run's interactive view.
        #[arg(long)]
        mcap: Option<PathBuf>,
        /// Worker threads (overrides solver.threads; 0 = all cores). More than the cores
        /// available warns: the threads take turns on them (results are the same).
        #[arg(long, value_parser = whole::<usize>, allow_negative_numbers = true)]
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
        #[arg(long, default_values_t = [3u32, 8], value_parser = whole::<u32>, allow_negative_numbers = true)]
        loops: Vec<u32>,
        /// Output folder (created if missing; its tradeoff.{md,csv,svg} are replaced).
        /// Default: a new folder out/tradeoff-N, the first N not taken, so no earlier result
        /// is overwritten.
        #[arg(long)]
        out: Option<PathBuf>,
        /// No progress lines.
        #[arg(long)]
        quiet: bool,
    },
    /// Design the crease program whose unfolding fits a target surface: writes the base
    /// scene plus one crease group per programmed tuck group, verified by a full unfolding.
    Design {
        /// Design file (TOML: `scene`, `[target]`, `[design]`).
        design: PathBuf,
        /// Write the designed, runnable scene here.
        #[arg(long)]
        out: PathBuf,
        /// Write the design report as JSON here.
        #[arg(long)]
        report: Option<PathBuf>,
        /// No progress lines.
        #[arg(long)]
        quiet: bool,
    },
    /// Map what a pattern can reach: the rest shapes' curvature for uniform programs and for
    /// programs graded linearly by ring, over a range of neutral angles.
    Reach {
        /// Base scene file (TOML).
        scene: PathBuf,
        /// Neutral angles to combine, degrees, e.g. `--angles 80,100,120,140,160`.
        #[arg(long, value_delimiter = ',', default_values_t = [80.0, 100.0, 120.0, 140.0, 160.0], value_parser = number, allow_negative_numbers = true)]
        angles: Vec<f64>,
        /// Write the map as JSON here.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The design study: analytic targets (domes, a cylinder, a saddle, a Gaussian bump)
    /// designed and compared with the best uniform program; writes design.{md,json}.
    DesignStudy {
        /// Pattern sizes (loops).
        #[arg(long, default_values_t = [4u32, 6], value_parser = whole::<u32>, allow_negative_numbers = true)]
        loops: Vec<u32>,
        /// Output folder (created if missing; its design.{md,json} are replaced).
        #[arg(long)]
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
        #[arg(long, value_parser = whole::<u32>, allow_negative_numbers = true)]
        loops: u32,
        /// Top-triangle side, m.
        #[arg(long, default_value_t = 0.03, value_parser = number, allow_negative_numbers = true)]
        side: f64,
        /// Write the crease pattern as SVG here.
        #[arg(long)]
        svg: Option<PathBuf>,
        /// Write the crease pattern and its fully folded state as FOLD 1.2 here.
        #[arg(long)]
        fold: Option<PathBuf>,
    },
}

/// A flag's whole number, refused in the user's terms (clap quotes the flag and the value).
fn whole<T: std::str::FromStr>(text: &str) -> Result<T, String> {
    text.trim().parse().map_err(|_| {
        if text.trim().parse::<u128>().is_ok() {
            "this whole number is too large".to_string()
        } else {
            "expected a whole number >= 0".to_string()
        }
    })
}

/// A flag's number, refused in the user's terms.
fn number(text: &str) -> Result<f64, String> {
    text.trim().parse().map_err(|_| "expected a number".to_string())
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        // Help and version on stdout; argument errors whole (usage, "did you mean") on stderr.
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 2 } else { 0 });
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

/// Runs one subcommand; an error is the one line `main` prints.
fn execute(command: Command) -> Result<ExitCode, String> {
    match command {
        Command::Run {
            scene,
            summary,
            state,
            fold,
            obj,
            vtk,
            axis_obj,
            mcap,
            threads,
            quiet,
        } => {
            let outputs = Outputs {
                summary,
                state,
                fold,
                obj,
                vtk,
                axis_obj,
            };
            run_scene(&scene, outputs, mcap.as_deref(), threads, quiet)
        }
        Command::Check { scene, json } => check_scene(&scene, json),
        Command::Tradeoff { loops, out, quiet } => {
            tradeoff::study(&loops, out.as_deref(), quiet)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Design {
            design: file,
            out,
            report,
            quiet,
        } => design::run(&file, &out, report.as_deref(), quiet),
        Command::DesignStudy { loops, out, quiet } => {
            design_study::study(&loops, &out, quiet)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Reach { scene, angles, out } => design::reach(&scene, &angles, out.as_deref()),
        Command::Pattern {
            kind: PatternCommand::Resch { loops, side, svg, fold },
        } => resch_pattern(loops, side, svg.as_deref(), fold.as_deref()),
    }
}

/// The scene at `path` compiled, its warnings printed (and one if the threads asked for, by
/// `--threads` or else by `solver.threads`, are more than the cores available).
fn load(path: &Path, threads: Option<usize>) -> Result<(Scene, Model), String> {
    let mut scene = Scene::load(path).map_err(|e| e.to_string())?;
    let asked = match threads {
        Some(t) => format!("--threads {t}"),
        None => format!("solver.threads = {}", scene.solver.threads),
    };
    if let Some(t) = threads {
        scene.solver.threads = t;
    }
    let model = compile(&scene).map_err(|e| e.to_string())?;
    for w in &model.warnings {
        eprintln!("warning: {w}");
    }
    if let Some(w) = threads_warning(&asked, scene.solver.threads, available_cores()) {
        eprintln!("warning: {w}");
    }
    Ok((scene, model))
}

/// The cores this process may run on (its CPU affinity and quota), at least 1.
fn available_cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// The warning for `threads` worker threads (as the user `asked` for them) on `cores` cores,
/// if they are more.
fn threads_warning(asked: &str, threads: usize, cores: usize) -> Option<String> {
    (threads > cores).then(|| {
        format!(
            "{asked} is more than the {} available: the threads take turns on them, which slows the run (the results are the same on any number of threads)",
            count(cores as u64, "core", "cores")
        )
    })
}

/// `origami-fpm run`: the scene through the one run path, a progress bar, Ctrl-C as a clean
/// stop (exit 130), the short summary on stdout. `mcap` (relative to the working directory,
/// as the other flags) replaces the scene's `output.mcap`.
fn run_scene(
    path: &Path,
    outputs: Outputs,
    mcap: Option<&Path>,
    threads: Option<usize>,
    quiet: bool,
) -> Result<ExitCode, String> {
    let (mut scene, model) = load(path, threads)?;
    if let Some(log) = mcap {
        scene.output.mcap = Some(log.to_string_lossy().into_owned());
    }
    let written: Vec<PathBuf> = [
        &outputs.summary,
        &outputs.state,
        &outputs.fold,
        &outputs.obj,
        &outputs.vtk,
        &outputs.axis_obj,
        &scene.output.mcap.as_ref().map(PathBuf::from),
    ]
    .into_iter()
    .flatten()
    .cloned()
    .collect();
    let interrupted = Arc::new(AtomicBool::new(false));
    let flag = interrupted.clone();
    ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst))
        .map_err(|e| format!("cannot install the Ctrl-C handler: {e}"))?;
    let mut bar = progress::Progress::new(model.opt.t_end, !quiet);
    let mut draw = |sample: &_| bar.draw(sample);
    let request = Request {
        outputs,
        progress: Some(&mut draw),
        interrupt: Some(&interrupted),
        ..Request::default()
    };
    let sim = simulate(&scene, &model, request);
    bar.finish();
    let sim = sim.map_err(|e| e.to_string())?;
    for line in report::run_lines(&sim.summary, &sim.report) {
        say!("{line}");
    }
    // An unstable run still wrote its files (of its last good sample); the one line after
    // them says why it stopped.
    for path in &written {
        say!("wrote {}", path.display());
    }
    let sim = sim.check().map_err(|e| e.to_string())?;
    Ok(if sim.report.stop_reason == StopReason::Interrupted {
        ExitCode::from(130)
    } else {
        ExitCode::SUCCESS
    })
}

/// `origami-fpm check`: model sizes and the critical time step, as text or JSON.
fn check_scene(path: &Path, json: bool) -> Result<ExitCode, String> {
    let (scene, model) = load(path, None)?;
    if json {
        let out = summary::check(&model);
        say!("{}", serde_json::to_string_pretty(&out).map_err(|e| e.to_string())?);
        return Ok(ExitCode::SUCCESS);
    }
    for line in report::check_lines(&scene, &model) {
        say!("{line}");
    }
    Ok(ExitCode::SUCCESS)
}

/// `origami-fpm pattern resch`: the crease pattern as SVG and/or FOLD.
fn resch_pattern(loops: u32, side: f64, svg_out: Option<&Path>, fold_out: Option<&Path>) -> Result<ExitCode, String> {
    let mut scene = Scene::default();
    scene.pattern.loops = Some(loops);
    scene.pattern.side = side;
    // (Only the crease pattern is drawn: no contact topology to build.)
    scene.contact.mode = ContactMode::Off;
    let model = compile(&scene).map_err(|e| e.to_string())?;
    if svg_out.is_none() && fold_out.is_none() {
        return Err("pattern resch: give --svg OUT.svg and/or --fold OUT.fold".into());
    }
    if let Some(out) = svg_out {
        write_atomic(out, svg::crease_pattern_svg(&model).as_bytes()).map_err(|e| e.to_string())?;
        say!(
            "wrote {} ({}, {})",
            out.display(),
            count(model.tucks() as u64, "tuck", "tucks"),
            count(model.creases() as u64, "crease", "creases")
        );
    }
    if let Some(path) = fold_out {
        let states = [("fully folded", &model.particle_initial[..], &model.crease_initial[..])];
        let text = serde_json::to_string_pretty(&fold::fold_json(&model, &states)).map_err(|e| e.to_string())?;
        write_atomic(path, text.as_bytes()).map_err(|e| e.to_string())?;
        say!("wrote {} (FOLD 1.2)", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::threads_warning;

    #[test]
    fn more_threads_than_cores_warn_with_both_numbers() {
        assert_eq!(
            threads_warning("--threads 8", 8, 2).unwrap(),
            "--threads 8 is more than the 2 cores available: the threads take turns on them, which slows the run (the results are the same on any number of threads)"
        );
        assert!(threads_warning("solver.threads = 5", 5, 1)
            .unwrap()
            .starts_with("solver.threads = 5 is more than the 1 core available"));
        assert_eq!(threads_warning("--threads 2", 2, 2), None);
        assert_eq!(threads_warning("solver.threads = 0", 0, 2), None);
    }
}
