//! Scenario files flown through the registry: every shipped file round-trips and runs, the two
//! reference modes agree, bad files name their key, rectification keeps the physics.

use std::path::{Path, PathBuf};

use kane_cli::scenario::{ReferenceMode, Scenario};
use kane_cli::simulation::{Report, Row};
use kane_cli::Registry;

fn scenario_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios")
}

fn load(name: &str) -> Scenario {
    Scenario::from_json(&std::fs::read_to_string(scenario_dir().join(name)).unwrap()).unwrap()
}

fn short(mut s: Scenario, revolutions: f64) -> Scenario {
    s.duration.revolutions = Some(revolutions);
    s.duration.days = None;
    s.output.interval_revolutions = Some(revolutions / 20.0);
    s.output.interval_s = None;
    s
}

fn run_scenario(s: &Scenario) -> Result<Report, kane_cli::Error> {
    Registry::builtin().run(s, &mut |_, _| {})
}

fn run(s: &Scenario) -> Report {
    run_scenario(s).unwrap()
}

fn last(r: &Report) -> &Row {
    r.trajectory.last()
}

#[test]
fn every_scenario_file_round_trips_and_runs_briefly() {
    let mut names: Vec<String> = std::fs::read_dir(scenario_dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".json"))
        .collect();
    names.sort();
    assert!(names.len() >= 20, "the paper's scenarios are all there");
    for name in names {
        let s = load(&name);
        assert_eq!(
            Scenario::from_json(&s.to_json()).unwrap(),
            s,
            "{name} round-trips"
        );
        // A few hundredths of a revolution (the 10 rad/s rotor: a few thousandths); the
        // control windows lie later (tests/control.rs flies them).
        let fast = name.contains("spin10") || name.contains("10rad");
        let mut s = s;
        s.control = None;
        let r = run(&short(s, if fast { 0.002 } else { 0.02 }));
        let sm = &r.summary;
        assert_eq!(sm.stop, "finished", "{name}");
        // The kinematics conserve |eps| exactly; the drift is accumulated local error, each step
        // allowed up to rtol = 1e-10 (a spinning sail takes thousands of steps here).
        assert!(
            sm.max_euler_norm_error < 1e-7,
            "{name}: |eps| error {}",
            sm.max_euler_norm_error
        );
        if let Some(j) = sm.max_coupled_jacobi_relative_drift {
            assert!(j < 1e-11, "{name}: coupled Jacobi drift {j:e}");
        }
    }
}

#[test]
fn integrated_and_stored_references_agree() {
    let s = short(load("v2_rods_az5000_nutation5_spin0p1.json"), 0.05);
    let mut stored = s.clone();
    stored.reference_mode = ReferenceMode::Stored;
    let (a, b) = (run(&s), run(&stored));
    // The stored reference is the periodic orbit's 7th-order dense output; both modes run at
    // rtol 1e-10, so attitude agrees to ~1e-9 rad and delta to well below a millimetre.
    let (x, y) = (last(&a), last(&b));
    let angles = |r: &Row| [r.angles_321_deg.to_vec(), r.joints.clone()].concat();
    for (k, (p, q)) in angles(x).iter().zip(angles(y)).enumerate() {
        assert!((p - q).abs() < 1e-6, "angle {k}: {p} vs {q} deg");
    }
    let positions = |r: &Row| [r.delta_km, r.reference_km].concat();
    for (k, (p, q)) in positions(x).iter().zip(positions(y)).enumerate() {
        assert!((p - q).abs() < 1e-6, "position {k}: {p} vs {q} km");
    }
}

#[test]
fn bad_scenario_files_name_the_key() {
    let good =
        std::fs::read_to_string(scenario_dir().join("v2_rods_az5000_nutation5_spin0p1.json"))
            .unwrap();
    let edit = |from: &str, to: &str| {
        assert!(good.contains(from), "{from}");
        good.replacen(from, to, 1)
    };
    let cases = [
        (
            edit("\"duration\"", "\"duraton\""),
            "unknown field `duraton`, expected one of",
        ),
        (
            edit("\"duration\"", "\"duraton\""),
            "; did you mean `duration`?",
        ),
        (
            edit("\"kind\": \"two_body\"", "\"kind\": \"two_bdy\""),
            "; did you mean `two_body`?",
        ),
        (
            edit("\"m_b\": 100.0", "\"m_bb\": 100.0"),
            "has no parameter `m_bb` (expected: m_b, m_r, ib1, ib2, ib3, ir1, ir2, ir3, s1, s2, s3, j1, j2, j3); did you mean `m_b`?",
        ),
        (
            edit("\"kind\": \"halo\"", "\"kind\": \"hallo\""),
            "did you mean `halo`?",
        ),
        (
            edit("\"az_km\": 5000", "\"az_km\": 5000, \"ax_km\": 1"),
            "ax_km",
        ),
        (edit("\"kind\": \"halo\"", "\"kind\": \"torus\""), "torus"),
        (
            edit("\"kind\": \"two_body\"", "\"kind\": \"three_body\""),
            "model.kind",
        ),
        (edit("\"m_b\": 100.0", "\"m_b\": -1.0"), "model.params"),
        (edit("\"j3\": 5", "\"j3\": 5, \"j4\": 5"), "j4"),
        (
            edit("\"j3\": 5", "\"j3\": 5, \"omega\": 2.66e-6"),
            "`omega` of model `two_body` is the rotation rate of its reference frame",
        ),
        (edit("\"az_km\": 5000", "\"az_km\": -5"), "reference.az_km"),
        (
            edit("\"az_km\": 5000", "\"az_km\": \"5000\""),
            "key `reference.az_km`: invalid type: string",
        ),
        (
            edit("\"az_km\": 5000", "\"az_km\": 5000, \"ay_km\": 1"),
            "`ay_km` is not a key of a halo reference (its keys: point, branch, az_km)",
        ),
        (
            edit("\"az_km\": 5000", "\"az_km\": 5000, \"period\": null"),
            "`period` is not a key of a halo reference",
        ),
        (
            edit("\"az_km\": 5000", "\"az_km\": null"),
            "a halo reference needs `az_km`",
        ),
        (
            edit(
                "\"branch\": \"northern\",\n    \"az_km\": 5000",
                "\"branch\": \"northern\"",
            ),
            "a halo reference needs `az_km`",
        ),
        (
            edit("\"az_km\": 5000", "\"az_km\": 5000000"),
            "reference.az_km",
        ),
        (
            edit("\"point\": \"L1\"", "\"point\": \"L7\""),
            "reference.point",
        ),
        (
            edit("\"branch\": \"northern\"", "\"branch\": \"eastern\""),
            "reference.branch",
        ),
        (
            edit("[\n        0,\n        5,\n        0\n      ]", "[0, 5]"),
            "initial.orientation.euler_323_deg",
        ),
        (
            edit("\"revolutions\": 2.5", "\"revolutions\": 0"),
            "duration.revolutions",
        ),
        (
            edit("\"revolutions\": 2.5", "\"revolutions\": 2.5, \"days\": 3"),
            "duration",
        ),
        (
            edit(
                "\"interval_revolutions\": 0.0025",
                "\"interval_revolutions\": -1",
            ),
            "output.interval_revolutions",
        ),
        (
            edit("\"u4_rad_s\": 0.1", "\"u4_rad_s\": 0.1, \"spin_rad_s\": 2"),
            "initial.joints.spin_rad_s",
        ),
        (
            edit("\"u4_rad_s\": 0.1", "\"u4_rad\": 0.1"),
            "has no such joint coordinate or speed (expected: beta_deg, u4_rad_s); did you mean `u4_rad_s`?",
        ),
        (
            edit("\"u4_rad_s\": 0.1", "\"u4_rad_s\": \"0.1\""),
            "key `initial.joints.u4_rad_s`: a number, or a list of numbers",
        ),
        (
            edit(
                "\"model\"",
                "\"stop\": {\"rectify_above_km\": -2}, \"model\"",
            ),
            "stop.rectify_above_km",
        ),
        (
            edit("\"model\"", "\"reference_mode\": \"cached\", \"model\""),
            "cached",
        ),
    ];
    for (text, key) in cases {
        let err = match Scenario::from_json(&text) {
            Err(e) => e.to_string(),
            // The base scenario's rotor is symmetric, so even a full run takes ~100 steps.
            Ok(s) => match run_scenario(&s) {
                Err(e) => e.to_string(),
                Ok(_) => panic!("accepted a bad scenario ({key})"),
            },
        };
        assert!(err.contains(key), "message for {key}: {err}");
    }
}

#[test]
fn rectification_moves_the_bookkeeping_not_the_spacecraft() {
    // The sail departs its reference quickly. Re-basing O on G* whenever |delta| > 50 km must
    // leave the absolute path of G* (reference + delta) and the attitude unchanged.
    let plain = short(load("v6_sail_ac0p01_nospin.json"), 0.1);
    let mut rectified = plain.clone();
    rectified.stop.rectify_above_km = Some(50.0);
    let (a, b) = (run(&plain), run(&rectified));
    assert!(
        !b.summary.rectifications_s.is_empty(),
        "the run was rectified"
    );
    // Rectification happens at the located crossing, so delta never exceeds the threshold.
    assert!(
        b.summary.max_delta_km <= 50.0 * (1.0 + 1e-6),
        "delta stays below the threshold: {}",
        b.summary.max_delta_km
    );
    let (ga, gb) = (last(&a).center_of_mass_km(), last(&b).center_of_mass_km());
    for k in 0..3 {
        // Both runs integrate the same motion with rtol 1e-10 about different references.
        assert!(
            (ga[k] - gb[k]).abs() < 1e-3,
            "G* a{}: {} vs {} km",
            k + 1,
            ga[k],
            gb[k]
        );
    }
    for k in 0..3 {
        let (p, q) = (last(&a).angles_321_deg[k], last(&b).angles_321_deg[k]);
        assert!((p - q).abs() < 1e-6, "3-2-1 angle {k}: {p} vs {q}");
    }
}

#[test]
fn the_papers_literal_initial_state_reproduces_fig_12() {
    // u5..u7 = 0: B* moves with O, so G* (5 m up the tilted rods from B*) starts at
    // Omega x 5 m x sin 5 deg ~ 1.2e-6 m/s relative to O; the halo's instability grows that
    // to thousands of km in 2.5 revolutions, the smaller (more unstable) halos more.
    let final_delta = |file: &str| {
        let r = run(&load(file));
        assert_eq!(r.summary.stop, "finished", "{file}");
        last(&r).delta_norm_km
    };
    let d: Vec<f64> = [500, 5000, 10000, 50000]
        .iter()
        .map(|az| final_delta(&format!("v2_rods_az{az}_nutation5.json")))
        .collect();
    for (k, az) in [500, 5000, 10000].iter().enumerate() {
        assert!(d[k] > 1000.0, "Az = {az} km: |delta| = {} km", d[k]);
    }
    assert!(
        d[0] > d[1] && d[1] > d[2] && d[2] > d[3],
        "smaller halos depart more: {d:?} km"
    );
    // With G* moving with O at t = 0, only differential gravity moves G* off the halo.
    let still = final_delta("v2_rods_az500_nutation5_gstar_with_o.json");
    assert!(still < 0.1, "G* moving with O: |delta| = {still} km");
}
