//! Property tests over `kane derivative` requests and scenario files: random mutations of valid
//! inputs (numbers replaced by extremes, NaN-like strings or negatives, keys dropped or
//! renamed, arrays resized) give either a result or one `error:` line; never a panic, a hang
//! or a non-finite answer. Scenario durations are tiny so every case takes a fraction of a
//! second.

use std::time::Duration;

use super::common::*;
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use serde_json::{json, Value};

/// One change to a JSON document.
#[derive(Debug, Clone)]
enum Mutation {
    /// Replace the `k`-th number (or any leaf) by this value.
    Replace(usize, Value),
    /// Drop the `k`-th key.
    Drop(usize),
    /// Rename the `k`-th key.
    Rename(usize),
    /// Push a number onto the `k`-th array.
    Grow(usize),
    /// Remove the last element of the `k`-th array.
    Shrink(usize),
}

fn extreme() -> impl Strategy<Value = Value> {
    prop_oneof![
        Just(json!(0)),
        Just(json!(-1)),
        Just(json!(-0.0)),
        Just(json!(1e300)),
        Just(json!(-1e300)),
        Just(json!(1e-300)),
        Just(json!(5e-324)),
        Just(json!(f64::MAX)),
        Just(json!(1e20)),
        Just(json!("NaN")),
        Just(json!("inf")),
        Just(json!("-Infinity")),
        Just(json!(null)),
        Just(json!(true)),
        Just(json!([])),
        Just(json!({})),
        Just(json!(18446744073709551615u64)),
        (-1e6f64..1e6).prop_map(|x| json!(x)),
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        4 => (any::<usize>(), extreme()).prop_map(|(k, v)| Mutation::Replace(k, v)),
        1 => any::<usize>().prop_map(Mutation::Drop),
        1 => any::<usize>().prop_map(Mutation::Rename),
        1 => any::<usize>().prop_map(Mutation::Grow),
        1 => any::<usize>().prop_map(Mutation::Shrink),
    ]
}

/// Paths (as JSON pointers) of every leaf, object key and array of `v`.
fn paths(
    v: &Value,
    at: String,
    leaves: &mut Vec<String>,
    keys: &mut Vec<String>,
    arrays: &mut Vec<String>,
) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                let p = format!("{at}/{k}");
                keys.push(p.clone());
                paths(x, p, leaves, keys, arrays);
            }
        }
        Value::Array(a) => {
            arrays.push(at.clone());
            for (i, x) in a.iter().enumerate() {
                paths(x, format!("{at}/{i}"), leaves, keys, arrays);
            }
        }
        _ => leaves.push(at),
    }
}

fn split_last(p: &str) -> (&str, &str) {
    p.rsplit_once('/').expect("a child path")
}

fn apply(v: &mut Value, m: &Mutation) {
    let (mut leaves, mut keys, mut arrays) = (Vec::new(), Vec::new(), Vec::new());
    paths(v, String::new(), &mut leaves, &mut keys, &mut arrays);
    let pick = |list: &[String], k: usize| list.get(k % list.len().max(1)).cloned();
    match m {
        Mutation::Replace(k, x) => {
            if let Some(p) = pick(&leaves, *k) {
                *v.pointer_mut(&p).unwrap() = x.clone();
            }
        }
        Mutation::Drop(k) | Mutation::Rename(k) => {
            if let Some(p) = pick(&keys, *k) {
                let (parent, key) = split_last(&p);
                if let Some(Value::Object(o)) = v.pointer_mut(parent) {
                    if let Some(x) = o.remove(key) {
                        if matches!(m, Mutation::Rename(_)) {
                            o.insert(format!("{key}_x"), x);
                        }
                    }
                }
            }
        }
        Mutation::Grow(k) | Mutation::Shrink(k) => {
            if let Some(p) = pick(&arrays, *k) {
                if let Some(Value::Array(a)) = v.pointer_mut(&p) {
                    if matches!(m, Mutation::Grow(_)) {
                        a.push(json!(0.5));
                    } else {
                        a.pop();
                    }
                }
            }
        }
    }
}

const REQUESTS: &[&str] = &[
    r#"{"model": "rigid_body", "params": {"m": 100, "i1": 7.083, "i2": 11.333, "i3": 12.417},
        "t": 0, "reference": [0.8369, 0, 0, 0, 0, 0], "q": [0, 0, 0, 1, 0, 0, 0], "u": [0, 0, 0.001, 0, 0, 0]}"#,
    r#"{"model": "two_body",
        "params": {"m_b": 100, "m_r": 100, "ib1": 833.6, "ib2": 833.6, "ib3": 0.5, "ir1": 833.6, "ir2": 833.6, "ir3": 0.5,
                   "s1": 0, "s2": 0, "s3": 5, "j1": 0.01, "j2": 0, "j3": 5},
        "t": 1000.0, "reference": [0.8234, 0, 0.02, 0, 0.13, 0],
        "q": [0.1, 0.2, 0.3, 0.9273618495495704, 0.3, 10, -5, 2],
        "u": [0.001, -0.002, 0.003, 0.1, 0.01, 0.02, -0.01],
        "environment": {"gravity_gradient": true, "sail": {"ac": 0.01, "reference": {"ac": 0.01, "alpha_s_deg": -35, "theta_s_deg": 0}}}}"#,
];

/// A result or one error line; for a result, every number finite.
fn check_derivative(o: &Outcome) {
    match o.code {
        Some(0) => {
            let v: Value = serde_json::from_str(&o.stdout).expect("a JSON response");
            for key in ["qdot", "udot", "forcing"] {
                for x in v[key].as_array().unwrap() {
                    assert!(x.as_f64().is_some_and(f64::is_finite), "{key}: {x}");
                }
            }
        }
        Some(1) => {
            o.error_line();
        }
        other => panic!("exit status {other:?}: {o:?}"),
    }
}

/// Valid scenarios with tiny durations: a halo, a stored halo with a stop bound, an explicit
/// state, a sail.
fn scenarios() -> Vec<Value> {
    let mut halo = short_scenario();
    halo["duration"] = json!({"revolutions": 0.001});
    halo["output"] = json!({"interval_revolutions": 0.0002});
    let mut stored = scenario_json("v1_rigid_az5000_perturbed");
    stored["duration"] = json!({"revolutions": 0.001});
    stored["reference_mode"] = json!("stored");
    stored["stop"] = json!({"max_delta_km": 100});
    let mut state = short_scenario();
    state["reference"] =
        json!({"kind": "state", "state": [0.8369, 0, 0, 0, 0.1, 0], "period": 2.7});
    state["duration"] = json!({"days": 0.01});
    state["output"] = json!({"interval_s": 60});
    state["stop"] = json!({"rectify_above_km": 0.5});
    let mut sail = scenario_json("v6_sail_ac0p01_nospin");
    sail["duration"] = json!({"revolutions": 0.001});
    sail["output"] = json!({});
    let mut all = vec![halo, stored, state, sail];
    for v in &mut all {
        // The crawl guard then ends a case that slows down within about 10 000 steps.
        v["tolerances"]["max_steps"] = json!(200_000);
    }
    all
}

fn check_run(dir: &std::path::Path, o: &Outcome) {
    match o.code {
        Some(0) | Some(3) => {
            let s = summary(dir);
            for key in ["final_time_s", "max_delta_km", "duration_s"] {
                assert!(s[key].as_f64().is_some_and(f64::is_finite), "{key}: {s}");
            }
            for key in ["final_q", "final_u"] {
                for x in s[key].as_array().unwrap() {
                    assert!(x.as_f64().is_some_and(f64::is_finite), "{key}: {s}");
                }
            }
            assert_complete_table(dir);
            if o.code == Some(3) {
                o.error_line();
                assert_eq!(s["partial"], true);
            }
        }
        Some(1) => {
            o.error_line();
        }
        other => panic!("exit status {other:?}: {o:?}"),
    }
}

/// A fixed seed, so CI runs the same cases every time; `KANE_PROPTEST_SEED` picks another
/// (`random` for a fresh one each run).
fn seed() -> RngSeed {
    match std::env::var("KANE_PROPTEST_SEED") {
        Ok(v) if v == "random" => RngSeed::Random,
        Ok(v) => v.parse().unwrap_or(RngSeed::Fixed(2012)),
        Err(_) => RngSeed::Fixed(2012),
    }
}

/// `default` cases, or `KANE_PROPTEST_CASES` for a longer search.
fn cases(default: u32) -> u32 {
    std::env::var("KANE_PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(48), failure_persistence: None, rng_seed: seed(), ..ProptestConfig::default() })]

    #[test]
    fn derivative_requests_never_panic(which in 0..REQUESTS.len(), ms in prop::collection::vec(mutation(), 1..4)) {
        let mut v: Value = serde_json::from_str(REQUESTS[which]).unwrap();
        for m in &ms {
            apply(&mut v, m);
        }
        let o = run_with(&["derivative"], &v.to_string(), Duration::from_secs(30));
        check_derivative(&o);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(24), failure_persistence: None, rng_seed: seed(), ..ProptestConfig::default() })]

    #[test]
    fn scenario_files_never_panic(which in 0..4usize, ms in prop::collection::vec(mutation(), 1..3), tag in any::<u64>()) {
        let mut v = scenarios()[which].clone();
        for m in &ms {
            apply(&mut v, m);
        }
        let dir = scratch(&format!("prop-{tag}"));
        let path = write_scenario(&dir, "s", &v);
        let out = dir.join("out");
        // One case in four draws the plots as well.
        let mut args = vec!["run", &path, "--out", out.to_str().unwrap()];
        if tag % 4 != 0 {
            args.push("--no-plots");
        }
        let o = run_with(&args, "", Duration::from_secs(60));
        check_run(&out, &o);
    }
}

#[test]
fn the_unmutated_inputs_succeed() {
    for r in REQUESTS {
        let o = run_with(&["derivative"], r, Duration::from_secs(30));
        assert_eq!(o.code, Some(0), "{o:?}");
    }
    for (k, v) in scenarios().iter().enumerate() {
        let dir = scratch(&format!("prop-base-{k}"));
        let path = write_scenario(&dir, "s", v);
        let out = dir.join("out");
        let o = run_with(
            &["run", &path, "--out", out.to_str().unwrap(), "--no-plots"],
            "",
            Duration::from_secs(60),
        );
        assert_eq!(o.code, Some(0), "{k}: {o:?}");
    }
}
