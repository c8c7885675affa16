//! `kane run` end to end: a short scenario writes its table, summary and plots; a bad file is a
//! one-line error naming the key, with exit code 1.

use std::path::Path;

/// Exit code, stdout and stderr of `kane args` (within the shared time limit).
fn kane(args: &[&str]) -> (i32, String, String) {
    let out = super::common::run(args);
    (out.code.unwrap_or(-1), out.stdout, out.stderr)
}

fn short_scenario(dir: &Path, edit: impl Fn(&mut serde_json::Value)) -> String {
    let base = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../scenarios/v2_rods_az5000_nutation5_spin0p1.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(base).unwrap()).unwrap();
    v["duration"] = serde_json::json!({"revolutions": 0.01});
    v["output"] = serde_json::json!({"interval_revolutions": 0.001});
    edit(&mut v);
    let path = dir.join("scenario.json");
    std::fs::write(&path, v.to_string()).unwrap();
    path.to_string_lossy().into_owned()
}

#[test]
fn run_writes_table_summary_and_plots() {
    let dir = super::common::Scratch::new("cli-run");
    let scenario = short_scenario(&dir, |_| {});
    let out = dir.join("out");
    let (code, stdout, stderr) = kane(&["run", &scenario, "--out", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("finished"), "{stdout}");
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for col in [
        "t_s",
        "revolutions",
        "theta_deg",
        "zeta_deg",
        "beta_deg",
        "delta_km",
        "u4_rad_s",
        "u1_rad_s",
        "u5_m_s",
        "euler_norm_error",
        "coupled_jacobi_relative_drift",
    ] {
        assert!(
            header.split(',').any(|h| h == col),
            "column {col} in {header}"
        );
    }
    assert_eq!(
        csv.lines().count(),
        1 + 11,
        "samples at 0, 0.001, ..., 0.01 rev"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["stop"], "finished");
    assert!(summary["accepted_steps"].as_u64().unwrap() > 0);
    // joints.png for the rotor angle beta; no loads.png without user load sources.
    assert!(!out.join("loads.png").exists());
    for png in [
        "angles_321.png",
        "angles_323.png",
        "delta.png",
        "orbit.png",
        "joints.png",
    ] {
        assert!(
            std::fs::metadata(out.join(png)).unwrap().len() > 10_000,
            "{png}"
        );
    }
}

#[test]
fn bad_scenario_is_an_error_naming_the_key() {
    let dir = super::common::Scratch::new("cli-run-bad");
    let scenario = short_scenario(&dir, |v| {
        v["initial"]["joints"]["u4_rad_s"] = serde_json::json!("fast")
    });
    let (code, _, stderr) = kane(&["run", &scenario, "--out", dir.join("out").to_str().unwrap()]);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.starts_with("error: ") && stderr.contains("u4_rad_s"),
        "{stderr}"
    );
    let (code, _, stderr) = kane(&["run", "no-such-file.json", "--out", "x"]);
    assert_eq!(code, 1);
    assert!(stderr.contains("cannot read no-such-file.json"), "{stderr}");
}
