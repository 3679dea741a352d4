//! The `origami-fpm` binary: run, check and pattern on real files; bad input exits non-zero
//! with one line.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_origami-fpm"))
}

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("origami-fpm-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn stderr_line(out: &Output) -> String {
    let text = String::from_utf8_lossy(&out.stderr).trim().to_string();
    assert_eq!(text.lines().count(), 1, "one line on stderr, got: {text}");
    text
}

#[test]
fn run_writes_a_summary_with_the_documented_keys() {
    let summary = tmp("simple.json");
    let state = tmp("simple-state.json");
    let out = bin()
        .args(["run", "--quiet", "--summary"])
        .arg(&summary)
        .arg("--state")
        .arg(&state)
        .arg(examples().join("simple-fold.toml"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(&summary).unwrap()).unwrap();
    for key in ["particles", "bars", "creases", "panels", "tucks"] {
        assert!(json["model"][key].is_u64(), "model.{key}");
    }
    assert_eq!(json["model"]["creases"], 1);
    for key in ["dt", "steps", "sim_time", "wall_time_s", "threads", "mass_scaling"] {
        assert!(json["solver"][key].is_number(), "solver.{key}");
    }
    assert_eq!(json["solver"]["stop_reason"], "rest");
    for key in [
        "stored",
        "released",
        "remaining",
        "strain",
        "kinetic",
        "damping",
        "balance_error",
    ] {
        assert!(json["energy"][key].is_number(), "energy.{key}");
    }
    // The default mode; two panels at 1° opening to 104° cannot close through 0 (the rule of
    // "auto"), and share their only crease, so no layer runs.
    assert_eq!(json["contact"]["mode"], "auto");
    assert_eq!(json["contact"]["layers"], serde_json::json!([]));
    assert_eq!(json["contact"]["events"], 0);
    assert!(json["energy"]["contact"].is_number());
    let st: serde_json::Value = serde_json::from_slice(&std::fs::read(&state).unwrap()).unwrap();
    assert_eq!(st["positions"].as_array().unwrap().len(), 4);
    assert_eq!(st["panels"], serde_json::json!([[0, 1, 2], [3, 2, 1]]));
    // The free hinge keeps its side length: |x0 − x1| = 30 mm.
    let p: Vec<Vec<f64>> = serde_json::from_value(st["positions"].clone()).unwrap();
    let d = ((p[0][0] - p[1][0]).powi(2) + (p[0][1] - p[1][1]).powi(2) + (p[0][2] - p[1][2]).powi(2)).sqrt();
    assert!((d - 0.03).abs() < 1e-9, "edge length {d}");
    let crease = &json["creases"][0];
    assert_eq!(crease["kind"], "fold");
    assert!(crease["tuck"].is_null() && crease["ring"].is_null());
    let d = crease["dihedral_deg"].as_f64().unwrap();
    assert!((d - 104.05).abs() < 0.01, "final dihedral {d}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("stopped: rest"), "{stdout}");
}

#[test]
fn resch_summary_names_tucks_and_rings() {
    let summary = tmp("resch1.json");
    let out = bin()
        .args(["run", "--quiet", "--threads", "1", "--summary"])
        .arg(&summary)
        .arg(examples().join("resch-1-paper.toml"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(&summary).unwrap()).unwrap();
    assert_eq!(json["model"]["tucks"], 1);
    assert_eq!(json["solver"]["threads"], 1);
    let creases = json["creases"].as_array().unwrap();
    assert_eq!(creases.len(), 12);
    let y: Vec<f64> = creases
        .iter()
        .filter(|c| c["kind"] == "y")
        .map(|c| c["dihedral_deg"].as_f64().unwrap())
        .collect();
    assert_eq!(y.len(), 3);
    for c in creases {
        assert_eq!(c["tuck"], 0);
        assert_eq!(c["ring"], 0);
    }
    // Paper's regime, θN = 90°, k = 0.02: α1 = 84.79° (tests/physics/paper_fig5.rs).
    for d in y {
        assert!((d - 84.786).abs() < 0.01, "Y dihedral {d}");
    }
}

#[test]
fn check_prints_sizes_and_the_critical_step() {
    let out = bin()
        .args(["check", "--json"])
        .arg(examples().join("resch-3-paper.toml"))
        .output()
        .unwrap();
    assert!(out.status.success());
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["model"]["particles"], 109);
    assert_eq!(json["model"]["creases"], 228);
    assert_eq!(json["model"]["tucks"], 19);
    let dt = json["dt_critical"].as_f64().unwrap();
    // Masses ×4e4 make the bars' critical step 200× the physical ~1.1e-5 s.
    assert!(dt > 1e-3 && dt < 5e-3, "dt_critical {dt}");
}

#[test]
fn pattern_writes_an_svg_with_every_crease() {
    let svg = tmp("resch2.svg");
    let out = bin()
        .args(["pattern", "resch", "--loops", "2", "--svg"])
        .arg(&svg)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"));
    // 84 creases in red/blue, and 114 − 84 = 30 free edges in black.
    let creases = text.matches("stroke=\"#d62728\"").count() + text.matches("stroke=\"#1f77b4\"").count();
    assert_eq!(creases, 84);
    assert_eq!(text.matches("stroke=\"black\"").count(), 30);
}

#[test]
fn bad_input_fails_with_one_line() {
    let cases: [(&str, &str); 4] = [
        (
            "[pattern]\nkind = \"resch\"\nloops = 2\nside = 0.03\n[solver]\nbogus = 1\n",
            "bogus",
        ),
        ("[pattern]\nkind = \"resch\"\nloops = 0\nside = 0.03\n", "pattern.loops"),
        ("[pattern]\nkind = \"resch\"\nloops = 2\nside = -0.03\n", "pattern.side"),
        ("this is not toml", "line 1"),
    ];
    for (i, (text, needle)) in cases.iter().enumerate() {
        let path = tmp(&format!("bad{i}.toml"));
        std::fs::write(&path, text).unwrap();
        let out = bin().arg("run").arg(&path).output().unwrap();
        assert!(!out.status.success());
        let line = stderr_line(&out);
        assert!(line.contains(needle), "{needle}: {line}");
    }
    let out = bin().args(["run", "/nonexistent.toml"]).output().unwrap();
    assert!(!out.status.success());
    assert!(stderr_line(&out).contains("/nonexistent.toml"));
    let out = bin()
        .args(["pattern", "resch", "--loops", "0", "--svg", "/tmp/x.svg"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(stderr_line(&out).contains("pattern.loops"));
}

#[test]
fn ctrl_c_stops_cleanly_with_a_summary() {
    let summary = tmp("interrupted.json");
    let child = bin()
        .args(["run", "--quiet", "--summary"])
        .arg(&summary)
        .arg(examples().join("resch-3-physical.toml"))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let started = std::time::Instant::now();
    let out = child.wait_with_output().unwrap();
    assert!(
        started.elapsed().as_secs_f64() < 2.0,
        "took {:?} to stop",
        started.elapsed()
    );
    assert_eq!(out.status.code(), Some(130), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(&summary).unwrap()).unwrap();
    assert_eq!(json["solver"]["stop_reason"], "interrupted");
    let t = json["solver"]["sim_time"].as_f64().unwrap();
    assert!(t > 0.0 && t < 20.0, "stopped at t = {t}");
}

#[test]
fn an_unstable_time_step_stops_with_one_line_not_nan() {
    let scene = tmp("unstable.toml");
    let text = std::fs::read_to_string(examples().join("simple-fold.toml")).unwrap();
    let text = text.replace("dt = 5e-6 ", "allow_unstable_dt = true\ndt = 2e-4 ");
    std::fs::write(&scene, text).unwrap();
    let summary = tmp("unstable.json");
    let state = tmp("unstable-state.json");
    let out = bin()
        .args(["run", "--quiet", "--summary"])
        .arg(&summary)
        .arg("--state")
        .arg(&state)
        .arg(&scene)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let line = stderr_line(&out);
    assert!(
        line.contains("unstable at step") && line.contains("solver.dt"),
        "{line}"
    );
    // The summary and state are those of the last good sample: finite (JSON has no NaN; a
    // non-finite number would be written as null).
    let text = std::fs::read_to_string(&summary).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    for (key, value) in json["energy"].as_object().unwrap() {
        assert!(value.is_number(), "energy.{key} = {value}");
    }
    for c in json["creases"].as_array().unwrap() {
        assert!(c["dihedral_deg"].is_number(), "{c}");
    }
    assert_eq!(json["solver"]["stop_reason"], "unstable");
    let i = &json["solver"]["instability"];
    assert!(i["step"].as_u64().unwrap() > 0);
    assert!(i["suggested_dt"].as_f64().unwrap() < 1e-5);
    assert!(i["element"].as_str().unwrap().contains(' '));
    assert!(!std::fs::read_to_string(&state).unwrap().contains("null"));
}

#[test]
fn run_writes_fold_obj_and_vtk_that_read_back() {
    let scene = tmp("meshes.toml");
    let text = std::fs::read_to_string(examples().join("resch-3-paper.toml")).unwrap();
    std::fs::write(&scene, text.replace("t_end = 60.0", "t_end = 0.5")).unwrap();
    let (fold, obj, vtk) = (tmp("run.fold"), tmp("run.obj"), tmp("run.vtk"));
    let out = bin()
        .args(["run", "--quiet", "--fold"])
        .arg(&fold)
        .arg("--obj")
        .arg(&obj)
        .arg("--vtk")
        .arg(&vtk)
        .arg(&scene)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // FOLD: 109 vertices, 168 faces, 276 edges (228 folds, 48 boundary), two frames.
    let f: serde_json::Value = serde_json::from_slice(&std::fs::read(&fold).unwrap()).unwrap();
    assert_eq!(f["file_spec"], 1.2);
    assert_eq!(f["vertices_coords"].as_array().unwrap().len(), 109);
    assert_eq!(f["faces_vertices"].as_array().unwrap().len(), 168);
    let letters = f["edges_assignment"].as_array().unwrap();
    assert_eq!(letters.len(), 276);
    assert_eq!(letters.iter().filter(|l| *l == "B").count(), 48);
    assert_eq!(f["file_frames"].as_array().unwrap().len(), 2);
    // A Y crease folded to 0.02° at the start is a valley of fold angle 179.98.
    let start = f["file_frames"][0]["edges_foldAngle"].as_array().unwrap();
    assert!(start.iter().any(|a| (a.as_f64().unwrap() - 179.98).abs() < 1e-4));
    // OBJ: 109 vertices, 168 faces.
    let o = std::fs::read_to_string(&obj).unwrap();
    assert_eq!(o.lines().filter(|l| l.starts_with("v ")).count(), 109);
    assert_eq!(o.lines().filter(|l| l.starts_with("f ")).count(), 168);
    let v = std::fs::read_to_string(&vtk).unwrap();
    assert!(v.contains("POINTS 109 double") && v.contains("CELLS 168 672") && v.contains("SCALARS gaussian_curvature"));
}

#[test]
fn pattern_resch_writes_fold_that_a_fold_scene_runs() {
    let fold = tmp("resch2.fold");
    let out = bin()
        .args(["pattern", "resch", "--loops", "2", "--fold"])
        .arg(&fold)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let scene = tmp("fold-scene.toml");
    std::fs::write(
        &scene,
        format!(
            "[pattern]\nkind = \"fold\"\npath = \"{}\"\nside = 1.0\n[solver]\ndt = 1e-3\nmass_scaling = 4e4\nt_end = 1.0\n",
            fold.file_name().unwrap().to_string_lossy()
        ),
    )
    .unwrap();
    let summary = tmp("fold-scene.json");
    let out = bin()
        .args(["run", "--quiet", "--summary"])
        .arg(&summary)
        .arg(&scene)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(&summary).unwrap()).unwrap();
    assert_eq!(json["model"]["particles"], 49);
    assert_eq!(json["model"]["creases"], 84);
}

/// A missing output folder fails at once, before any step: the run would take minutes.
#[test]
fn an_unwritable_output_path_fails_before_the_run() {
    for flag in ["--summary", "--state", "--fold", "--obj", "--vtk"] {
        let started = std::time::Instant::now();
        let out = bin()
            .args(["run", "--quiet", flag, "/nonexistent-folder/out.file"])
            .arg(examples().join("resch-3-physical.toml"))
            .output()
            .unwrap();
        assert!(!out.status.success(), "{flag}");
        let line = stderr_line(&out);
        assert!(
            line.contains("/nonexistent-folder/out.file") && line.contains("cannot be written"),
            "{flag}: {line}"
        );
        assert!(out.stdout.is_empty(), "{flag}: the run started");
        // The scene runs 4 million steps to t_end; the refusal comes before the first.
        assert!(started.elapsed().as_secs_f64() < 1.0, "{flag}: {:?}", started.elapsed());
    }
    let folder = tmp("");
    let out = bin()
        .args(["run", "--quiet", "--summary"])
        .arg(&folder)
        .arg(examples().join("simple-fold.toml"))
        .output()
        .unwrap();
    assert!(stderr_line(&out).contains("is a folder"));
}

/// Argument errors come whole, as clap words them: the missing argument, the usage, the
/// subcommands of a bare call, "a similar argument exists".
#[test]
fn argument_errors_show_the_usage() {
    let out = bin().args(["run"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("<SCENE>") && err.contains("Usage:"), "{err}");
    let out = bin().output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    for command in ["run", "check", "tradeoff", "pattern"] {
        assert!(err.contains(command), "bare call lists `{command}`: {err}");
    }
    let out = bin().args(["run", "--summry", "s.json", "x.toml"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--summary"));
    let out = bin().args(["--help"]).output().unwrap();
    assert!(out.status.success() && String::from_utf8_lossy(&out.stdout).contains("Usage:"));
}

/// The simple fold of `examples/simple-fold.toml` run for 2000 steps only (10 ms).
fn short_simple_fold(extra: &str) -> String {
    let text = std::fs::read_to_string(examples().join("simple-fold.toml")).unwrap();
    format!("{}{extra}", text.replace("t_end = 40.0", "t_end = 0.01"))
}

/// `loops = -1` or `2.5` names the field and says what a scene may hold there, with no Rust
/// type name.
#[test]
fn a_wrong_kind_of_value_is_said_in_the_scenes_terms() {
    for (loops, expected) in [
        ("-1", "expected a whole number >= 0, found -1"),
        ("2.5", "expected a whole number >= 0, found 2.5"),
    ] {
        let path = tmp(&format!("loops{loops}.toml"));
        std::fs::write(
            &path,
            format!("[pattern]\nkind = \"resch\"\nloops = {loops}\nside = 0.03\n"),
        )
        .unwrap();
        let out = bin().arg("check").arg(&path).output().unwrap();
        assert!(!out.status.success());
        let line = stderr_line(&out);
        assert!(
            line.ends_with(&format!("line 3: `pattern.loops`: {expected}")),
            "{line}"
        );
        for rust in ["u32", "usize", "f64", "invalid type", "invalid value"] {
            assert!(!line.contains(rust), "{line}");
        }
    }
}

/// More threads than cores warn, naming both numbers and where the number came from.
#[test]
fn more_threads_than_cores_warn() {
    let cores = std::thread::available_parallelism().unwrap().get();
    let scene = tmp("threads.toml");
    std::fs::write(&scene, short_simple_fold("")).unwrap();
    let out = bin()
        .args(["run", "--quiet", "--threads", &(cores + 1).to_string()])
        .arg(&scene)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let noun = if cores == 1 { "core" } else { "cores" };
    assert_eq!(
        stderr_line(&out),
        format!(
            "warning: --threads {} is more than the {cores} {noun} available: the threads take turns on them, which slows the run (the results are the same on any number of threads)",
            cores + 1
        )
    );
    std::fs::write(
        &scene,
        short_simple_fold("").replace("[solver]", &format!("[solver]\nthreads = {}", cores + 1)),
    )
    .unwrap();
    let out = bin().arg("check").arg(&scene).output().unwrap();
    assert!(out.status.success());
    assert!(
        stderr_line(&out).starts_with(&format!(
            "warning: solver.threads = {} is more than the {cores} {noun} available",
            cores + 1
        )),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = bin()
        .args(["run", "--quiet", "--threads", &cores.to_string()])
        .arg(&scene)
        .output()
        .unwrap();
    assert!(out.stderr.is_empty(), "{}", String::from_utf8_lossy(&out.stderr));
}

/// The value printed after `label ` on `line`.
fn figure(line: &str, label: &str) -> f64 {
    let at = line
        .find(&format!("{label} "))
        .unwrap_or_else(|| panic!("{label} in {line}"))
        + label.len()
        + 1;
    let text: String = line[at..]
        .chars()
        .take_while(|c| !matches!(c, ' ' | ';' | ','))
        .collect();
    text.parse().unwrap_or_else(|_| panic!("{label} = {text}"))
}

/// The printed energy balance adds up: stored + actuation = remaining + strain gained +
/// kinetic + damping + contact + residual, to the rounding of the printed figures, on a run
/// with a neutral-angle ramp (actuation work) and contact.
#[test]
fn the_energy_line_adds_up() {
    let scene = tmp("balance.toml");
    std::fs::write(
        &scene,
        "[pattern]\nkind = \"resch\"\nloops = 2\nside = 0.03\n[creases]\nneutral_angle_deg = 60.0\n\
         [solver]\ndt = 1e-3\nmass_scaling = 4e4\nt_end = 2.0\nthreads = 1\n[contact]\nmode = \"on\"\n\
         [[crease_group]]\nselect = { ring = 0 }\nneutral_angle_deg = 120.0\nramp_from_deg = 60.0\nramp = [0.2, 1.0]\n",
    )
    .unwrap();
    let out = bin().args(["run", "--quiet"]).arg(&scene).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let line = stdout.lines().find(|l| l.starts_with("energy [J]: ")).unwrap();
    let terms = [
        "stored",
        "actuation",
        "remaining",
        "strain gained",
        "kinetic",
        "damping",
        "contact",
        "residual",
    ];
    let v: Vec<f64> = terms.iter().map(|t| figure(line, t)).collect();
    // Six significant digits: each figure is within half a unit of its sixth digit.
    let rounding: f64 = v
        .iter()
        .map(|x| 0.5e-5 * 10f64.powf(x.abs().log10().floor()))
        .filter(|r| r.is_finite())
        .sum();
    let lhs = v[0] + v[1];
    let rhs: f64 = v[2..].iter().sum();
    assert!(
        (lhs - rhs).abs() <= rounding,
        "{line}: {lhs:e} vs {rhs:e} (rounding {rounding:e})"
    );
    assert!(v[1] > 0.0 && v[6] > 0.0, "the ramp and contact did work: {line}");
    assert!(figure(line, "balance error") < 1e-3, "{line}");
}

/// Locks that hold everything for the whole run fail with the field to change; released, the
/// same scene runs, and its warning lists no empty set of tucks.
#[test]
fn locks_holding_everything_fail_with_the_field() {
    let scene = tmp("all-locked.toml");
    let text =
        "[pattern]\nkind = \"resch\"\nloops = 2\nside = 0.03\n[solver]\ndt = 1e-3\nmass_scaling = 4e4\nt_end = 1.0\n\
                [[crease_group]]\nselect = { all = true }\nlock = true\n";
    std::fs::write(&scene, text).unwrap();
    let out = bin().args(["run", "--quiet"]).arg(&scene).output().unwrap();
    assert!(!out.status.success());
    let line = stderr_line(&out);
    assert!(
        line.contains("crease_group[0].lock") && line.contains("release_at") && line.contains("cannot unfold"),
        "{line}"
    );
    assert!(out.stdout.is_empty());
    std::fs::write(&scene, format!("{text}release_at = 0.2\n")).unwrap();
    let out = bin().args(["run", "--quiet"]).arg(&scene).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let warning = stderr_line(&out);
    assert!(
        warning.contains("until they are released") && !warning.contains("[]"),
        "{warning}"
    );
}

/// Counts take the noun in their number.
#[test]
fn counts_of_one_are_singular() {
    let out = bin()
        .arg("check")
        .arg(examples().join("resch-1-paper.toml"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("scene ok: resch, 1 loop\n"), "{stdout}");
    assert!(stdout.contains(", 1 tuck\n"), "{stdout}");
    let svg = tmp("resch1.svg");
    let out = bin()
        .args(["pattern", "resch", "--loops", "1", "--svg"])
        .arg(&svg)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(stdout.trim(), format!("wrote {} (1 tuck, 12 creases)", svg.display()));
    let scene = tmp("one-thread.toml");
    std::fs::write(&scene, short_simple_fold("")).unwrap();
    let out = bin()
        .args(["run", "--quiet", "--threads", "1"])
        .arg(&scene)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let first = stdout.lines().next().unwrap();
    assert!(
        first.starts_with("stopped: t_end after 2000 steps") && first.ends_with(" s wall, 1 thread"),
        "{first}"
    );
    assert!(
        stdout.contains(" 0 events, 0 passes, 0 steps in impact zones"),
        "{stdout}"
    );
}

/// The `wrote …` lines of a run that succeeded (the test fails with its stderr otherwise).
fn wrote_lines(out: &Output) -> Vec<String> {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout);
    stdout
        .lines()
        .filter(|l| l.starts_with("wrote "))
        .map(str::to_string)
        .collect()
}

/// A folder `name` with `scenes/s.toml` (a short simple fold whose `[output] mcap` is `s.mcap`,
/// next to it; no old log there) and an empty `work/`: (scenes, work, scene file).
fn scene_logging_next_to_itself(name: &str) -> (PathBuf, PathBuf, PathBuf) {
    let root = tmp(name);
    let (scenes, work) = (root.join("scenes"), root.join("work"));
    std::fs::create_dir_all(&scenes).unwrap();
    std::fs::create_dir_all(&work).unwrap();
    let scene = scenes.join("s.toml");
    std::fs::write(&scene, short_simple_fold("[output]\nmcap = \"s.mcap\"\n")).unwrap();
    let _ = std::fs::remove_file(scenes.join("s.mcap"));
    (scenes, work, scene)
}

/// Every file a run writes is named on stdout, one line each; a relative `[output] mcap` is
/// written next to the scene file, flag paths relative to the working directory.
#[test]
fn a_run_names_every_file_it_wrote() {
    let (scenes, work, scene) = scene_logging_next_to_itself("wrote");
    let out = bin()
        .current_dir(&work)
        .args([
            "run",
            "--quiet",
            "--summary",
            "s.json",
            "--state",
            "st.json",
            "--fold",
            "s.fold",
            "--obj",
            "s.obj",
            "--vtk",
            "s.vtk",
        ])
        .arg(&scene)
        .output()
        .unwrap();
    let wrote = wrote_lines(&out);
    let mcap = scenes.join("s.mcap");
    assert_eq!(
        wrote,
        [
            "wrote s.json".to_string(),
            "wrote st.json".into(),
            "wrote s.fold".into(),
            "wrote s.obj".into(),
            "wrote s.vtk".into(),
            format!("wrote {}", mcap.display()),
        ]
    );
    for name in ["s.json", "st.json", "s.fold", "s.obj", "s.vtk"] {
        assert!(work.join(name).is_file(), "{name}");
    }
    assert!(std::fs::read(&mcap).unwrap().starts_with(b"\x89MCAP"));
    assert!(!work.join("s.mcap").exists());
}

/// `--mcap` logs the run where it says (relative to the working directory), instead of the
/// scene's `[output] mcap`.
#[test]
fn the_mcap_flag_replaces_the_scenes_log() {
    let (scenes, work, scene) = scene_logging_next_to_itself("mcap-flag");
    let out = bin()
        .current_dir(&work)
        .args(["run", "--quiet", "--mcap", "run.mcap"])
        .arg(&scene)
        .output()
        .unwrap();
    let wrote = wrote_lines(&out);
    assert_eq!(wrote, ["wrote run.mcap".to_string()]);
    assert!(std::fs::read(work.join("run.mcap")).unwrap().starts_with(b"\x89MCAP"));
    assert!(!scenes.join("s.mcap").exists());
}

/// The study refuses an output folder it cannot make before its first run.
#[test]
fn tradeoff_refuses_an_unusable_folder_at_once() {
    let file = tmp("not-a-folder");
    std::fs::write(&file, "").unwrap();
    let started = std::time::Instant::now();
    let out = bin()
        .args(["tradeoff", "--quiet", "--loops", "3", "--out"])
        .arg(file.join("sub"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(stderr_line(&out).contains("not-a-folder/sub"));
    assert!(started.elapsed().as_secs_f64() < 1.0);
    let out = bin().args(["tradeoff", "--help"]).output().unwrap();
    let help = String::from_utf8_lossy(&out.stdout);
    assert!(help.contains("out/tradeoff-N"), "{help}");
}

/// A flag's value of the wrong kind is refused in the user's terms too.
#[test]
fn flag_values_of_the_wrong_kind_say_what_is_expected() {
    for (args, expected) in [
        (
            &["pattern", "resch", "--loops", "2.5", "--svg", "x.svg"][..],
            "invalid value '2.5' for '--loops <LOOPS>': expected a whole number >= 0",
        ),
        (
            &["pattern", "resch", "--loops", "-1", "--svg", "x.svg"][..],
            "invalid value '-1' for '--loops <LOOPS>': expected a whole number >= 0",
        ),
        (
            &["pattern", "resch", "--loops", "2", "--side", "wide"][..],
            "invalid value 'wide' for '--side <SIDE>': expected a number",
        ),
        (
            &["run", "--threads", "two", "x.toml"][..],
            "invalid value 'two' for '--threads <THREADS>': expected a whole number >= 0",
        ),
    ] {
        let out = bin().args(args).output().unwrap();
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.starts_with(&format!("error: {expected}\n")), "{err}");
    }
}

/// Without `--out` the study writes into the first free `out/tradeoff-N` (never over an
/// earlier result), and its table starts with the line that says how it was made. One loop
/// runs the 20 cases in about a second.
#[test]
fn tradeoff_writes_a_fresh_folder_with_its_provenance() {
    let work = tmp("tradeoff-work");
    let _ = std::fs::remove_dir_all(work.join("out"));
    std::fs::create_dir_all(&work).unwrap();
    for n in [1, 2] {
        let out = bin()
            .current_dir(&work)
            .args(["tradeoff", "--quiet", "--loops", "1"])
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let dir = format!("out/tradeoff-{n}");
        assert_eq!(
            String::from_utf8_lossy(&out.stdout),
            format!(
                "wrote {dir}/tradeoff.md (the table of 20 runs)\nwrote {dir}/tradeoff.csv\nwrote {dir}/tradeoff.svg\n"
            )
        );
        let md = std::fs::read_to_string(work.join(&dir).join("tradeoff.md")).unwrap();
        let first = md.lines().next().unwrap();
        let prefix = format!("Regenerate with `origami-fpm tradeoff --loops 1 --out {dir}`; written 20");
        assert!(first.starts_with(&prefix), "{first}");
        // The date, then the commit (none outside a checkout) and the machine.
        let rest = &first[prefix.len() - 2..];
        assert_eq!(&rest[4..5], "-", "{first}");
        assert!(
            rest.contains(", commit ")
                && rest.contains(", on ")
                && (rest.ends_with(" cores).") || rest.ends_with(" core).")),
            "{first}"
        );
        assert_eq!(md.lines().filter(|l| l.starts_with("| 1 |")).count(), 20);
    }
}

/// A 3-loop design file in the paper's regime (its scene inline), a dome of radius 0.2 m.
fn dome_design(extra: &str) -> String {
    let scene = std::fs::read_to_string(examples().join("resch-3-paper.toml"))
        .unwrap()
        .replace("t_end = 60.0", "t_end = 600.0");
    format!("{scene}\n[target]\nkind = \"sphere\"\nradius = 0.2\n[design]\nmax_iterations = 8\n{extra}")
}

#[test]
fn design_writes_a_scene_that_run_reproduces() {
    let file = tmp("dome.design.toml");
    std::fs::write(&file, dome_design("")).unwrap();
    let (scene, report) = (tmp("dome-designed.toml"), tmp("dome-report.json"));
    let out = bin()
        .args(["design", file.to_str().unwrap(), "--quiet", "--out"])
        .arg(&scene)
        .arg("--report")
        .arg(&report)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    for key in [
        "fit",
        "verification",
        "curvature",
        "neutral_angles_deg",
        "iterations",
        "wall_time_s",
        "reachable",
    ] {
        assert!(r.get(key).is_some(), "report key {key}");
    }
    let verified = r["verification"]["rms_relative"].as_f64().unwrap();
    let start = r["start"]["rms_relative"].as_f64().unwrap();
    assert!(
        verified < start,
        "the design improves on the uniform start: {verified} vs {start}"
    );
    assert_eq!(r["neutral_angles_deg"].as_array().unwrap().len(), 19);

    // The written scene, run on its own, ends where the verification ended: same fit.
    let state = tmp("dome-final.json");
    let run = bin()
        .args([
            "run",
            scene.to_str().unwrap(),
            "--quiet",
            "--state",
            state.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&state).unwrap()).unwrap();
    let x: Vec<nalgebra::Vector3<f64>> = (s["positions"].as_array().unwrap().iter())
        .map(|p| nalgebra::Vector3::new(p[0].as_f64().unwrap(), p[1].as_f64().unwrap(), p[2].as_f64().unwrap()))
        .collect();
    let model = origami_fpm::compile(&origami_fpm::Scene::load(&scene).unwrap()).unwrap();
    let target = origami_fpm::design::target::TargetSpec::Sphere { radius: 0.2 }
        .load(Path::new("."))
        .unwrap();
    let mut objective = origami_fpm::design::objective::Objective::new(&model, target);
    let rerun = objective.fit(&x, true).rms_relative;
    assert!(
        (rerun - verified).abs() <= 1e-9 * verified,
        "re-run RMS {rerun} against the report's verified {verified}"
    );
}

#[test]
fn a_bad_design_file_names_the_key() {
    let cases = [
        ("bounds_deg = [170.0, 30.0]", "design field `design.bounds_deg`"),
        ("start_deg = 175.0", "design field `design.start_deg`"),
        ("variables = \"diagonal\"", "unknown variant `diagonal`"),
        ("iterations = 3", "unknown field `iterations`"),
    ];
    for (i, (extra, expected)) in cases.iter().enumerate() {
        let file = tmp(&format!("bad{i}.design.toml"));
        std::fs::write(&file, dome_design(extra)).unwrap();
        let out = bin()
            .args(["design", file.to_str().unwrap(), "--out"])
            .arg(tmp("never.toml"))
            .output()
            .unwrap();
        assert!(!out.status.success());
        let line = stderr_line(&out);
        assert!(line.contains(expected), "{extra}: {line}");
    }
    // A target value: the key is named too.
    let file = tmp("bad-target.design.toml");
    std::fs::write(&file, dome_design("").replace("radius = 0.2", "radius = 0.0")).unwrap();
    let out = bin()
        .args(["design", file.to_str().unwrap(), "--out"])
        .arg(tmp("never.toml"))
        .output()
        .unwrap();
    assert!(stderr_line(&out).contains("design field `target.radius` = 0"));
}
