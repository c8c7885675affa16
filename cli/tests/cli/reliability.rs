//! One regression test per class of defect (README, section 'Reliability'): I/O
//! failures, output directories, partial results, physics guards, messages.

use std::fs::File;
use std::process::Stdio;
use std::time::{Duration, Instant};

use super::common::*;

const HALO: &[&str] = &[
    "orbit", "halo", "--point", "L1", "--az-km", "5000", "--json",
];

const RIGID: &str = r#"{"model": "rigid_body", "params": {"m": 100, "i1": 7.083, "i2": 11.333, "i3": 12.417},
  "t": 0, "reference": [0.8369, 0, 0, 0, 0, 0], "q": [0, 0, 0, 1, 0, 0, 0], "u": [0, 0, 0.001, 0, 0, 0]}"#;

fn derivative(request: &str) -> Outcome {
    run_with(&["derivative"], request, Duration::from_secs(60))
}

// ---- I/O: a closed pipe is a quiet exit 0, a full device one error line with exit 1 ----

fn closed_pipe(args: &[&str]) -> Outcome {
    let mut child = kane()
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The reader goes away before kane writes anything (it computes first).
    drop(child.stdout.take());
    wait(child, Duration::from_secs(120))
}

#[test]
fn a_closed_pipe_ends_quietly() {
    for args in [
        HALO.to_vec(),
        vec![
            "family",
            "halo",
            "--point",
            "L1",
            "--az-km",
            "500..700",
            "--members",
            "3",
        ],
    ] {
        let o = closed_pipe(&args);
        assert_eq!(o.code, Some(0), "{args:?}: {o:?}");
        assert_eq!(o.stderr, "", "{args:?}");
    }
}

fn to_full_device(args: &[&str], stdin: &str) -> Outcome {
    let mut child = kane()
        .args(args)
        .stdin(Stdio::piped())
        .stdout(File::create("/dev/full").unwrap())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    use std::io::Write;
    let _ = child.stdin.take().unwrap().write_all(stdin.as_bytes());
    wait(child, Duration::from_secs(120))
}

#[test]
fn a_full_device_is_one_error_line() {
    for (args, stdin) in [(HALO.to_vec(), ""), (vec!["derivative"], RIGID)] {
        let o = to_full_device(&args, stdin);
        assert_eq!(o.code, Some(1), "{args:?}: {o:?}");
        assert!(o.error_line().contains("standard output"), "{o:?}");
    }
}

#[test]
fn run_to_a_full_device_keeps_its_results() {
    let dir = scratch("full-run");
    let scenario = write_scenario(&dir, "s", &short_scenario());
    let out = dir.join("out");
    let o = to_full_device(
        &[
            "run",
            &scenario,
            "--out",
            out.to_str().unwrap(),
            "--no-plots",
        ],
        "",
    );
    assert_eq!(o.code, Some(1), "{o:?}");
    o.error_line();
    assert_eq!(summary(&out)["stop"], "finished");
}

// ---- Outputs: checked first, replaced whole, never mixed ----

#[test]
fn an_unwritable_output_is_reported_before_computing() {
    let dir = scratch("unwritable");
    let blocker = dir.join("file");
    std::fs::write(&blocker, "not a directory").unwrap();
    let mut v = short_scenario();
    v["duration"] = serde_json::json!({"revolutions": 5});
    let scenario = write_scenario(&dir, "s", &v);
    let inside = blocker.join("out");
    let started = Instant::now();
    for args in [
        vec!["run", &scenario, "--out", inside.to_str().unwrap()],
        vec!["paper", "--out", inside.to_str().unwrap()],
        vec![
            "family",
            "halo",
            "--point",
            "L1",
            "--az-km",
            "500..70000",
            "--csv",
            inside.to_str().unwrap(),
        ],
    ] {
        let o = run(&args);
        assert_eq!(o.code, Some(1), "{args:?}: {o:?}");
        o.error_line();
    }
    assert!(
        started.elapsed() < Duration::from_secs(20),
        "checked only after computing"
    );
}

#[test]
fn a_second_run_is_refused_or_replaces_the_first_whole() {
    let dir = scratch("second");
    let scenario = write_scenario(&dir, "s", &short_scenario());
    let out = dir.join("out");
    let o = run(&["run", &scenario, "--out", out.to_str().unwrap()]);
    assert_eq!(o.code, Some(0), "{o:?}");
    assert!(out.join("orbit.png").exists());
    let o = run(&[
        "run",
        &scenario,
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ]);
    assert_eq!(o.code, Some(1));
    assert!(o.error_line().contains("--force"), "{o:?}");
    let o = run(&[
        "run",
        &scenario,
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
        "--force",
    ]);
    assert_eq!(o.code, Some(0), "{o:?}");
    // The first run's plots are gone with it: one run, not a mix.
    assert!(!out.join("orbit.png").exists());
    assert_complete_table(&out);
    // No staging directory is left beside it.
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn a_failing_paper_run_leaves_the_previous_results() {
    let dir = scratch("paper");
    let scenarios = dir.join("scenarios");
    std::fs::create_dir_all(&scenarios).unwrap();
    let shipped = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
    for entry in std::fs::read_dir(shipped).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_stem().unwrap().to_str().unwrap().to_string();
        let mut v = scenario_json(&name);
        v["duration"] = serde_json::json!({"revolutions": 0.001});
        write_scenario(&scenarios, &name, &v);
    }
    let mut bad = scenario_json("v1_rigid_az5000_unperturbed");
    bad["duration"] = serde_json::json!({"revolutions": 0.001});
    bad["model"]["params"]["m"] = serde_json::json!(-1);
    let bad_path = write_scenario(&scenarios, "v1_rigid_az5000_unperturbed", &bad);
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("previous.txt"), "previous run").unwrap();
    // --force replaces earlier kane results only, never a directory of other files.
    let o = run(&["paper", "--out", out.to_str().unwrap(), "--force"]);
    assert!(o.error_line().contains("did not write"), "{o:?}");
    std::fs::write(out.join(".kane-output"), "").unwrap();
    let o = run(&[
        "paper",
        "--out",
        out.to_str().unwrap(),
        "--scenarios",
        scenarios.to_str().unwrap(),
        "--force",
    ]);
    assert_eq!(o.code, Some(1), "{o:?}");
    assert!(o.error_line().contains(&bad_path), "{o:?}");
    let entries: Vec<_> = std::fs::read_dir(&out).unwrap().collect();
    assert_eq!(entries.len(), 2, "the previous results are untouched");
}

#[test]
fn family_outputs_are_checked_first() {
    let dir = scratch("family-out");
    let png = dir.join("f.png");
    let o = run(&[
        "family",
        "halo",
        "--point",
        "L1",
        "--az-km",
        "500..700",
        "--members",
        "2",
        "--csv",
        png.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(o.error_line().contains("same file"), "{o:?}");
    let txt = dir.join("f.txt");
    let o = run(&[
        "family",
        "halo",
        "--point",
        "L1",
        "--az-km",
        "500..700",
        "--members",
        "2",
        "--plot",
        txt.to_str().unwrap(),
    ]);
    let line = o.error_line();
    assert!(
        line.contains(".png") && !line.contains("Unsupported"),
        "{line}"
    );
    let csv = dir.join("f.csv");
    let o = run(&[
        "family",
        "halo",
        "--point",
        "L1",
        "--az-km",
        "500..700",
        "--members",
        "2",
        "--csv",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert_eq!(o.code, Some(0), "{o:?}");
    assert_eq!(std::fs::read_to_string(&csv).unwrap().lines().count(), 3);
    assert!(png.exists());
}

// ---- Partial results: an early stop writes what was computed, marked ----

#[test]
fn the_step_budget_writes_a_partial_result() {
    let dir = scratch("budget");
    let mut v = short_scenario();
    v["tolerances"] = serde_json::json!({"max_steps": 5});
    let scenario = write_scenario(&dir, "s", &v);
    let out = dir.join("out");
    let o = run(&[
        "run",
        &scenario,
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ]);
    assert_eq!(o.code, Some(3), "{o:?}");
    assert!(o.error_line().contains("step budget"), "{o:?}");
    let s = summary(&out);
    assert_eq!(s["partial"], true);
    assert!(s["stop"].as_str().unwrap().contains("max_steps"), "{s}");
    assert_complete_table(&out);
}

#[test]
fn a_run_that_crawls_stops_and_says_what_to_check() {
    // The rotor at 1e4 rad/s (a speed meant in rpm, say) needs steps of well under a
    // millisecond: a revolution would take some 1e10 of them, which the guard sees after its
    // first window of steps.
    let dir = scratch("crawl");
    let mut v = short_scenario();
    v["initial"]["joints"]["u4_rad_s"] = serde_json::json!(1e4);
    v["duration"] = serde_json::json!({"revolutions": 1});
    v["tolerances"] = serde_json::json!({"max_steps": 50000});
    let scenario = write_scenario(&dir, "s", &v);
    let out = dir.join("out");
    let o = run(&[
        "run",
        &scenario,
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ]);
    assert_eq!(o.code, Some(3), "{o:?}");
    let line = o.error_line();
    assert!(
        line.contains("the run crawls") && line.contains("wrong unit"),
        "{o:?}"
    );
    // The file holds the stop alone; the advice is for the person at the terminal.
    let s = summary(&out);
    assert_eq!(s["partial"], true);
    let stop = s["stop"].as_str().unwrap();
    assert!(
        stop.contains("the run crawls") && !stop.contains("wrong unit"),
        "{stop}"
    );
    assert_complete_table(&out);
}

// ---- Physics guards ----

#[test]
fn a_collision_with_the_moon_stops_the_run() {
    let dir = scratch("collision");
    let mut v = short_scenario();
    // At rest in the rotating frame between L1 and the Moon: it falls into the Moon in hours.
    v["reference"] = serde_json::json!({"kind": "state", "state": [0.95, 0, 0, 0, 0, 0]});
    v["duration"] = serde_json::json!({"days": 10});
    v["output"] = serde_json::json!({});
    let scenario = write_scenario(&dir, "s", &v);
    let out = dir.join("out");
    let started = Instant::now();
    let o = run(&[
        "run",
        &scenario,
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ]);
    assert!(started.elapsed() < Duration::from_secs(30));
    assert_eq!(o.code, Some(3), "{o:?}");
    let s = summary(&out);
    assert_eq!(s["partial"], true);
    assert!(s["stop"].as_str().unwrap().contains("the Moon"), "{s}");
    assert_complete_table(&out);
}

#[test]
fn thresholds_exceeded_at_the_start_act_at_the_start() {
    let dir = scratch("start");
    let mut v = short_scenario();
    v["initial"]["delta_km"] = serde_json::json!([5, 0, 0]);
    v["stop"] = serde_json::json!({"max_delta_km": 1});
    let out = dir.join("stop");
    let o = run(&[
        "run",
        &write_scenario(&dir, "a", &v),
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ]);
    assert_eq!(o.code, Some(0), "{o:?}");
    let s = summary(&out);
    assert_eq!(s["partial"], true);
    assert_eq!(s["final_time_s"], 0.0);
    v["stop"] = serde_json::json!({"rectify_above_km": 1});
    let out = dir.join("rectify");
    let o = run(&[
        "run",
        &write_scenario(&dir, "b", &v),
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ]);
    assert_eq!(o.code, Some(0), "{o:?}");
    assert_eq!(summary(&out)["rectifications_s"][0], 0.0);
}

#[test]
fn absurd_scenario_values_are_rejected_with_their_key() {
    let dir = scratch("absurd");
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let cases: Vec<(&str, Edit)> = vec![
        (
            "stop.rectify_above_km",
            Box::new(|v| v["stop"] = serde_json::json!({"rectify_above_km": 1e-300})),
        ),
        (
            "duration.revolutions",
            Box::new(|v| v["duration"] = serde_json::json!({"revolutions": 1e9})),
        ),
        (
            "duration.days",
            Box::new(|v| v["duration"] = serde_json::json!({"days": 1e300})),
        ),
        (
            "environment.sail.ac",
            Box::new(|v| v["environment"]["sail"] = serde_json::json!({"ac": -0.01})),
        ),
        (
            "reference.az_km",
            Box::new(|v| v["reference"]["az_km"] = serde_json::json!(1e300)),
        ),
        (
            "tolerances.rtol",
            Box::new(|v| v["tolerances"] = serde_json::json!({"rtol": 1e-300})),
        ),
    ];
    for (key, edit) in cases {
        let mut v = short_scenario();
        edit(&mut v);
        let out = dir.join("out");
        let o = run(&[
            "run",
            &write_scenario(&dir, "s", &v),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.code, Some(1), "{key}: {o:?}");
        let line = o.error_line();
        assert!(line.contains(key), "{key}: {line}");
        assert!(line.len() < 300, "{line}");
        assert!(
            !out.exists(),
            "{key}: nothing is written for a rejected scenario"
        );
    }
}

#[test]
fn family_sizes_are_bounded() {
    let o = run(&[
        "family",
        "halo",
        "--point",
        "L1",
        "--az-km",
        "500..700",
        "--members",
        "100000",
    ]);
    assert!(o.error_line().contains("--members"), "{o:?}");
    let o = run(&[
        "family",
        "halo",
        "--point",
        "L1",
        "--az-km",
        "500..700",
        "--members",
        "1",
    ]);
    assert!(o.error_line().contains("--members 1"), "{o:?}");
    let o = run(&[
        "family",
        "halo",
        "--point",
        "L1",
        "--az-km",
        "600..600",
        "--members",
        "1",
    ]);
    assert_eq!(o.code, Some(0), "{o:?}");
}

#[test]
fn the_sail_family_is_checked_to_stay_about_its_point() {
    let o = run(&["orbit", "sail", "--point", "L2", "--ac", "1"]);
    assert_eq!(o.code, Some(1), "{o:?}");
    let line = o.error_line();
    assert!(
        line.contains("another family") || line.contains("from L2"),
        "{line}"
    );
}

#[test]
fn a_negative_sail_is_rejected_in_requests() {
    let request = RIGID.replace(
        r#""u": [0, 0, 0.001, 0, 0, 0]}"#,
        r#""u": [0, 0, 0.001, 0, 0, 0], "environment": {"sail": {"ac": -0.01}}}"#,
    );
    assert!(derivative(&request)
        .error_line()
        .contains("environment.sail.ac"));
}

// ---- Messages ----

#[test]
fn messages_name_the_cause() {
    // The real range of the halo family, not its first member twice.
    let o = run(&["orbit", "halo", "--point", "L1", "--az-km", "5"]);
    let line = o.error_line().to_string();
    assert!(line.contains("38.44") && line.contains("below"), "{line}");
    // No 300-digit numbers.
    let o = run(&["orbit", "halo", "--point", "L1", "--az-km", "1e300"]);
    assert!(o.error_line().len() < 200, "{o:?}");
    // Halos exist about L1, L2, L3.
    let o = run(&["orbit", "halo", "--point", "L4", "--az-km", "5000"]);
    let line = o.error_line().to_string();
    assert!(
        line.contains("halo") && !line.contains("Lyapunov"),
        "{line}"
    );
    // A negative size is a value, not an unknown flag.
    let o = run(&["orbit", "halo", "--point", "L1", "--az-km", "-5000"]);
    assert_eq!(o.code, Some(1), "{o:?}");
    assert!(o.error_line().contains("positive"), "{o:?}");
    // A state at a primary's center.
    let at_moon = RIGID.replace(
        "[0.8369, 0, 0, 0, 0, 0]",
        "[0.987849414390376, 0, 0, 0, 0, 0]",
    );
    let line = derivative(&at_moon).error_line().to_string();
    assert!(line.contains("inside the Moon"), "{line}");
    // Zero inertias point at the parameters.
    let zero = RIGID.replace(
        r#""i1": 7.083, "i2": 11.333, "i3": 12.417"#,
        r#""i1": 0, "i2": 0, "i3": 0"#,
    );
    let line = derivative(&zero).error_line().to_string();
    assert!(line.contains("inertia") && line.contains("i1"), "{line}");
    // A negative moment is named as such, not as a broken triangle.
    let negative = RIGID.replace(r#""i3": 12.417"#, r#""i3": -0.3"#);
    let line = derivative(&negative).error_line().to_string();
    assert!(
        line.contains("negative") && !line.contains("triangle"),
        "{line}"
    );
    // Actuator inputs for a model that has none.
    let extra = RIGID.replace(r#""t": 0,"#, r#""t": 0, "actuators": [0.1],"#);
    let line = derivative(&extra).error_line().to_string();
    assert!(line.contains("has no actuator inputs"), "{line}");
    // A request cut short inside a map: no key `?` the parser never read.
    for cut in [
        r#"{"model": "rigid_body", "#,
        r#"{"model": "rigid_body", "params": {"m": 1,"#,
    ] {
        let line = derivative(cut).error_line().to_string();
        assert!(line.contains("EOF") && !line.contains('?'), "{line}");
    }
}

#[test]
fn a_byte_order_mark_is_accepted() {
    let o = derivative(&format!("\u{feff}{RIGID}"));
    assert_eq!(o.code, Some(0), "{o:?}");
    let dir = scratch("bom");
    let path = dir.join("s.json");
    std::fs::write(&path, format!("\u{feff}{}", short_scenario())).unwrap();
    let out = dir.join("out");
    let o = run(&[
        "run",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ]);
    assert_eq!(o.code, Some(0), "{o:?}");
}
