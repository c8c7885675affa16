//! SIGINT during a long `kane run`: the output directory holds a complete result marked
//! partial, with exit status 130.

#![cfg(unix)]

use std::process::Stdio;
use std::time::Duration;

use super::common::*;

/// Starts `kane run SCENARIO --out OUT --no-plots`, waits until its staging directory exists
/// (the interrupt handler is installed just after) and then `settle` more, sends SIGINT with
/// the shell's own `kill` (no kill binary needed), and returns the outcome, the time from the
/// signal to the end, and the staging directory.
fn interrupt_run(
    dir: &std::path::Path,
    scenario: &str,
    out: &std::path::Path,
    settle: Duration,
) -> (Outcome, Duration, std::path::PathBuf) {
    let child = kane()
        .args([
            "run",
            scenario,
            "--out",
            out.to_str().unwrap(),
            "--no-plots",
        ])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let staging = dir.join(format!(".out.partial-{}", child.id()));
    let started = std::time::Instant::now();
    while !staging.exists() && started.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(10));
    }
    std::thread::sleep(settle);
    let status = std::process::Command::new("sh")
        .args(["-c", &format!("kill -INT {}", child.id())])
        .status()
        .unwrap();
    assert!(status.success());
    let signalled = std::time::Instant::now();
    let o = wait(child, Duration::from_secs(60));
    (o, signalled.elapsed(), staging)
}

#[test]
fn sigint_leaves_a_complete_partial_result() {
    let dir = scratch("sigint");
    // Spinning rods about L4 for 100 years: minutes of work.
    let mut v = scenario_json("v2_rods_az5000_nutation5_spin10");
    v["reference"] = serde_json::json!({"kind": "state",
        "state": [0.5 - 0.012150585609624, 0.8660254037844386, 0, 0, 0, 0]});
    v["duration"] = serde_json::json!({"days": 36000});
    v["output"] = serde_json::json!({"interval_s": 86400});
    let scenario = write_scenario(&dir, "long", &v);
    let out = dir.join("out");
    // The integration starts just after the handler; give it a moment.
    let (o, _, _) = interrupt_run(&dir, &scenario, &out, Duration::from_millis(800));
    assert_eq!(o.code, Some(130), "{o:?}");
    assert!(o.error_line().contains("interrupted"), "{o:?}");
    let s = summary(&out);
    assert_eq!(s["partial"], true);
    assert!(
        s["stop"].as_str().unwrap().starts_with("interrupted"),
        "{s}"
    );
    let rows = assert_complete_table(&out);
    assert!(rows >= 1);
    assert!(s["final_time_s"].as_f64().unwrap() < 36000.0 * 86400.0);
}

#[test]
fn sigint_during_a_coupled_design_ends_it_promptly() {
    let dir = scratch("sigint-design");
    // The coupled design of the spinning sail: minutes of coupled runs in a test build.
    // The design starts after an uncorrected flight to 0.01 rev (0.2 rev in the scenario file,
    // which takes up to 4 s on an idle machine and more under load: it failed so under a load of
    // 9), about 0.2 s here; the design after it runs for minutes, so a signal after 2 s lands
    // inside it even with the flight ten times slower.
    let mut v = scenario_json("v6_control_coupled_0p2");
    v["control"]["start_revolutions"] = serde_json::json!(0.01);
    let scenario = write_scenario(&dir, "design", &v);
    let out = dir.join("out");
    let (o, after_signal, staging) = interrupt_run(&dir, &scenario, &out, Duration::from_secs(2));
    assert_eq!(o.code, Some(130), "{o:?}");
    assert!(
        o.error_line().contains("during the turn-and-hold design"),
        "{o:?}"
    );
    assert!(!out.exists(), "nothing written");
    // Every coupled run of the design checks the flag: the program ends within seconds, not
    // after the design's minutes.
    assert!(after_signal < Duration::from_secs(20), "{after_signal:?}");
    assert!(!staging.exists());
}
