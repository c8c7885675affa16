//! The `kane orbit` / `kane family` commands: output shape, conventions and error exits.

use std::process::Command;

fn kane(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_kane"))
        .args(args)
        .output()
        .expect("the kane binary runs")
}

#[test]
fn halo_json_has_the_required_fields() {
    let out = kane(&[
        "orbit", "halo", "--point", "L1", "--branch", "northern", "--az-km", "5000", "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let s: Vec<f64> = v["state0"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(s.len(), 6);
    assert!(s[2] > 0.0 && s[1] == 0.0 && s[3] == 0.0 && s[5] == 0.0);
    for key in [
        "period",
        "period_days",
        "jacobi",
        "stability_index",
        "max_z_km",
        "closure_error",
    ] {
        assert!(v[key].is_f64(), "missing {key}");
    }
    assert!((v["max_z_km"].as_f64().unwrap() - 5000.0).abs() < 1e-5);
    assert!(v["closure_error"].as_f64().unwrap() < 1e-10);
}

#[test]
fn bad_arguments_exit_non_zero_with_a_message() {
    for args in [
        &["orbit", "halo", "--point", "L7", "--az-km", "5000"][..],
        &["orbit", "lyapunov", "--point", "L4", "--ay-km", "1000"][..],
        &["orbit", "halo", "--point", "L1", "--az-km", "200000"][..],
        &["orbit", "sail", "--ac", "-1"][..],
        &["family", "halo", "--point", "L1", "--az-km", "5000..100"][..],
    ] {
        let out = kane(args);
        assert!(!out.status.success(), "{args:?} succeeded");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !err.is_empty() && !err.contains("panicked"),
            "{args:?}: {err}"
        );
    }
}

#[test]
fn family_writes_csv_and_png() {
    let dir = super::common::Scratch::new("family");
    let (csv, png) = (dir.join("f.csv"), dir.join("f.png"));
    let out = kane(&[
        "family",
        "lyapunov",
        "--point",
        "L1",
        "--ay-km",
        "1000..5000",
        "--members",
        "3",
        "--csv",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 4);
    // Every member's Jacobi constant holds along its period (natural orbits): 1e-12 is a
    // thousand times the drift measured (DOP853 at the corrector's tolerance).
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "jacobi_drift").unwrap();
    for row in text.lines().skip(1) {
        let drift: f64 = row.split(',').nth(col).unwrap().parse().unwrap();
        assert!(drift < 1e-12, "{row}");
    }
    assert!(std::fs::metadata(&png).unwrap().len() > 1000);
}
