//! `contact-cost [--out DIR]`: where the time of a contact step goes, on the Resch pattern, one
//! thread, in the windows the step benchmarks use (`benches/step.rs`): physical masses at Δt =
//! 5 µs from 1 ms for 1 000 steps (3 and 8 loops), and the paper's regime (masses × 4e4, Δt =
//! 1 ms, elastic bars) on 8 loops for 300 steps from 3 s (stacks opening), 20 s (quiet) and
//! 48 s (sustained late contacts). Writes `contact-cost.md` into DIR (default docs/results).
//!
//! Per window it steps the scene with contact `auto` and with contact off to the window's
//! start, then times the window from there five times for each, alternating, and keeps each
//! one's fastest repeat. For the contact run it reports the contact passes' phase times and counts (the
//! `contact-probe` feature's counters, of the fastest repeat), and from a fourth, untimed
//! repeat the pairs that no bound from a pair's exact distance at the step's start can clear:
//! those whose start distance less their features' relative motion over the step is below the
//! contact thickness h. Any detection that keeps contact exact must test those pairs that step.

use origami_fpm::contact::narrow_phase::{closest_point, relative_motion, segment_closest};
use origami_fpm::contact::probe::{self, Count, Figures, Phase, PHASES};
use origami_fpm::integrator::{step, Workspace};
use origami_fpm::io::write_atomic;
use origami_fpm::model::ContactMode;
use origami_fpm::{compile, Model, State};
use origami_fpm_diagnostics::provenance::{commit, machine, provenance, today};
use origami_fpm_diagnostics::scenes::{resch, resch_paper};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

const USAGE: &str = "usage: contact-cost [--out DIR]";

/// Timed repeats of each window; the fastest counts.
const REPEATS: usize = 5;

/// A window of steps.
struct Window {
    /// Column head.
    label: &'static str,
    /// Loops of the Resch pattern.
    loops: u32,
    /// The paper's regime (else physical masses).
    paper: bool,
    /// Steps before the window.
    from: u64,
    /// Steps in the window.
    steps: u64,
}

/// The step benchmarks' windows (`benches/step.rs`): physical masses from 1 ms (200 steps of
/// 5 µs), the paper's regime from 3 s, 20 s and 48 s (steps of 1 ms).
const WINDOWS: [Window; 5] = [
    Window {
        label: "3 loops, physical, 1 ms",
        loops: 3,
        paper: false,
        from: 200,
        steps: 1000,
    },
    Window {
        label: "8 loops, physical, 1 ms",
        loops: 8,
        paper: false,
        from: 200,
        steps: 1000,
    },
    Window {
        label: "8 loops, paper, 3 s",
        loops: 8,
        paper: true,
        from: 3000,
        steps: 300,
    },
    Window {
        label: "8 loops, paper, 20 s",
        loops: 8,
        paper: true,
        from: 20000,
        steps: 300,
    },
    Window {
        label: "8 loops, paper, 48 s",
        loops: 8,
        paper: true,
        from: 48000,
        steps: 300,
    },
];

/// What one window measured (per step, except `builds`).
#[derive(Default)]
struct Cost {
    /// The step without contact, µs.
    off: f64,
    /// The step with contact, µs.
    on: f64,
    /// The contact passes' figures over the fastest repeat.
    figures: Figures,
    /// Contact events (found in first passes).
    events: f64,
    /// Detection passes.
    passes: f64,
    /// List builds in the window.
    builds: u64,
    /// Resting pairs (each tested on its plane in a first pass).
    resting: f64,
    /// Resting pairs a first pass found no longer held by their planes.
    woken: f64,
    /// Pairs no start-distance bound clears (they must be tested).
    must_test: f64,
    /// Pairs within 100 h at the step's start.
    within_100h: f64,
    /// Candidate pairs in the list.
    candidates: f64,
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out = match &args[..] {
        [] => PathBuf::from("docs/results"),
        [flag, dir] if flag == "--out" => PathBuf::from(dir),
        [flag] if flag == "-h" || flag == "--help" => {
            println!("{USAGE}");
            return ExitCode::SUCCESS;
        }
        _ => {
            eprintln!("contact-cost: {USAGE}");
            return ExitCode::from(2);
        }
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a pool of one thread");
    let costs: Vec<Cost> = pool.install(|| WINDOWS.iter().map(measure).collect());
    let command = if args.is_empty() || args == ["--out", "docs/results"] {
        "make contact-cost".to_string()
    } else {
        format!(
            "cargo run --release -p origami-fpm-diagnostics --features contact-probe --bin contact-cost -- {}",
            args.join(" ")
        )
    };
    let page = page(&provenance(&command, &today(), &commit(), &machine()), &costs);
    let path = out.join("contact-cost.md");
    let written = std::fs::create_dir_all(&out)
        .map_err(|e| e.to_string())
        .and_then(|()| write_atomic(&path, page.as_bytes()).map_err(|e| e.to_string()));
    if let Err(e) = written {
        eprintln!("contact-cost: --out {}: {e}", out.display());
        return ExitCode::FAILURE;
    }
    eprintln!("wrote {}", path.display());
    ExitCode::SUCCESS
}

/// The window's scene: the physics tests' Resch scene with `w.loops` loops (physical masses,
/// or the paper's regime), contact `mode`.
fn model(w: &Window, mode: ContactMode) -> Model {
    let mut scene = if w.paper { resch_paper(w.loops) } else { resch(w.loops) };
    scene.contact.mode = mode;
    compile(&scene).expect("the study's scenes compile")
}

/// The state and workspace at the window's start.
fn start(model: &Model, w: &Window) -> (State, Workspace) {
    let mut ws = Workspace::new(model);
    let mut state = State::new(model);
    for _ in 0..w.from {
        step(model, &mut state, &mut ws);
    }
    (state, ws)
}

/// A run of the window from `at`: µs per step, the probe's figures, and the end state and
/// workspace.
fn timed(model: &Model, w: &Window, at: &(State, Workspace)) -> (f64, Figures, State, Workspace) {
    let (mut state, mut ws) = at.clone();
    probe::reset();
    let t = Instant::now();
    for _ in 0..w.steps {
        step(model, &mut state, &mut ws);
    }
    let us = t.elapsed().as_secs_f64() * 1e6 / w.steps as f64;
    (us, probe::figures(), state, ws)
}

fn measure(w: &Window) -> Cost {
    eprintln!("contact-cost: {}", w.label);
    let off_model = model(w, ContactMode::Off);
    let off_at = start(&off_model, w);
    let model = model(w, ContactMode::Auto);
    let at = start(&model, w);
    // The repeats alternate without and with contact, so that both meet the machine's drift;
    // each keeps its fastest.
    let mut off = f64::INFINITY;
    let mut best: Option<(f64, Figures, State, Workspace)> = None;
    for _ in 0..REPEATS {
        off = off.min(timed(&off_model, w, &off_at).0);
        let run = timed(&model, w, &at);
        if best.as_ref().is_none_or(|b| run.0 < b.0) {
            best = Some(run);
        }
    }
    let (on, figures, end, end_ws) = best.expect("at least one repeat");
    let n = w.steps as f64;
    let (state0, ws0) = &at;
    let cw0 = ws0.contact.as_ref().expect("contact auto");
    let cw1 = end_ws.contact.as_ref().expect("contact auto");
    let mut cost = Cost {
        off,
        on,
        figures,
        events: (end.contact_events - state0.contact_events) as f64 / n,
        passes: (end.contact_passes - state0.contact_passes) as f64 / n,
        builds: cw1.list.builds() - cw0.list.builds(),
        woken: (cw1.rest_wakes - cw0.rest_wakes) as f64 / n,
        ..Cost::default()
    };
    // The untimed repeat: per step, the resting pairs and the pairs no start-distance bound
    // clears, from the positions at the step's start and end.
    let h = model.contact.as_ref().expect("contact auto").thickness;
    let (mut state, mut ws) = at.clone();
    for _ in 0..w.steps {
        let x0 = state.position.clone();
        step(&model, &mut state, &mut ws);
        let list = &ws.contact.as_ref().expect("contact auto").list;
        cost.resting += (list.resting[0].len() + list.resting[1].len()) as f64 / n;
        let x1 = &state.position;
        let vf = list.candidates.iter().map(|c| (false, c.particles()));
        let ee = list.edge_candidates.iter().map(|c| (true, c.particles()));
        for (edges, ps) in vf.chain(ee) {
            let [a, b, c, d] = ps.map(|p| x0[p as usize]);
            let d0 = if edges {
                segment_closest(&a, &b, &c, &d).2
            } else {
                (a - closest_point(&a, &b, &c, &d).1).norm()
            };
            let [ma, mb, mc, md] = ps.map(|p| x1[p as usize] - x0[p as usize]);
            let motion = if edges {
                relative_motion([ma, mb], [mc, md])
            } else {
                relative_motion([ma], [mb, mc, md])
            };
            cost.must_test += f64::from(u8::from(d0 - motion < h)) / n;
            cost.within_100h += f64::from(u8::from(d0 < 100.0 * h)) / n;
            cost.candidates += 1.0 / n;
        }
    }
    cost
}

fn page(header: &str, costs: &[Cost]) -> String {
    let mut t = String::new();
    let _ = writeln!(t, "{header}\n\n# What a contact step costs\n");
    let _ = writeln!(
        t,
        "The Resch pattern on one thread, per step. Each window starts from the state the scene \
         reaches at its start with contact `auto`, and without contact from the state that \
         scene reaches without it; each is timed {REPEATS} times, the two alternating, and each \
         figure is from its fastest repeat. Phase times and counts \
         come from counters in the contact passes (the `contact-probe` feature, built for this \
         study only). The last rows come from one more, untimed repeat: *must test* counts the \
         pairs whose exact distance at the step's start less the largest relative motion of \
         their features' corners over the step is below the contact thickness h, which no \
         bound from start distances and motion can clear, so every exact detection must test \
         them.\n"
    );
    let _ = write!(t, "| |");
    for w in &WINDOWS {
        let _ = write!(t, " {} |", w.label);
    }
    let _ = write!(t, "\n|---|");
    for _ in &WINDOWS {
        let _ = write!(t, "---|");
    }
    t.push('\n');
    let n = |w: &Window| w.steps as f64;
    let row = |t: &mut String, name: &str, cell: &dyn Fn(&Window, &Cost) -> String| {
        let _ = write!(t, "| {name} |");
        for (w, c) in WINDOWS.iter().zip(costs) {
            let _ = write!(t, " {} |", cell(w, c));
        }
        t.push('\n');
    };
    let us = |w: &Window, c: &Cost, p: Phase| c.figures.nanos[p as usize] as f64 / 1e3 / n(w);
    let per = |w: &Window, c: &Cost, k: Count| c.figures.counts[k as usize] as f64 / n(w);
    row(&mut t, "step without contact, µs", &|_, c| format!("{:.1}", c.off));
    row(&mut t, "step with contact, µs", &|_, c| format!("{:.1}", c.on));
    row(&mut t, "ratio", &|_, c| format!("{:.1}×", c.on / c.off));
    let phases: [(&str, Phase); PHASES] = [
        ("… list builds, µs", Phase::Build),
        ("… triggers and selection, µs", Phase::Select),
        ("… hinge layer, µs", Phase::Hinges),
        ("… resting planes and pair checks, µs", Phase::Pairs),
        ("… events: rows, solves, re-linearisations, µs", Phase::Events),
    ];
    for (name, p) in phases {
        row(&mut t, name, &|w, c| format!("{:.1}", us(w, c, p)));
    }
    row(&mut t, "events alone / step without contact", &|w, c| {
        format!("{:.1}×", us(w, c, Phase::Events) / c.off)
    });
    row(
        &mut t,
        "contact without its pair checks / step without contact",
        &|w, c| {
            let rest: f64 = [Phase::Build, Phase::Select, Phase::Hinges, Phase::Events]
                .iter()
                .map(|&p| us(w, c, p))
                .sum();
            format!("{:.1}×", rest / c.off)
        },
    );
    row(&mut t, "events; passes", &|_, c| {
        format!("{:.1}; {:.2}", c.events, c.passes)
    });
    row(&mut t, "solves; rows; conjugate-gradient iterations", &|w, c| {
        format!(
            "{:.1}; {:.0}; {:.0}",
            per(w, c, Count::Solves),
            per(w, c, Count::Rows),
            per(w, c, Count::Iterations)
        )
    });
    row(&mut t, "list builds in the window", &|_, c| c.builds.to_string());
    row(
        &mut t,
        "first-pass selection (vertex–panel + edge–edge)",
        &|w, c| {
            format!(
                "{:.0} + {:.0}",
                per(w, c, Count::FirstPassVertexPanel),
                per(w, c, Count::FirstPassEdgeEdge)
            )
        },
    );
    row(&mut t, "resting pairs tested on their planes; woken", &|_, c| {
        format!("{:.0}; {:.1}", c.resting, c.woken)
    });
    row(&mut t, "pair checks, all passes", &|w, c| {
        format!("{:.0}", per(w, c, Count::Checks))
    });
    let share = |w: &Window, c: &Cost, k: Count| {
        let checks = per(w, c, Count::Checks);
        if checks > 0.0 {
            format!("{:.0}%", 100.0 * per(w, c, k) / checks)
        } else {
            "–".into()
        }
    };
    row(
        &mut t,
        "… cleared by the reaches / travel bound / plane / end distances",
        &|w, c| {
            format!(
                "{} / {} / {} / {}",
                share(w, c, Count::ReachClear),
                share(w, c, Count::TravelClear),
                share(w, c, Count::PlaneClear),
                share(w, c, Count::EndsClear)
            )
        },
    );
    row(&mut t, "… to the swept narrow phase", &|w, c| {
        let cleared: f64 = [
            Count::ReachClear,
            Count::TravelClear,
            Count::PlaneClear,
            Count::EndsClear,
        ]
        .iter()
        .map(|&k| per(w, c, k))
        .sum();
        format!("{:.0}", per(w, c, Count::Checks) - cleared)
    });
    row(&mut t, "candidates", &|_, c| format!("{:.0}", c.candidates));
    row(&mut t, "pairs within 100 h at the step's start", &|_, c| {
        format!("{:.0}", c.within_100h)
    });
    row(&mut t, "pairs that must be tested", &|_, c| {
        format!("{:.0}", c.must_test)
    });
    t
}
