//! `contact-matrix [OPTIONS] CASE...`: runs Resch unfoldings with contact and prints, per case,
//! the deepest penetration the independent check (`origami_fpm_diagnostics::penetration`, the
//! physics tests' own) finds on sampled frames and at the end, the stop reason, steps, wall time
//! per step, contact events, passes, impact-zone and unresolved steps, the contact solver's
//! residual, the D3 deviation of the final crease angles (largest, then per generator: rotation,
//! mirror), how many Y creases end at or below 0.5 rad, and the energy balance error. For the
//! first penetration found it also prints which edges pass through which panel and where the two
//! panels started.
//!
//! Run: `cargo run --release -p origami-fpm-diagnostics --bin contact-matrix -- 8:paper:120
//! 3:physical:104.05:0.1`.
//!
//! A CASE is `LOOPS:REGIME:THETA_N[:T_END]`: REGIME `paper` (Δt = 1 ms, masses × 4e4, sampled
//! every 10 ms, T_END default 60 s) or `physical` (physical masses, Δt = 5 µs, sampled every
//! 0.1 ms, T_END default 0.1 s); THETA_N the Y creases' neutral angle in degrees. Contact is
//! `auto`, one thread.
//!
//! OPTIONS (applied to every case):
//! * `--dt S`: time step, s.
//! * `--opening DEG`: Y-crease opening of the start state.
//! * `--max-passes N`: `contact.max_passes`.
//! * `--thickness F`, `--margin F`: `contact.thickness` and `contact.margin` as fractions of the
//!   shortest bar (side / √3).
//! * `--sample S`: sample interval of `physical` cases, s (default 1e-4).
//! * `--watch-every N`: check every N-th sample for penetrations (default 5).
//! * `--contact-off`: contact mode `off` (to see what contact prevents).
//! * `--track-d3`: print each decade (from 1e-9 rad) the D3 deviation passes, and when; `paper`
//!   cases are then sampled every 1 ms.
//! * `--trace-panels A,B,T0,T1`: print panel B's corners' distances from panel A's plane and
//!   both panels' corners at every sample with T0·1e-4 s ≤ t ≤ T1·1e-4 s.

use origami_fpm::analysis::crease_angles;
use origami_fpm::analysis::energy::EnergySample;
use origami_fpm::analysis::symmetry::{symmetry_deviation, symmetry_deviations};
use origami_fpm::model::ContactMode;
use origami_fpm::pattern::CreaseKind;
use origami_fpm::{run, Flow, Model, Observer, State};
use origami_fpm_diagnostics::observers::PenetrationWatch;
use origami_fpm_diagnostics::penetration::deepest_now;
use origami_fpm_diagnostics::scenes::{resch, resch_paper};
use std::process::ExitCode;
use std::str::FromStr;

const USAGE: &str = "usage: contact-matrix [--dt S] [--opening DEG] [--max-passes N] [--thickness F] \
                     [--margin F] [--sample S] [--watch-every N] [--contact-off] [--track-d3] \
                     [--trace-panels A,B,T0,T1] LOOPS:paper|physical:THETA_N[:T_END]...";

/// The options shared by every case.
#[derive(Default)]
struct Options {
    dt: Option<f64>,
    opening: Option<f64>,
    max_passes: Option<u32>,
    thickness: Option<f64>,
    margin: Option<f64>,
    sample: Option<f64>,
    watch_every: Option<u64>,
    contact_off: bool,
    track_d3: bool,
    trace: Option<[usize; 4]>,
}

fn main() -> ExitCode {
    let (opts, cases) = match parse(std::env::args().skip(1)) {
        Ok(parsed) => parsed,
        Err(e) => {
            eprintln!("{e}\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    if cases.is_empty() {
        eprintln!("{USAGE}");
        return ExitCode::from(2);
    }
    for case in &cases {
        if let Err(e) = report(case, &opts) {
            eprintln!("{case}: error: {e}");
            return ExitCode::FAILURE;
        }
    }
    ExitCode::SUCCESS
}

fn value<T: FromStr>(flag: &str, v: Option<String>) -> Result<T, String> {
    let v = v.ok_or_else(|| format!("{flag} needs a value"))?;
    v.parse().map_err(|_| format!("{flag}: cannot read {v:?}"))
}

fn parse(mut args: impl Iterator<Item = String>) -> Result<(Options, Vec<String>), String> {
    let mut o = Options::default();
    let mut cases = Vec::new();
    while let Some(a) = args.next() {
        match a.as_str() {
            "--dt" => o.dt = Some(value(&a, args.next())?),
            "--opening" => o.opening = Some(value(&a, args.next())?),
            "--max-passes" => o.max_passes = Some(value(&a, args.next())?),
            "--thickness" => o.thickness = Some(value(&a, args.next())?),
            "--margin" => o.margin = Some(value(&a, args.next())?),
            "--sample" => o.sample = Some(value(&a, args.next())?),
            "--watch-every" => o.watch_every = Some(value(&a, args.next())?),
            "--contact-off" => o.contact_off = true,
            "--track-d3" => o.track_d3 = true,
            "--trace-panels" => {
                let spec: String = value(&a, args.next())?;
                let ids: Vec<usize> = spec
                    .split(',')
                    .map(|v| v.parse().map_err(|_| format!("--trace-panels: cannot read {v:?}")))
                    .collect::<Result<_, _>>()?;
                o.trace = Some(
                    ids.try_into()
                        .map_err(|_| "--trace-panels A,B,T0,T1: two panels, two times in 1e-4 s".to_string())?,
                );
            }
            "-h" | "--help" => return Err(String::new()),
            flag if flag.starts_with("--") => return Err(format!("unknown option {flag}")),
            _ => cases.push(a),
        }
    }
    Ok((o, cases))
}

/// The tests' penetration watch, and with it the D3 deviation and a pair of panels when asked.
struct Watch {
    /// The independent penetration check every few samples (the deepest, the first).
    pen: PenetrationWatch,
    /// With `--track-d3`: the last decade (from 1e-9 rad) the D3 deviation of the crease angles
    /// passed, and when; each new decade is printed as it is passed.
    asym: Option<(f64, f64)>,
    track_d3: bool,
    /// `--trace-panels`: panels A, B and times T0, T1 in 1e-4 s.
    trace: Option<[usize; 4]>,
}

impl Observer for Watch {
    fn observe(&mut self, model: &Model, state: &State, sample: &EnergySample) -> Flow {
        if self.track_d3 {
            let d = symmetry_deviation(model, &state.crease_theta);
            let next = self.asym.map_or(1e-9, |(_, a)| a * 10.0);
            if d > next && next < 1.0 {
                println!("  D3 {d:.2e} at t={:.4}", state.time);
                self.asym = Some((state.time, next));
            }
        }
        if let Some(ids) = self.trace {
            trace_panels(model, state, ids);
        }
        self.pen.observe(model, state, sample)
    }
}

/// Prints where panel B's corners are from panel A's plane, and both panels' corners (mm),
/// while the time is within [T0, T1] of `ids` = [A, B, T0, T1] (times in 1e-4 s).
fn trace_panels(model: &Model, state: &State, ids: [usize; 4]) {
    let (t0, t1) = (ids[2] as f64 * 1e-4, ids[3] as f64 * 1e-4);
    if state.time < t0 || state.time > t1 {
        return;
    }
    let x = &state.position;
    let (pa, pb) = (model.panel_nodes[ids[0]], model.panel_nodes[ids[1]]);
    let tri = |n: [u32; 3]| n.map(|v| x[v as usize]);
    let ta = tri(pa);
    let nrm = (ta[1] - ta[0]).cross(&(ta[2] - ta[0])).normalize();
    let dist: Vec<String> = pb
        .iter()
        .map(|&v| format!("{v}:{:+.3e}", nrm.dot(&(x[v as usize] - ta[0]))))
        .collect();
    let pts: Vec<String> = pa
        .iter()
        .chain(&pb)
        .map(|&v| {
            let y = x[v as usize] * 1e3;
            format!("{v}({:.3},{:.3},{:.3})", y.x, y.y, y.z)
        })
        .collect();
    println!(
        "  t={:.5} B-from-A-plane {} | {}",
        state.time,
        dist.join(" "),
        pts.join(" ")
    );
}

fn report(case: &str, o: &Options) -> Result<(), String> {
    let f: Vec<&str> = case.split(':').collect();
    if !(3..=4).contains(&f.len()) {
        return Err("a case is LOOPS:paper|physical:THETA_N[:T_END]".into());
    }
    let loops: u32 = value("LOOPS", Some(f[0].into()))?;
    let neutral: f64 = value("THETA_N", Some(f[2].into()))?;
    let t_end: Option<f64> = f.get(3).map(|t| value("T_END", Some(t.to_string()))).transpose()?;
    let mut scene = match f[1] {
        "paper" => {
            let mut s = resch_paper(loops);
            s.solver.t_end = t_end.unwrap_or(60.0);
            if o.track_d3 {
                s.solver.sample_interval = 1e-3;
            }
            s
        }
        "physical" => {
            let mut s = resch(loops);
            s.solver.t_end = t_end.unwrap_or(0.1);
            s.solver.sample_interval = o.sample.unwrap_or(1e-4);
            s
        }
        other => return Err(format!("regime {other:?}: paper or physical")),
    };
    scene.contact.mode = if o.contact_off {
        ContactMode::Off
    } else {
        ContactMode::Auto
    };
    scene.creases.neutral_angle_deg = neutral;
    scene.contact.max_passes = o.max_passes;
    let shortest_bar = scene.pattern.side / 3f64.sqrt();
    scene.contact.thickness = o.thickness.map(|f| f * shortest_bar);
    scene.contact.margin = o.margin.map(|f| f * shortest_bar);
    if let Some(deg) = o.opening {
        scene.pattern.opening_deg = Some(deg);
    }
    if let Some(dt) = o.dt {
        scene.solver.dt = dt.into();
    }
    let model = origami_fpm::compile(&scene).map_err(|e| e.to_string())?;
    let mut state = State::new(&model);
    let side = scene.pattern.side;
    let mut watch = Watch {
        pen: PenetrationWatch::new(o.watch_every.unwrap_or(5), 1e-9 * side),
        asym: None,
        track_d3: o.track_d3,
        trace: o.trace,
    };
    let started = std::time::Instant::now();
    let report = run(&model, &mut state, &mut watch).map_err(|e| e.to_string())?;
    let wall = started.elapsed().as_secs_f64();
    if let Some(i) = &report.instability {
        println!("  unstable: {} {}", i.element, i.what);
    }
    let end = deepest_now(&model, &state, 1e-9 * side);
    let theta = crease_angles(&model, &state);
    let per_generator = symmetry_deviations(&model, &theta);
    let y: Vec<usize> = (0..model.creases())
        .filter(|&c| model.crease_kind[c] == CreaseKind::Y)
        .collect();
    let y_shut = y.iter().filter(|&&c| theta[c] <= 0.5).count();
    println!(
        "{case}: {:?} t={:.3} steps={} wall={wall:.1}s ({:.0} us/step) frames={} deepest={:.2e} at {:?} end={end:.2e} \
         events={} passes={} zones={} unresolved={} residual={:.1e} D3={:.1e} (rotation, mirror: {}) \
         y_shut={y_shut}/{} balance={:.2e}",
        report.stop_reason,
        report.sim_time,
        report.steps,
        1e6 * wall / report.steps as f64,
        watch.pen.frames,
        watch.pen.deepest,
        watch.pen.worst,
        state.contact_events,
        state.contact_passes,
        state.contact_zone_steps,
        state.contact_unresolved_steps,
        state.contact_max_penetration,
        per_generator.iter().cloned().fold(0.0, f64::max),
        per_generator
            .iter()
            .map(|d| format!("{d:.1e}"))
            .collect::<Vec<_>>()
            .join(", "),
        y.len(),
        report.energy.balance_error()
    );
    if let Some((t, d)) = watch.asym {
        println!("  D3 deviation last passed {d:.0e} rad at t={t:.3}");
    }
    if let Some((t, (a, b))) = watch.pen.first {
        let tucks = origami_fpm::io::mesh::panel_tucks(&model);
        let na = model.panel_nodes[a];
        let nb = model.panel_nodes[b];
        let shared: Vec<u32> = na.iter().filter(|v| nb.contains(v)).copied().collect();
        let x0 = &model.particle_initial;
        let normal = |n: [u32; 3]| {
            let [p, q, r] = n.map(|v| x0[v as usize]);
            (q - p).cross(&(r - p)).normalize()
        };
        let coincident: Vec<(u32, u32)> = na
            .iter()
            .flat_map(|&u| nb.iter().map(move |&v| (u, v)))
            .filter(|&(u, v)| u != v && (x0[u as usize] - x0[v as usize]).norm() < 1e-9)
            .collect();
        println!(
            "  first at t={t:.3}: panels {a} {na:?} (tuck {:?}) and {b} {nb:?} (tuck {:?}); shared {shared:?}; \
             start normals dot {:.3}; coincident start vertices {coincident:?}; start z {:?} / {:?}",
            tucks[a],
            tucks[b],
            normal(na).dot(&normal(nb)),
            na.map(|v| x0[v as usize].z),
            nb.map(|v| x0[v as usize].z),
        );
        for v in na.iter().chain(&nb) {
            let x = x0[*v as usize] * 1e3;
            println!("    particle {v}: start ({:.4}, {:.4}, {:.4}) mm", x.x, x.y, x.z);
        }
    }
    Ok(())
}
