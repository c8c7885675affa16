//! `environment.loads`: registered user load sources in scenario files.

use super::common::{run, scenario_json, scratch, write_scenario};
use serde_json::json;

#[test]
fn a_reaction_wheel_slew_reaches_its_target_and_writes_the_wheel_momentum() {
    let dir = scratch("wheels");
    let path = write_scenario(&dir, "s", &scenario_json("wheels_slew_az5000"));
    let out = dir.join("out");
    let o = run(&["run", &path, "--out", out.to_str().unwrap()]);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let text = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for c in [
        "pointing_error_deg",
        "W1_momentum_Nms",
        "W3_motor_torque_Nm",
    ] {
        assert!(header.contains(&c), "{c} in {header:?}");
    }
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    let (first, last) = (&rows[0], rows.last().unwrap());
    assert!(first[col("pointing_error_deg")] > 30.0);
    assert!(
        last[col("pointing_error_deg")] < 0.01,
        "{}",
        last[col("pointing_error_deg")]
    );
    // The wheels took up the bus's motion on the way: |h| of W3 reached more than 0.5 N m s.
    let peak = rows
        .iter()
        .map(|r| r[col("W3_momentum_Nms")].abs())
        .fold(0.0, f64::max);
    assert!(peak > 0.5, "{peak}");
    // Each wheel's inertial axial momentum changes by its motor torque (the joint's actuator
    // input; symmetric wheels through their joints feel no other axial torque but the
    // gravity gradient's, ~1e-12 N m): Simpson's rule over the 2 s samples (an even number of
    // intervals).
    let dt = rows[1][col("t_s")] - rows[0][col("t_s")];
    assert_eq!(rows.len() % 2, 1, "{} samples", rows.len());
    for w in ["W1", "W2", "W3"] {
        let (h, m) = (
            col(&format!("{w}_momentum_Nms")),
            col(&format!("{w}_motor_torque_Nm")),
        );
        let weight = |k: usize| match k {
            0 => 1.0,
            k if k == rows.len() - 1 => 1.0,
            k if k % 2 == 1 => 4.0,
            _ => 2.0,
        };
        let impulse: f64 = rows
            .iter()
            .enumerate()
            .map(|(k, r)| weight(k) * r[m] * dt / 3.0)
            .sum();
        let peak = rows.iter().map(|r| r[m].abs()).fold(0.0, f64::max);
        let change = last[h] - first[h];
        eprintln!("{w}: momentum change {change:e} N m s, motor impulse {impulse:e} N m s");
        assert!(
            (change - impulse).abs() < 1e-4 * peak * dt,
            "{w}: {change} vs {impulse}"
        );
    }
    assert!(out.join("loads.png").exists());
    // summary.json's joint ranges (the wheels' angles), each holding the range of its column.
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let ranges: serde_json::Map<String, serde_json::Value> =
        serde_json::from_str::<serde_json::Value>(&summary).unwrap()["joint_extremes"]
            .as_object()
            .unwrap()
            .clone();
    let joint_columns: Vec<&str> = header[8..11].to_vec();
    let mut names = joint_columns.clone();
    names.sort_unstable();
    assert_eq!(ranges.keys().collect::<Vec<_>>(), names, "{summary}");
    // In the table's order in the file itself (a parsed map would sort them).
    let block = &summary[summary.find("\"joint_extremes\"").unwrap()..];
    let at: Vec<usize> = joint_columns
        .iter()
        .map(|c| block.find(&format!("\"{c}\"")).unwrap())
        .collect();
    assert!(at.windows(2).all(|w| w[0] < w[1]), "{summary}");
    for name in joint_columns {
        let values = rows.iter().map(|r| r[col(name)]);
        let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
        // The range holds the column's (it is taken over every step and sample) and, with
        // 2 s samples of motions of minutes, lies within 1% of its span beyond it.
        let range = &ranges[name];
        let (a, b) = (range[0].as_f64().unwrap(), range[1].as_f64().unwrap());
        let (slack, round) = (0.01 * (hi - lo), 1e-11 * lo.abs().max(hi.abs()).max(1.0));
        assert!(
            a <= lo + round && a >= lo - slack - round,
            "{name}: {a} against {lo}"
        );
        assert!(
            b >= hi - round && b <= hi + slack + round,
            "{name}: {b} against {hi}"
        );
    }
}

#[test]
fn bad_load_entries_name_the_entry_and_the_problem() {
    let dir = scratch("bad-loads");
    let base = scenario_json("wheels_slew_az5000");
    let cases = [
        (
            json!([{"kind": "pid"}]),
            "unknown load `pid`; registered loads: pd_attitude, wheel_pd",
        ),
        (
            json!([{"kind": "wheel_pd", "kd": 3.0}]),
            "missing field `kp`",
        ),
        (
            json!([{"kind": "wheel_pd", "kp": 1, "kd": 3, "gain": 2}]),
            "unknown field `gain`",
        ),
        (
            json!([{"kind": "pd_attitude", "kp": -1, "kd": 3}]),
            "kp must be finite and not negative",
        ),
        (
            json!([{"kind": "pd_attitude", "kp": 1, "kd": 3, "target_euler_parameters": [0, 0, 0, 2]}]),
            "unit norm",
        ),
    ];
    for (k, (loads, expected)) in cases.iter().enumerate() {
        let mut v = base.clone();
        v["environment"]["loads"] = loads.clone();
        let path = write_scenario(&dir, &format!("bad{k}"), &v);
        let out = dir.join(format!("out{k}"));
        let o = run(&["run", &path, "--out", out.to_str().unwrap()]);
        assert_eq!(o.code, Some(1), "case {k}: {}", o.stderr);
        let e = o.error_line();
        assert!(e.contains("environment.loads[0]"), "case {k}: {e}");
        assert!(
            e.contains(expected),
            "case {k}: expected `{expected}` in {e}"
        );
    }
    // Wheels need wheels.
    let mut v = scenario_json("v1_rigid_az5000_unperturbed");
    v["environment"]["loads"] = json!([{"kind": "wheel_pd", "kp": 1, "kd": 3}]);
    let path = write_scenario(&dir, "rigid", &v);
    let o = run(&["run", &path, "--out", dir.join("rigid").to_str().unwrap()]);
    assert!(
        o.error_line().contains("has no reaction wheel"),
        "{}",
        o.stderr
    );
}

#[test]
fn two_sources_of_one_kind_write_distinct_columns() {
    let dir = scratch("two-pd");
    let mut v = scenario_json("v1_rigid_az5000_unperturbed");
    v["duration"] = json!({"revolutions": 0.001});
    v["environment"]["loads"] = json!([
        {"kind": "pd_attitude", "kp": 0.01, "kd": 0.3},
        {"kind": "pd_attitude", "kp": 0.02, "kd": 0.5}
    ]);
    let path = write_scenario(&dir, "s", &v);
    let out = dir.join("out");
    let o = run(&["run", &path, "--out", out.to_str().unwrap()]);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let text = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let unique: std::collections::HashSet<&&str> = header.iter().collect();
    assert_eq!(unique.len(), header.len(), "{header:?}");
    for c in [
        "pointing_error_deg",
        "load2_pointing_error_deg",
        "load2_control_torque_x_Nm",
    ] {
        assert!(header.contains(&c), "{c} in {header:?}");
    }
}
