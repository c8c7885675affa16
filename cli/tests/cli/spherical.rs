//! Spherical joints in scenario files: the `gimballed_payload` spacecraft flown from its
//! scenario, and every bad `initial.joints` key of a spherical joint named.

use super::common::{run, scenario_json, scratch, write_scenario};
use serde_json::json;

#[test]
fn a_gimballed_payload_flies_from_its_scenario_file() {
    let dir = scratch("gimballed");
    let path = write_scenario(&dir, "s", &scenario_json("gimballed_payload_az5000"));
    let out = dir.join("out");
    let o = run(&["run", &path, "--out", out.to_str().unwrap(), "--no-plots"]);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let text = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    // P_euler_321_deg [20, 10, 0]: the payload turned 20 deg about the joint frame's 3-axis,
    // then 10 deg about the new 2-axis, so the scalar part is cos(10 deg) cos(5 deg).
    let f4 = 10f64.to_radians().cos() * 5f64.to_radians().cos();
    assert!(
        (rows[0][col("f4")] - f4).abs() < 1e-12,
        "{}",
        rows[0][col("f4")]
    );
    for (speed, want) in [
        ("x1_rad_s", 0.001),
        ("x2_rad_s", -0.002),
        ("x3_rad_s", 0.01),
    ] {
        assert!((rows[0][col(speed)] - want).abs() < 1e-15, "{speed}");
    }
    // The joint's Euler parameters stay unit (the constraint is not enforced: integration
    // error only) while the payload turns on.
    let norm_error = rows
        .iter()
        .map(|r| {
            let n2: f64 = ["f1", "f2", "f3", "f4"]
                .iter()
                .map(|f| r[col(f)].powi(2))
                .sum();
            (n2.sqrt() - 1.0).abs()
        })
        .fold(0.0, f64::max);
    assert!(norm_error < 1e-10, "{norm_error:e}");
    let last = rows.last().unwrap();
    assert!(
        (last[col("f4")] - f4).abs() > 0.1,
        "the payload did not turn"
    );
    // Gravity and gravity gradient only: the coupled Jacobi integral holds.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let drift = summary["max_coupled_jacobi_relative_drift"]
        .as_f64()
        .unwrap();
    // The monitor takes the payload's Euler parameters with the bus's.
    let monitor = summary["max_euler_norm_error"].as_f64().unwrap();
    eprintln!(
        "gimballed payload: |e_P| - 1 <= {norm_error:e} (table), {monitor:e} (monitor); Jacobi \
         drift {drift:e}"
    );
    assert!(drift < 1e-10, "{drift:e}");
    assert!(monitor > 0.0 && monitor < 1e-10, "{monitor:e}");
}

#[test]
fn bad_spherical_joint_keys_are_errors_naming_the_key() {
    let dir = scratch("bad-spherical");
    let base = scenario_json("gimballed_payload_az5000");
    let cases = [
        (
            json!({"P_euler_parameters": [0, 0, 0, 2]}),
            "initial.joints.P_euler_parameters",
            "not unit",
        ),
        (
            json!({"P_euler_parameters": [0, 0, 1]}),
            "initial.joints.P_euler_parameters",
            "must have 4 numbers, found 3",
        ),
        (
            json!({"P_euler_parameters": [0, 0, 0, 1], "P_euler_321_deg": [1, 2, 3]}),
            "initial.joints",
            "give only one of initial.joints.P_euler_parameters",
        ),
        (
            json!({"P_rad_s": 0.1}),
            "initial.joints.P_rad_s",
            "must be a list of numbers, not a number",
        ),
        (
            json!({"P_rad_s": [0.1, 0.0]}),
            "initial.joints.P_rad_s",
            "must have 3 numbers, found 2",
        ),
        (
            json!({"Q_rad_s": [0, 0, 0]}),
            "initial.joints.Q_rad_s",
            "expected: P_euler_parameters, P_euler_321_deg, P_euler_323_deg, P_rad_s",
        ),
    ];
    for (k, (joints, key, expected)) in cases.iter().enumerate() {
        let mut v = base.clone();
        v["initial"]["joints"] = joints.clone();
        let path = write_scenario(&dir, &format!("bad{k}"), &v);
        let out = dir.join(format!("out{k}"));
        let o = run(&["run", &path, "--out", out.to_str().unwrap()]);
        assert_eq!(o.code, Some(1), "case {k}: {}", o.stderr);
        let e = o.error_line();
        assert!(e.contains(key), "case {k}: expected `{key}` in {e}");
        assert!(
            e.contains(expected),
            "case {k}: expected `{expected}` in {e}"
        );
    }
    // A revolute joint's key takes a number.
    let mut v = scenario_json("wheels_slew_az5000");
    v["initial"]["joints"] = json!({"a1_deg": [1, 2]});
    let path = write_scenario(&dir, "list", &v);
    let o = run(&["run", &path, "--out", dir.join("list").to_str().unwrap()]);
    let e = o.error_line();
    assert!(
        e.contains("initial.joints.a1_deg") && e.contains("must be a number, not a list"),
        "{e}"
    );
}
