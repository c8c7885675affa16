//! `kane run` with a `control` section: turn-and-hold corrections of a sail's orbit.
//!
//! The fast cases fly a sail with equal principal moments: it feels no gravity-gradient torque
//! and, turned with the sunlight frame's rate, keeps its normal fixed in `l` exactly, so the
//! coupled model must do what the point-mass design says. The paper's spinning sail is checked
//! where it is quick: its window from 0.35 rev has no solution and must be reported as such.

use super::common::{run, scenario_json, scratch, write_scenario};
use kane_runtime::constants::{t_star_s, velocity_unit_m_s, L_STAR_KM, MU, SUNLIGHT_RATE};
use serde_json::{json, Value};

/// A sail with equal moments, 2 km off its L2 sail orbit at t = 0 (about 30 km by 0.2 rev),
/// corrected from 0.2 rev to 0.45 rev with 3 patch points.
fn spherical_sail(control: Value) -> Value {
    let mut v = scenario_json("v6_control_decoupled_0p2");
    v["model"] =
        json!({"kind": "rigid_body", "params": {"m": 100, "i1": 500, "i2": 500, "i3": 500}});
    v["initial"] = json!({
        "orientation": {"euler_321_deg": [0, -35.264, 0]},
        "angular_velocity": {"track_sunlight": true},
        "delta_km": [2, 0, 0]
    });
    v["duration"] = json!({"revolutions": 0.5});
    v["output"] = json!({"interval_revolutions": 0.001});
    v["control"] = control;
    v
}

fn turn_and_hold(design_model: &str) -> Value {
    json!({
        "kind": "turn_and_hold", "design_model": design_model,
        "start_revolutions": 0.2, "end_revolutions": 0.45, "patch_points": 3,
        "box": {"position_km": 20, "velocity_m_s": 0.1}, "iterations": 1
    })
}

fn read_json(path: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// MODEL.md §5's sail CR3BP written out: the normal U in `l` components, a_s = a_c U1 |U1|
/// (U1 l1 + U2 l2 + U3 a3), l1 = (cos W t, -sin W t, 0), l2 = (sin W t, cos W t, 0).
fn sail_rhs(t: f64, s: &[f64; 6], u: &[f64; 3], ac: f64) -> [f64; 6] {
    let (x, y, z) = (s[0], s[1], s[2]);
    let d3 = ((x + MU).powi(2) + y * y + z * z).powf(1.5);
    let r3 = ((x - 1.0 + MU).powi(2) + y * y + z * z).powf(1.5);
    let (sw, cw) = (SUNLIGHT_RATE * t).sin_cos();
    let g = ac * u[0] * u[0].abs();
    let a = [
        g * (u[0] * cw + u[1] * sw),
        g * (-u[0] * sw + u[1] * cw),
        g * u[2],
    ];
    [
        s[3],
        s[4],
        s[5],
        2.0 * s[4] + x - (1.0 - MU) * (x + MU) / d3 - MU * (x - 1.0 + MU) / r3 + a[0],
        -2.0 * s[3] + y - (1.0 - MU) * y / d3 - MU * y / r3 + a[1],
        -(1.0 - MU) * z / d3 - MU * z / r3 + a[2],
    ]
}

/// Fixed-step RK4 of [`sail_rhs`] from `s` over [t0, t1] (nondimensional).
fn rk4(mut s: [f64; 6], t0: f64, t1: f64, u: &[f64; 3], ac: f64, steps: usize) -> [f64; 6] {
    let h = (t1 - t0) / steps as f64;
    let add = |a: &[f64; 6], b: &[f64; 6], k: f64| std::array::from_fn(|i| a[i] + k * b[i]);
    for i in 0..steps {
        let t = t0 + h * i as f64;
        let k1 = sail_rhs(t, &s, u, ac);
        let k2 = sail_rhs(t + h / 2.0, &add(&s, &k1, h / 2.0), u, ac);
        let k3 = sail_rhs(t + h / 2.0, &add(&s, &k2, h / 2.0), u, ac);
        let k4 = sail_rhs(t + h, &add(&s, &k3, h), u, ac);
        s = std::array::from_fn(|j| s[j] + h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]));
    }
    s
}

fn vec6(v: &Value) -> [f64; 6] {
    std::array::from_fn(|i| v[i].as_f64().unwrap())
}

/// Flies the normals of `control.json` from its start in the independent propagator; returns
/// the position (km) and velocity (m/s) misses against its target, per component.
fn refly(c: &Value) -> ([f64; 3], [f64; 3]) {
    let ts = t_star_s();
    let mut s = vec6(&c["start"]["state"]);
    for seg in c["segments"].as_array().unwrap() {
        let u: [f64; 3] = std::array::from_fn(|i| seg["sail_normal_l"][i].as_f64().unwrap());
        let (a, b) = (
            seg["t_start_s"].as_f64().unwrap() / ts,
            seg["t_end_s"].as_f64().unwrap() / ts,
        );
        s = rk4(s, a, b, &u, 0.01, 4000);
    }
    let target = vec6(&c["target"]["state"]);
    (
        std::array::from_fn(|i| (s[i] - target[i]) * L_STAR_KM),
        std::array::from_fn(|i| (s[3 + i] - target[3 + i]) * velocity_unit_m_s()),
    )
}

/// G* (km) at the row of `t_s` in `dir/trajectory.csv`: reference plus delta.
fn gstar_at(dir: &std::path::Path, t_s: f64) -> [f64; 3] {
    let text = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let row: Vec<f64> = lines
        .map(|l| {
            l.split(',')
                .map(|c| c.parse().unwrap())
                .collect::<Vec<f64>>()
        })
        .min_by(|a, b| {
            (a[col("t_s")] - t_s)
                .abs()
                .total_cmp(&(b[col("t_s")] - t_s).abs())
        })
        .unwrap();
    assert!(
        (row[col("t_s")] - t_s).abs() < 1e-6 * t_s,
        "a row at {t_s} s"
    );
    ["x", "y", "z"]
        .map(|a| row[col(&format!("reference_{a}_km"))] + row[col(&format!("delta_{a}_km"))])
}

#[test]
fn a_decoupled_design_is_flown_by_the_coupled_model_and_lands_in_the_box() {
    let dir = scratch("control-decoupled");
    let path = write_scenario(&dir, "s", &spherical_sail(turn_and_hold("decoupled")));
    let out = dir.join("out");
    let o = run(&["run", &path, "--out", out.to_str().unwrap()]);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let c = read_json(&out.join("control.json"));
    assert_eq!(c["design_model"], "decoupled");
    assert_eq!(c["segments"].as_array().unwrap().len(), 4);
    assert_eq!(c["design"]["converged"], true);
    // The normals flown from `start` by an independent RK4 of the sail CR3BP land in the box
    // around `target` (20 km, 0.1 m/s per component).
    let (dp, dv) = refly(&c);
    assert!(dp.iter().all(|d| d.abs() <= 20.0), "{dp:?}");
    assert!(dv.iter().all(|d| d.abs() <= 0.1), "{dv:?}");
    // And they agree with the design's own re-flight (DOP853 at 1e-12 vs RK4 at 4000 steps
    // per segment: 1e-3 km).
    let design_miss = c["design"]["final_position_error_km"].as_f64().unwrap();
    let rk4_miss = dp.iter().map(|d| d * d).sum::<f64>().sqrt();
    assert!(
        (design_miss - rk4_miss).abs() < 1e-3,
        "{design_miss} vs {rk4_miss}"
    );
    // The coupled sail keeps its normal in `l`: it ends where the design does (to the coupled
    // run's integration error, metres).
    let coupled = &c["coupled"];
    assert_eq!(coupled["inside_box"], true);
    let miss = coupled["final_position_error_km"].as_f64().unwrap();
    assert!((miss - design_miss).abs() < 0.05, "{miss} vs {design_miss}");
    // The reported miss is the trajectory's: G* at the end time against the target.
    let t_end = c["target"]["t_s"].as_f64().unwrap();
    let g = gstar_at(&out, t_end);
    let target = vec6(&c["target"]["state"]);
    let from_table = (0..3)
        .map(|i| (g[i] - target[i] * L_STAR_KM).powi(2))
        .sum::<f64>()
        .sqrt();
    // The table has 13 significant digits of ~4e5 km: 1e-7 km.
    assert!((from_table - miss).abs() < 1e-5, "{from_table} vs {miss}");
    assert!(out.join("control.png").exists());
}

#[test]
fn a_design_in_the_coupled_model_converges_and_is_flown_into_the_box() {
    let dir = scratch("control-coupled");
    let path = write_scenario(&dir, "s", &spherical_sail(turn_and_hold("coupled")));
    let out = dir.join("out");
    let o = run(&["run", &path, "--out", out.to_str().unwrap(), "--no-plots"]);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let c = read_json(&out.join("control.json"));
    assert_eq!(c["design_model"], "coupled");
    assert_eq!(c["design"]["converged"], true);
    assert_eq!(c["coupled"]["inside_box"], true);
    // Designed with the coupled model itself: its re-flight is the flight (1e-6 km).
    let d = c["design"]["final_position_error_km"].as_f64().unwrap();
    let f = c["coupled"]["final_position_error_km"].as_f64().unwrap();
    assert!((d - f).abs() < 1e-6, "{d} vs {f}");
    let (dp, _) = refly(&c);
    assert!(dp.iter().all(|d| d.abs() <= 20.0), "{dp:?}");
}

#[test]
fn station_keeping_reports_the_largest_offset_of_its_trajectory() {
    let dir = scratch("control-station");
    let v = spherical_sail(json!({
        "kind": "station_keeping", "start_revolutions": 0.1,
        "horizon_revolutions": 0.2, "patch_spacing_revolutions": 0.05
    }));
    let path = write_scenario(&dir, "s", &v);
    let out = dir.join("out");
    let o = run(&["run", &path, "--out", out.to_str().unwrap(), "--no-plots"]);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let c = read_json(&out.join("control.json"));
    assert_eq!(c["kind"], "station_keeping");
    // Re-plans at 0.1, 0.15, ..., 0.45 rev.
    assert_eq!(c["replans"].as_array().unwrap().len(), 8);
    let reported = c["max_delta_km"].as_f64().unwrap();
    let text = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let (t, d) = (
        header.iter().position(|h| *h == "revolutions").unwrap(),
        header.iter().position(|h| *h == "delta_km").unwrap(),
    );
    let from_table = lines
        .map(|l| {
            l.split(',')
                .map(|c| c.parse().unwrap())
                .collect::<Vec<f64>>()
        })
        .filter(|r| r[t] >= 0.1 - 1e-9)
        .map(|r| r[d])
        .fold(0.0, f64::max);
    // The report also sees the patch times between rows: at least the table's largest.
    assert!(reported >= from_table - 1e-9, "{reported} < {from_table}");
    assert!(
        reported <= from_table * 1.01 + 1e-6,
        "{reported} vs {from_table}"
    );
    // Held: the 2 km start offset grows to ~10 km by 0.1 rev; kept near that afterwards.
    assert!(reported < 50.0, "{reported}");
}

#[test]
fn the_papers_window_for_the_spinning_sail_is_reported_not_converged() {
    let dir = scratch("control-infeasible");
    let v = scenario_json("v6_control_decoupled_0p35");
    let path = write_scenario(&dir, "s", &v);
    let out = dir.join("out");
    let o = run(&["run", &path, "--out", out.to_str().unwrap()]);
    assert_eq!(o.code, Some(1));
    let e = o.error_line();
    assert!(
        e.contains("the turn-and-hold design found no solution"),
        "{e}"
    );
    assert!(e.contains("after 100 iterations"), "{e}");
    assert!(e.contains("recovers at most"), "{e}");
    assert!(e.contains("1318."), "the start's drift: {e}");
    assert!(!out.exists(), "nothing written");
}

#[test]
fn bad_control_sections_are_errors_that_name_the_problem() {
    let dir = scratch("control-bad");
    let base = spherical_sail(turn_and_hold("decoupled"));
    let with = |f: &dyn Fn(&mut Value)| {
        let mut v = base.clone();
        f(&mut v);
        v
    };
    let cases: Vec<(Value, &str)> = vec![
        (
            with(&|v| {
                v["reference"] =
                    json!({"kind": "halo", "point": "L1", "branch": "northern", "az_km": 5000})
            }),
            "sail orbit",
        ),
        (
            with(&|v| v["environment"] = json!({"gravity_gradient": true})),
            "no sail",
        ),
        (
            with(&|v| v["control"]["start_revolutions"] = json!(0.45)),
            "must be before",
        ),
        (
            with(&|v| v["control"]["end_revolutions"] = json!(0.9)),
            "outside the run",
        ),
        (
            with(&|v| v["control"]["start_revolutions"] = json!(-0.1)),
            "outside the run",
        ),
        (
            with(&|v| v["control"]["patch_points"] = json!(0)),
            "control.patch_points",
        ),
        (
            with(&|v| v["control"]["patch_points"] = json!(100000)),
            "control.patch_points",
        ),
        (
            with(&|v| v["control"]["box"]["position_km"] = json!(0)),
            "control.box",
        ),
        (
            with(&|v| v["control"]["box"]["velocity_m_s"] = json!(-1)),
            "control.box",
        ),
        (
            with(&|v| v["control"]["iterations"] = json!(0)),
            "control.iterations",
        ),
        (
            with(&|v| v["reference_mode"] = json!("integrated")),
            "reference_mode",
        ),
        (
            with(&|v| v["stop"] = json!({"rectify_above_km": 100})),
            "rectify",
        ),
        (
            with(&|v| v["control"]["kind"] = json!("bang_bang")),
            "unknown variant",
        ),
        (
            with(&|v| {
                v["control"] = json!({"kind": "station_keeping", "horizon_revolutions": 0.12,
                    "patch_spacing_revolutions": 0.05})
            }),
            "whole number",
        ),
        (
            // About 1000 km off at 0.2 rev: far outside what the window can recover.
            with(&|v| v["initial"]["delta_km"] = json!([70, 0, 0])),
            "the turn-and-hold design found no solution",
        ),
    ];
    for (k, (v, expected)) in cases.iter().enumerate() {
        let path = write_scenario(&dir, &format!("bad{k}"), v);
        let out = dir.join(format!("out{k}"));
        let o = run(&["run", &path, "--out", out.to_str().unwrap()]);
        assert_eq!(o.code, Some(1), "case {k}: {}", o.stderr);
        let e = o.error_line();
        assert!(
            e.contains(expected),
            "case {k}: expected `{expected}` in {e}"
        );
        assert!(!out.exists(), "case {k}: nothing written");
    }
}
