//! `implicit-matrix [--loops N]... [--angle DEG]... [--contact off|auto|both] [--out DIR]
//! [--threads N] [--rounds N]`: the implicit method against the explicit one on the paper's
//! Resch scene.
//!
//! Each case is a pattern size, a neutral angle θN of the Y creases and a contact mode. Its two
//! runs go one after the other in this process, each to rest (`rest_tolerance` 1e-8, at most
//! `t_end` = 400 s): the explicit paper regime (`scenes::resch_paper`: Δt = 1 ms, masses × 4e4,
//! damping 1.6/s), then the same scene with `solver.method = "implicit"` (from 1 ms up to
//! `dt_max` = 10 s). Per run it records the stop reason, steps, wall and simulated time, the
//! deepest penetration the independent check (the physics tests' own) finds during the run
//! (explicit: on frames [`CHECK_INTERVAL`] of simulated time apart; implicit: after every step)
//! and at the end, the curvature class of the final shape with its principal curvatures, and
//! the implicit method's factorisations and Newton iterations; per case the wall ratio
//! explicit / implicit, the largest Y-dihedral difference between the two final shapes and
//! whether their classes agree. It writes `implicit.md` and `implicit.csv` into DIR. A run
//! whose compile or run fails keeps its row, with the error.
//!
//! The machine's speed drifts over minutes, and an implicit run of a second meets that drift
//! alone: with `--rounds N` each case's two runs are timed N times, the methods alternating,
//! and each method's wall time is its fastest round. The runs are deterministic; the rounds
//! after the first run without the penetration check and must end in the same step.
//!
//! Defaults: `--loops 3 --loops 4 --loops 6 --loops 8 --angle 60 --angle 104.05 --angle 120
//! --contact both --out docs/results --threads 1 --rounds 3` (`make implicit-matrix`).

use origami_fpm::analysis::energy::EnergySample;
use origami_fpm::analysis::{crease_angles, surface_curvature, symmetry};
use origami_fpm::error::count;
use origami_fpm::io::write_atomic;
use origami_fpm::model::ContactMode;
use origami_fpm::pattern::CreaseKind;
use origami_fpm::scene::Method;
use origami_fpm::{run, Flow, Model, NoObserver, Observer, RunReport, Scene, State};
use origami_fpm_diagnostics::penetration::deepest_now;
use origami_fpm_diagnostics::provenance::{commit, machine, provenance, today};
use origami_fpm_diagnostics::scenes::resch_paper;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::str::FromStr;
use std::time::{Duration, Instant};

const USAGE: &str = "usage: implicit-matrix [--loops N]... [--angle DEG]... [--contact off|auto|both] \
                     [--out DIR] [--threads N] [--rounds N]";

/// Simulated time between two frames of an explicit run the independent penetration check
/// looks at, s: every tenth sample (one each 10 ms). It checks every step of an implicit run.
const CHECK_INTERVAL: f64 = 0.1;

/// Penetrations shallower than this fraction of the pattern's side are not counted (the
/// physics tests' tolerance).
const PENETRATION_TOL: f64 = 1e-9;

/// The Y neutral angle of the paper's scene, degrees: the case the acceptance targets name.
const PAPER_ANGLE: f64 = 104.05;

/// What the command line asks for.
#[derive(Debug, PartialEq)]
struct Options {
    loops: Vec<u32>,
    /// Y neutral angles, degrees.
    angles: Vec<f64>,
    contacts: Vec<ContactMode>,
    out: PathBuf,
    threads: usize,
    /// Timed rounds of each case's two runs.
    rounds: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            loops: vec![3, 4, 6, 8],
            angles: vec![60.0, PAPER_ANGLE, 120.0],
            contacts: vec![ContactMode::Off, ContactMode::Auto],
            out: PathBuf::from("docs/results"),
            threads: 1,
            rounds: 3,
        }
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "-h" || a == "--help") {
        println!("{USAGE}");
        return ExitCode::SUCCESS;
    }
    let opts = match parse(&args) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("implicit-matrix: {e} ({USAGE})");
            return ExitCode::from(2);
        }
    };
    match matrix(&opts, &command(&args)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("implicit-matrix: {e}");
            ExitCode::FAILURE
        }
    }
}

fn value<T: FromStr>(flag: &str, v: Option<&String>) -> Result<T, String> {
    let v = v.ok_or_else(|| format!("{flag} needs a value"))?;
    v.parse().map_err(|_| format!("{flag}: cannot read {v:?}"))
}

/// The options of `args`; a repeatable flag given at least once replaces its default list.
fn parse(args: &[String]) -> Result<Options, String> {
    let mut o = Options::default();
    let (mut loops, mut angles) = (Vec::new(), Vec::new());
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--loops" => loops.push(value(a, it.next())?),
            "--angle" => {
                let deg: f64 = value(a, it.next())?;
                if !deg.is_finite() {
                    return Err(format!("--angle: {deg} is not a finite angle in degrees"));
                }
                angles.push(deg);
            }
            "--contact" => {
                o.contacts = match value::<String>(a, it.next())?.as_str() {
                    "off" => vec![ContactMode::Off],
                    "auto" => vec![ContactMode::Auto],
                    "both" => vec![ContactMode::Off, ContactMode::Auto],
                    other => return Err(format!("--contact: {other:?} is not off, auto or both")),
                }
            }
            "--out" => o.out = PathBuf::from(value::<String>(a, it.next())?),
            "--threads" => o.threads = value(a, it.next())?,
            "--rounds" => {
                o.rounds = value(a, it.next())?;
                if o.rounds == 0 {
                    return Err("--rounds: at least one round".into());
                }
            }
            other => return Err(format!("unknown argument {other:?}")),
        }
    }
    if !loops.is_empty() {
        o.loops = loops;
    }
    if !angles.is_empty() {
        o.angles = angles;
    }
    Ok(o)
}

/// The command that regenerates the page: `make implicit-matrix` for the defaults, else this
/// program with `args`.
fn command(args: &[String]) -> String {
    if args.is_empty() || args == ["--out", "docs/results"] {
        "make implicit-matrix".into()
    } else {
        format!(
            "cargo run --release -p origami-fpm-diagnostics --bin implicit-matrix -- {}",
            args.join(" ")
        )
    }
}

/// The independent penetration check on a frame every `interval` of simulated time (0: every
/// sample): keeps the deepest penetration and the wall time the check took, which the run's
/// wall time leaves out.
struct Watch {
    /// Simulated time between checked frames, s.
    interval: f64,
    /// Simulated time of the next frame to check, s.
    next: f64,
    /// Depths below this are not counted, m.
    tol: f64,
    frames: u64,
    /// Deepest penetration seen, m.
    deepest: f64,
    spent: Duration,
}

impl Observer for Watch {
    fn observe(&mut self, model: &Model, state: &State, _: &EnergySample) -> Flow {
        // (A small slack: sample times are sums of steps.)
        if state.time >= self.next - 1e-6 * self.interval {
            let started = Instant::now();
            self.deepest = self.deepest.max(deepest_now(model, state, self.tol));
            self.frames += 1;
            self.next = state.time + self.interval;
            self.spent += started.elapsed();
        }
        Flow::Continue
    }
}

/// What one run measured.
#[derive(Clone, Debug)]
struct Run {
    stop: &'static str,
    steps: u64,
    /// The run report's wall time less the penetration checks', s: the fastest round's.
    wall_s: f64,
    /// The slowest round's, s.
    slowest_s: f64,
    sim_time_s: f64,
    /// Frames the penetration check looked at during the run, and the wall time it took, s.
    frames: u64,
    check_s: f64,
    /// Deepest penetration on those frames, m.
    deepest_sampled_m: f64,
    /// Deepest penetration of the final state, m.
    deepest_end_m: f64,
    /// Curvature class of the final top surface.
    class: &'static str,
    /// Principal curvatures of its quadric fit, k1 ≥ k2, 1/m.
    k1: f64,
    k2: f64,
    /// Implicit runs: factorisations and Newton iterations.
    factorisations: Option<u64>,
    newton_iterations: Option<u64>,
    /// (Y creases) final dihedrals, rad.
    y: Vec<f64>,
    /// (symmetries × Y creases) the final Y dihedrals of each image of the final state under
    /// the pattern's symmetry group (the identity first), rad.
    y_images: Vec<Vec<f64>>,
}

/// One case: its settings and its two runs.
struct Case {
    loops: u32,
    angle: f64,
    contact: ContactMode,
    explicit: Result<Run, String>,
    implicit: Result<Run, String>,
}

impl Case {
    /// Wall time of the explicit run over the implicit one's.
    fn ratio(&self) -> Option<f64> {
        match (&self.explicit, &self.implicit) {
            (Ok(e), Ok(i)) if i.wall_s > 0.0 => Some(e.wall_s / i.wall_s),
            _ => None,
        }
    }

    /// The largest |θ_explicit − θ_implicit| over the Y creases, degrees.
    fn max_dy_deg(&self) -> Option<f64> {
        match (&self.explicit, &self.implicit) {
            (Ok(e), Ok(i)) if e.y.len() == i.y.len() => Some(max_difference_deg(&e.y, &i.y)),
            _ => None,
        }
    }

    /// The same for the image of the explicit shape under the pattern's symmetry group nearest
    /// to the implicit one, degrees: two runs that end in mirror or rotated copies of one
    /// symmetry-breaking shape differ by 0.
    fn max_dy_sym_deg(&self) -> Option<f64> {
        match (&self.explicit, &self.implicit) {
            (Ok(e), Ok(i)) if e.y.len() == i.y.len() => (e.y_images.iter())
                .map(|image| max_difference_deg(image, &i.y))
                .reduce(f64::min),
            _ => None,
        }
    }

    fn same_class(&self) -> Option<bool> {
        match (&self.explicit, &self.implicit) {
            (Ok(e), Ok(i)) => Some(e.class == i.class),
            _ => None,
        }
    }

    fn runs(&self) -> [(&'static str, &Result<Run, String>); 2] {
        [("explicit", &self.explicit), ("implicit", &self.implicit)]
    }
}

/// The largest |a − b| over paired angles, rad in, degrees out.
fn max_difference_deg(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs().to_degrees())
        .fold(0.0, f64::max)
}

/// The case's scene for one method.
fn scene(loops: u32, angle: f64, contact: ContactMode, method: Method, threads: usize) -> Scene {
    let mut s = resch_paper(loops);
    s.creases.neutral_angle_deg = angle;
    s.contact.mode = contact;
    s.solver.rest_tolerance = 1e-8;
    s.solver.t_end = 400.0;
    s.solver.threads = threads;
    s.solver.method = method;
    s
}

/// Compiles and runs `scene` to rest with the penetration watch; an error (compile, run or an
/// instability) is the message.
fn measure(scene: &Scene) -> Result<Run, String> {
    let tol = PENETRATION_TOL * scene.pattern.side;
    let interval = match scene.solver.method {
        Method::Explicit => CHECK_INTERVAL,
        Method::Implicit => 0.0,
    };
    let mut watch = Watch {
        interval,
        next: interval,
        tol,
        frames: 0,
        deepest: 0.0,
        spent: Duration::ZERO,
    };
    let (model, state, report) = run_scene(scene, &mut watch)?;
    let curvature = surface_curvature(&model, &state);
    let theta = crease_angles(&model, &state);
    let y_creases: Vec<usize> = (0..model.creases())
        .filter(|&c| model.crease_kind[c] == CreaseKind::Y)
        .collect();
    Ok(Run {
        stop: report.stop_reason.name(),
        steps: report.steps,
        wall_s: report.wall_time_s - watch.spent.as_secs_f64(),
        slowest_s: report.wall_time_s - watch.spent.as_secs_f64(),
        sim_time_s: report.sim_time,
        frames: watch.frames,
        check_s: watch.spent.as_secs_f64(),
        deepest_sampled_m: watch.deepest,
        deepest_end_m: deepest_now(&model, &state, tol),
        class: curvature.as_ref().map_or("none", |c| c.class),
        k1: curvature.as_ref().map_or(f64::NAN, |c| c.k1),
        k2: curvature.as_ref().map_or(f64::NAN, |c| c.k2),
        factorisations: report.implicit.map(|s| s.factorisations),
        newton_iterations: report.implicit.map(|s| s.newton_iterations),
        y: y_creases.iter().map(|&c| theta[c]).collect(),
        y_images: symmetry::closure(&model.crease_symmetries, model.creases())
            .iter()
            .map(|g| y_creases.iter().map(|&c| theta[g[c] as usize]).collect())
            .collect(),
    })
}

/// Compiles `scene` and runs it from its start state with `observer`; the model, the final
/// state and the report, or the compile's or run's error (an instability included).
fn run_scene(scene: &Scene, observer: &mut dyn Observer) -> Result<(Model, State, RunReport), String> {
    let model = origami_fpm::compile(scene).map_err(|e| e.to_string())?;
    let mut state = State::new(&model);
    let report = run(&model, &mut state, observer)
        .and_then(|r| r.check())
        .map_err(|e| e.to_string())?;
    Ok((model, state, report))
}

/// The wall time of `scene` run again without observers, s; an error if it fails or ends in
/// another step than the first round's `steps`.
fn time_again(scene: &Scene, steps: u64) -> Result<f64, String> {
    let (_, _, report) = run_scene(scene, &mut NoObserver)?;
    if report.steps != steps {
        return Err(format!(
            "a timing round ended after {} steps, the first after {steps}",
            report.steps
        ));
    }
    Ok(report.wall_time_s)
}

/// Runs every case and writes `implicit.md` and `implicit.csv` into `opts.out`, which is made
/// and checked first (the matrix takes minutes).
fn matrix(opts: &Options, command: &str) -> Result<(), String> {
    std::fs::create_dir_all(&opts.out).map_err(|e| format!("--out {}: {e}", opts.out.display()))?;
    origami_fpm::Outputs {
        summary: Some(opts.out.join("implicit.md")),
        ..Default::default()
    }
    .check()
    .map_err(|e| format!("--out: {e}"))?;
    let mut cases = Vec::new();
    for &loops in &opts.loops {
        for &angle in &opts.angles {
            for &contact in &opts.contacts {
                let methods = [Method::Explicit, Method::Implicit];
                let scenes = methods.map(|method| scene(loops, angle, contact, method, opts.threads));
                let mut runs = [0, 1].map(|k| {
                    let r = measure(&scenes[k]);
                    progress(loops, angle, contact, methods[k], &r);
                    r
                });
                for _ in 1..opts.rounds {
                    for (r, scene) in runs.iter_mut().zip(&scenes) {
                        if let Ok(run) = r {
                            match time_again(scene, run.steps) {
                                Ok(wall) => {
                                    run.wall_s = run.wall_s.min(wall);
                                    run.slowest_s = run.slowest_s.max(wall);
                                }
                                Err(e) => *r = Err(e),
                            }
                        }
                    }
                }
                let [explicit, implicit] = runs;
                cases.push(Case {
                    loops,
                    angle,
                    contact,
                    explicit,
                    implicit,
                });
            }
        }
    }
    let header = provenance(command, &today(), &commit(), &machine());
    let page = format!(
        "{header}\n\n{}\n\n{}\n{}\n{}",
        preamble(opts.threads, opts.rounds),
        case_table(&cases),
        run_table(&cases),
        findings(&cases)
    );
    for (name, text) in [("implicit.md", page), ("implicit.csv", csv(&cases))] {
        let path = opts.out.join(name);
        write_atomic(&path, text.as_bytes()).map_err(|e| e.to_string())?;
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}

fn contact_name(c: ContactMode) -> &'static str {
    match c {
        ContactMode::Off => "off",
        ContactMode::Auto => "auto",
        ContactMode::On => "on",
    }
}

/// One line on stderr per finished run.
fn progress(loops: u32, angle: f64, contact: ContactMode, method: Method, r: &Result<Run, String>) {
    let case = format!(
        "{}, θN {angle}°, contact {}, {}",
        count(loops.into(), "loop", "loops"),
        contact_name(contact),
        method.name()
    );
    match r {
        Ok(r) => eprintln!(
            "{case}: {} at t = {:.1} s, {}, {:.3} s (and {:.3} s checking {}), deepest penetration {:.1e} m, {}",
            r.stop,
            r.sim_time_s,
            count(r.steps, "step", "steps"),
            r.wall_s,
            r.check_s,
            count(r.frames, "frame", "frames"),
            r.deepest_sampled_m.max(r.deepest_end_m),
            r.class
        ),
        Err(e) => eprintln!("{case}: error: {e}"),
    }
}

/// What the tables hold, said above them.
fn preamble(threads: usize, rounds: usize) -> String {
    let threads = match threads {
        0 => "all cores".to_string(),
        n => count(n as u64, "thread", "threads"),
    };
    format!(
        "# The implicit method against the explicit one\n\n\
Each case is the paper's Resch scene (Ice paper, masses ×4e4, damping 1.6 1/s) with the Y \
creases' neutral angle θN and contact `off` or `auto`, run twice to rest (`rest_tolerance` \
1e-8, at most `t_end` = 400 s), one run after the other in one process on {threads}: by the \
explicit method at Δt = 1 ms (the paper's regime), then by the implicit method (backward \
Euler, from 1 ms up to `dt_max` = 10 s). *wall* is the run report's `wall_time_s` less the \
time the penetration check below took, the fastest of {rounds} (the two methods' runs \
alternating, the rounds after the first without the check; *slowest* the slowest of them); \
*ratio* the explicit wall over the implicit one; *max \
\\|ΔY\\|* the largest difference of a Y crease's final dihedral between the two runs, and *up \
to symmetry* the same against the image of the explicit shape under the pattern's symmetry \
group nearest to the implicit one (0 for mirror or rotated copies of one shape); *class* \
the curvature class of the final top surface (`analysis::curvature`, as the run summary names \
it) and k1 ≥ k2 the principal curvatures of its quadric fit; *deepest* the deepest \
penetration the independent check of the physics tests (`tests/physics/support/penetration.rs`) \
finds during the run (*frames*: the explicit run's every {CHECK_INTERVAL} s of simulated \
time, the implicit run's after every step) and in the final state, 0 where none is deeper than {PENETRATION_TOL:e} of the pattern's side. A run that \
stops at `t_end` has not come to rest. An *error* is the message of a compile or run that \
failed."
    )
}

fn fmt_opt(v: Option<f64>, f: impl Fn(f64) -> String) -> String {
    v.map_or_else(|| "–".into(), f)
}

/// A depth for the page, m: 0, or two digits.
fn metres(d: f64) -> String {
    if d == 0.0 {
        "0".into()
    } else {
        format!("{d:.1e}")
    }
}

/// Markdown table cell text: no pipes or line breaks.
fn cell(text: &str) -> String {
    text.replace('|', "\\|").replace('\n', " ")
}

fn case_table(cases: &[Case]) -> String {
    let mut t = String::from(
        "| loops | θN [deg] | contact | explicit wall [s] | implicit wall [s] | ratio | max \\|ΔY\\| [deg] \
         | up to symmetry [deg] | class explicit / implicit | same class |\n|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for c in cases {
        let wall = |r: &Result<Run, String>| r.as_ref().map_or("error".into(), |r| format!("{:.3}", r.wall_s));
        let class = |r: &Result<Run, String>| r.as_ref().map_or("error", |r| r.class);
        let _ = writeln!(
            t,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} / {} | {} |",
            c.loops,
            c.angle,
            contact_name(c.contact),
            wall(&c.explicit),
            wall(&c.implicit),
            fmt_opt(c.ratio(), |r| format!("{r:.1}")),
            fmt_opt(c.max_dy_deg(), |d| format!("{d:.2e}")),
            fmt_opt(c.max_dy_sym_deg(), |d| format!("{d:.2e}")),
            class(&c.explicit),
            class(&c.implicit),
            c.same_class().map_or("–", |s| if s { "yes" } else { "no" }),
        );
    }
    t
}

fn run_table(cases: &[Case]) -> String {
    let mut t = String::from(
        "| loops | θN [deg] | contact | method | end | steps | simulated [s] | wall [s] | slowest [s] \
         | frames | deepest sampled [m] | deepest at end [m] | class | k1 [1/m] | k2 [1/m] \
         | factorisations | Newton iterations | error |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for c in cases {
        for (method, r) in c.runs() {
            let lead = format!("| {} | {} | {} | {method} |", c.loops, c.angle, contact_name(c.contact));
            let _ = match r {
                Ok(r) => writeln!(
                    t,
                    "{lead} {} | {} | {:.2} | {:.3} | {:.3} | {} | {} | {} | {} | {:.3} | {:.3} | {} | {} | |",
                    r.stop,
                    r.steps,
                    r.sim_time_s,
                    r.wall_s,
                    r.slowest_s,
                    r.frames,
                    metres(r.deepest_sampled_m),
                    metres(r.deepest_end_m),
                    r.class,
                    r.k1,
                    r.k2,
                    r.factorisations.map_or("–".into(), |n| n.to_string()),
                    r.newton_iterations.map_or("–".into(), |n| n.to_string()),
                ),
                Err(e) => writeln!(t, "{lead} error | | | | | | | | | | | | | {} |", cell(e)),
            };
        }
    }
    t
}

/// A CSV field: quoted, inner quotes doubled.
fn quoted(text: &str) -> String {
    format!("\"{}\"", text.replace('"', "\"\"").replace('\n', " "))
}

/// One line per run; the case's figures (ratio, max |ΔY|, same class) on both of its lines.
fn csv(cases: &[Case]) -> String {
    let mut t = String::from(
        "loops,theta_n_deg,contact,method,end,steps,sim_time_s,wall_s,slowest_s,frames,deepest_sampled_m,\
         deepest_end_m,class,k1_per_m,k2_per_m,factorisations,newton_iterations,wall_ratio,\
         max_dy_deg,max_dy_up_to_symmetry_deg,same_class,error\n",
    );
    for c in cases {
        let shared = format!(
            "{},{},{},{}",
            fmt_opt(c.ratio(), |r| format!("{r:e}")).replace('–', ""),
            fmt_opt(c.max_dy_deg(), |d| format!("{d:e}")).replace('–', ""),
            fmt_opt(c.max_dy_sym_deg(), |d| format!("{d:e}")).replace('–', ""),
            c.same_class().map_or("", |s| if s { "yes" } else { "no" })
        );
        for (method, r) in c.runs() {
            let lead = format!("{},{},{},{method}", c.loops, c.angle, contact_name(c.contact));
            let opt = |v: Option<u64>| v.map_or(String::new(), |n| n.to_string());
            let _ = match r {
                Ok(r) => writeln!(
                    t,
                    "{lead},{},{},{:e},{:e},{:e},{},{:e},{:e},{},{:e},{:e},{},{},{shared},",
                    r.stop,
                    r.steps,
                    r.sim_time_s,
                    r.wall_s,
                    r.slowest_s,
                    r.frames,
                    r.deepest_sampled_m,
                    r.deepest_end_m,
                    r.class,
                    r.k1,
                    r.k2,
                    opt(r.factorisations),
                    opt(r.newton_iterations),
                ),
                Err(e) => writeln!(t, "{lead},error,,,,,,,,,,,,,{shared},{}", quoted(e)),
            };
        }
    }
    t
}

/// The paragraph below the tables: what they show, from their figures.
fn findings(cases: &[Case]) -> String {
    let mut out = Vec::new();
    for contact in [ContactMode::Off, ContactMode::Auto, ContactMode::On] {
        let group: Vec<&Case> = cases.iter().filter(|c| c.contact == contact).collect();
        if group.is_empty() {
            continue;
        }
        out.push(contact_findings(contact, &group));
    }
    out.extend(targets(cases));
    format!("{}\n", out.join(" "))
}

fn where_(c: &Case) -> String {
    format!("{}, θN = {}°", count(c.loops.into(), "loop", "loops"), c.angle)
}

/// The sentences on one contact mode's cases.
fn contact_findings(contact: ContactMode, group: &[&Case]) -> String {
    let name = contact_name(contact);
    let mut s = Vec::new();
    let both: Vec<&Case> = group.iter().copied().filter(|c| c.ratio().is_some()).collect();
    if both.is_empty() {
        s.push(format!("With contact `{name}` no case ran both methods."));
    } else {
        let ratios: Vec<f64> = both.iter().filter_map(|c| c.ratio()).collect();
        let (lo, hi) = ratios
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(lo, hi), &r| (lo.min(r), hi.max(r)));
        let worst = both
            .iter()
            .max_by(|a, b| a.max_dy_deg().unwrap_or(0.0).total_cmp(&b.max_dy_deg().unwrap_or(0.0)))
            .copied();
        let same = both.iter().filter(|c| c.same_class() == Some(true)).count();
        let speedup = if format!("{lo:.1}") == format!("{hi:.1}") {
            format!("{lo:.1}×")
        } else {
            format!("{lo:.1}× to {hi:.1}×")
        };
        let mut text = format!(
            "With contact `{name}`, in the {} that ran both methods the implicit run is {speedup} \
             faster than the explicit one",
            count(both.len() as u64, "case", "cases")
        );
        if let Some(w) = worst {
            let _ = write!(
                text,
                ", every Y dihedral ends within {:.2e}° of the explicit run's (the largest difference at {})",
                w.max_dy_deg().unwrap_or(0.0),
                where_(w)
            );
            let sym = both.iter().filter_map(|c| c.max_dy_sym_deg()).fold(0.0, f64::max);
            let _ = write!(text, " and within {sym:.2e}° up to the pattern's symmetry");
        }
        let _ = write!(
            text,
            ", and the curvature class is the same in {same} of {}",
            both.len()
        );
        let differ: Vec<String> = both
            .iter()
            .filter(|c| c.same_class() == Some(false))
            .map(|c| {
                let class = |r: &Result<Run, String>| r.as_ref().map_or("error", |r| r.class);
                format!("{}: {} / {}", where_(c), class(&c.explicit), class(&c.implicit))
            })
            .collect();
        if !differ.is_empty() {
            let _ = write!(text, " (explicit / implicit: {})", differ.join("; "));
        }
        text.push('.');
        s.push(text);
    }
    let runs: Vec<(&Case, &'static str, &Run)> = group
        .iter()
        .flat_map(|c| {
            c.runs()
                .into_iter()
                .filter_map(move |(m, r)| r.as_ref().ok().map(|r| (*c, m, r)))
        })
        .collect();
    let not_at_rest: Vec<String> = runs
        .iter()
        .filter(|(_, _, r)| r.stop != "rest")
        .map(|(c, m, r)| format!("{} {m} ({})", where_(c), r.stop))
        .collect();
    if !not_at_rest.is_empty() {
        s.push(format!(
            "Not at rest when it ended: {} (its shape was still moving).",
            not_at_rest.join("; ")
        ));
    }
    let pierced: Vec<f64> = runs
        .iter()
        .map(|(_, _, r)| r.deepest_sampled_m.max(r.deepest_end_m))
        .filter(|&d| d > 0.0)
        .collect();
    if !runs.is_empty() {
        let deepest = pierced.iter().copied().fold(0.0, f64::max);
        let mut text = format!(
            "The independent check finds panels through each other in {} of {}",
            pierced.len(),
            count(runs.len() as u64, "run", "runs")
        );
        if !pierced.is_empty() {
            let _ = write!(text, " (deepest {} m)", metres(deepest));
        }
        text.push('.');
        s.push(text);
    }
    let errors: Vec<String> = group
        .iter()
        .flat_map(|c| {
            c.runs()
                .into_iter()
                .filter_map(move |(m, r)| r.as_ref().err().map(|e| (format!("{} {m}", where_(c)), e.clone())))
        })
        .map(|(w, e)| format!("{w}: {e}"))
        .collect();
    if !errors.is_empty() {
        let mut distinct: Vec<String> = Vec::new();
        for e in &errors {
            let message = e.split_once(": ").map_or(e.as_str(), |(_, m)| m).to_string();
            if !distinct.contains(&message) {
                distinct.push(message);
            }
        }
        s.push(format!(
            "{} ended in an error: {}.",
            count(errors.len() as u64, "run", "runs"),
            distinct.join("; ")
        ));
    }
    s.join(" ")
}

/// The 8-loop paper scene (θN = 104.05°) against the acceptance targets: contact off ≥ 20×
/// faster with every Y dihedral within 0.5°; contact on ≥ 10× faster, no penetration, the
/// same curvature class.
fn targets(cases: &[Case]) -> Option<String> {
    let paper = |contact| {
        cases
            .iter()
            .find(|c| c.loops == 8 && (c.angle - PAPER_ANGLE).abs() < 1e-9 && c.contact == contact)
    };
    // "target: met" or "target: missed", each.
    let verdicts = |list: &[(&str, bool)]| {
        list.iter()
            .map(|(t, ok)| format!("{t} {}", if *ok { "met" } else { "missed" }))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let scene = "On the 8-loop paper scene (θN = 104.05°)";
    let mut s = Vec::new();
    if let Some(c) = paper(ContactMode::Off) {
        s.push(match (c.ratio(), c.max_dy_deg()) {
            (Some(r), Some(d)) => format!(
                "{scene} with contact off the implicit run is {r:.1}× faster with every Y dihedral within \
                 {d:.2e}° (targets: {}).",
                verdicts(&[("≥ 20×", r >= 20.0), ("within 0.5°", d <= 0.5)])
            ),
            _ => format!("{scene} with contact off a run ended in an error."),
        });
    }
    if let Some(c) = paper(ContactMode::Auto) {
        s.push(match (&c.implicit, c.ratio(), c.max_dy_deg(), c.same_class()) {
            (Ok(i), Some(r), Some(d), Some(same)) => {
                let deepest = i.deepest_sampled_m.max(i.deepest_end_m);
                format!(
                    "{scene} with contact auto the implicit run is {r:.1}× faster, its deepest penetration \
                     {} m, its curvature class {} the explicit run's, and every Y dihedral within {d:.2e}° \
                     (targets: {}).",
                    metres(deepest),
                    if same { "the same as" } else { "not" },
                    verdicts(&[
                        ("≥ 10×", r >= 10.0),
                        ("no penetration", deepest == 0.0),
                        ("the same class", same)
                    ])
                )
            }
            _ => format!("{scene} with contact auto a run ended in an error."),
        });
    }
    (!s.is_empty()).then(|| s.join(" "))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn args(list: &[&str]) -> Vec<String> {
        list.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn the_defaults_are_the_issue_matrix() {
        let o = parse(&[]).unwrap();
        assert_eq!(o.loops, [3, 4, 6, 8]);
        assert_eq!(o.angles, [60.0, 104.05, 120.0]);
        assert_eq!(o.contacts, [ContactMode::Off, ContactMode::Auto]);
        assert_eq!(o.out, Path::new("docs/results"));
        assert_eq!(o.threads, 1);
        assert_eq!(o.rounds, 3);
        assert_eq!(command(&args(&["--out", "docs/results"])), "make implicit-matrix");
    }

    #[test]
    fn repeated_flags_replace_the_default_lists() {
        let o = parse(&args(&[
            "--loops",
            "3",
            "--loops",
            "4",
            "--angle",
            "90",
            "--contact",
            "off",
        ]))
        .unwrap();
        assert_eq!(o.loops, [3, 4]);
        assert_eq!(o.angles, [90.0]);
        assert_eq!(o.contacts, [ContactMode::Off]);
        assert_eq!(
            command(&args(&["--loops", "3", "--contact", "off"])),
            "cargo run --release -p origami-fpm-diagnostics --bin implicit-matrix -- --loops 3 --contact off"
        );
    }

    #[test]
    fn bad_arguments_name_the_flag() {
        let err = |list: &[&str]| parse(&args(list)).unwrap_err();
        assert_eq!(err(&["--contact", "on"]), "--contact: \"on\" is not off, auto or both");
        assert_eq!(err(&["--loops", "three"]), "--loops: cannot read \"three\"");
        assert_eq!(err(&["--angle"]), "--angle needs a value");
        assert_eq!(
            err(&["--angle", "NaN"]),
            "--angle: NaN is not a finite angle in degrees"
        );
        assert_eq!(err(&["--steps", "3"]), "unknown argument \"--steps\"");
        assert_eq!(err(&["--rounds", "0"]), "--rounds: at least one round");
    }

    #[test]
    fn the_y_difference_is_the_largest_in_degrees() {
        let pi = std::f64::consts::PI;
        let d = max_difference_deg(&[pi / 2.0, pi, 1.0], &[pi / 2.0 + pi / 180.0, pi - pi / 90.0, 1.0]);
        assert!((d - 2.0).abs() < 1e-12, "{d}");
    }

    #[test]
    fn a_failed_run_keeps_its_row_with_the_message() {
        let case = Case {
            loops: 3,
            angle: 104.05,
            contact: ContactMode::Auto,
            explicit: Err("contact.mode: a | b".into()),
            implicit: Err("refused \"here\"".into()),
        };
        let table = run_table(std::slice::from_ref(&case));
        assert!(
            table.contains("| 3 | 104.05 | auto | explicit | error | | | | | | | | | | | | | contact.mode: a \\| b |"),
            "{table}"
        );
        let csv = csv(std::slice::from_ref(&case));
        assert_eq!(
            csv.lines().nth(2),
            Some("3,104.05,auto,implicit,error,,,,,,,,,,,,,,,,,\"refused \"\"here\"\"\"")
        );
        assert_eq!(case.ratio(), None);
    }

    /// A run at rest with the given wall time, Y dihedrals, class and deepest penetration.
    fn at_rest(wall_s: f64, y: &[f64], class: &'static str, deepest_m: f64) -> Result<Run, String> {
        Ok(Run {
            stop: "rest",
            steps: 10,
            wall_s,
            slowest_s: wall_s,
            sim_time_s: 100.0,
            frames: 9,
            check_s: 0.0,
            deepest_sampled_m: deepest_m,
            deepest_end_m: 0.0,
            class,
            k1: 1.0,
            k2: 1.0,
            factorisations: None,
            newton_iterations: None,
            y: y.to_vec(),
            // The identity and one other symmetry: the Y creases in reverse order.
            y_images: vec![y.to_vec(), y.iter().rev().copied().collect()],
        })
    }

    #[test]
    fn a_mirror_copy_differs_by_nothing_up_to_symmetry() {
        let case = Case {
            loops: 8,
            angle: 120.0,
            contact: ContactMode::Auto,
            explicit: at_rest(40.0, &[1.0, 2.0], "flat", 0.0),
            implicit: at_rest(10.0, &[2.0, 1.0], "flat", 0.0),
        };
        assert!((case.max_dy_deg().unwrap() - 1f64.to_degrees()).abs() < 1e-12);
        assert_eq!(case.max_dy_sym_deg(), Some(0.0));
    }

    #[test]
    fn the_paragraph_says_the_figures_and_the_targets() {
        let deg = std::f64::consts::PI / 180.0;
        let cases = [
            Case {
                loops: 8,
                angle: 104.05,
                contact: ContactMode::Off,
                explicit: at_rest(25.0, &[1.0, 2.0], "dome", 1.6e-2),
                implicit: at_rest(1.25, &[1.0 + 0.25 * deg, 2.0], "dome", 0.0),
            },
            Case {
                loops: 8,
                angle: 104.05,
                contact: ContactMode::Auto,
                explicit: at_rest(50.0, &[1.0, 2.0], "dome", 0.0),
                implicit: at_rest(6.25, &[1.0, 2.0 - 0.5 * deg], "saddle", 2e-4),
            },
        ];
        assert_eq!(
            findings(&cases),
            "With contact `off`, in the 1 case that ran both methods the implicit run is 20.0× faster than the \
             explicit one, every Y dihedral ends within 2.50e-1° of the explicit run's (the largest difference at \
             8 loops, θN = 104.05°) and within 2.50e-1° up to the pattern's symmetry, and the curvature class is \
             the same in 1 of 1. The independent check finds \
             panels through each other in 1 of 2 runs (deepest 1.6e-2 m). With contact `auto`, in the 1 case that \
             ran both methods the implicit run is 8.0× faster than the explicit one, every Y dihedral ends within \
             5.00e-1° of the explicit run's (the largest difference at 8 loops, θN = 104.05°) and within 5.00e-1° \
             up to the pattern's symmetry, and the curvature class is the same in 0 of 1 (explicit / implicit: 8 loops, θN = 104.05°: dome / saddle). The \
             independent check finds panels through each other in 1 of 2 runs (deepest 2.0e-4 m). On the 8-loop \
             paper scene (θN = 104.05°) with contact off the implicit run is 20.0× faster with every Y dihedral \
             within 2.50e-1° (targets: ≥ 20× met, within 0.5° met). On the 8-loop paper scene (θN = 104.05°) \
             with contact auto the implicit run is 8.0× faster, its deepest penetration 2.0e-4 m, its curvature \
             class not the explicit run's, and every Y dihedral within 5.00e-1° (targets: ≥ 10× missed, no \
             penetration missed, the same class missed).\n"
        );
    }

    #[test]
    fn refused_runs_are_named_once_with_their_message() {
        let refused = || Err::<Run, String>("scene field `contact.mode` = \"auto\": not modelled".into());
        let cases = [3, 4].map(|loops| Case {
            loops,
            angle: 60.0,
            contact: ContactMode::Auto,
            explicit: at_rest(1.0, &[1.0], "dome", 0.0),
            implicit: refused(),
        });
        assert_eq!(
            findings(&cases),
            "With contact `auto` no case ran both methods. The independent check finds panels through each other \
             in 0 of 2 runs. 2 runs ended in an error: scene field `contact.mode` = \"auto\": not modelled.\n"
        );
    }
}
