//! The coupled simulation (issue 4): scenario files, reference modes, conserved quantities,
//! mass-scale invariance, and a rigid body's attitude against an attitude-only integration.

use std::path::{Path, PathBuf};

use kane_models::scenario::{ReferenceMode, Scenario};
use kane_models::simulation::{run_scenario, Report};
use kane_runtime::constants::{gm_earth_m3_s2, gm_moon_m3_s2, omega_rad_s, t_star_s, L_STAR_M, MU};
use kane_runtime::cr3bp::{halo_orbit, Branch, Cr3bp, LibrationPoint};
use kane_tests::rk4;
use kane_tests::rotation::{cross, dcm_from_euler_parameters, mat_t_vec};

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
    s
}

fn run(s: &Scenario) -> Report {
    run_scenario(s, &mut |_, _| {}).unwrap()
}

fn last(r: &Report, col: &str) -> f64 {
    *r.column(col).unwrap().last().unwrap()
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
        // A few hundredths of a revolution (the 10 rad/s rotor: a few thousandths).
        let fast = name.contains("spin10") || name.contains("10rad");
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
    for col in ["theta_deg", "phi_deg", "psi_deg", "beta_deg"] {
        let (x, y) = (last(&a, col), last(&b, col));
        assert!((x - y).abs() < 1e-6, "{col}: {x} vs {y}");
    }
    for col in [
        "delta_x_km",
        "delta_y_km",
        "delta_z_km",
        "reference_x_km",
        "reference_z_km",
    ] {
        let (x, y) = (last(&a, col), last(&b, col));
        assert!((x - y).abs() < 1e-6, "{col}: {x} vs {y} km");
    }
}

#[test]
fn coupled_jacobi_integral_is_conserved_to_integrator_tolerance() {
    // Rods with gravity and gravity gradient about a natural halo: J is an integral. Its drift
    // falls with the tolerance (integration error, not a modelling error).
    let mut s = short(load("v2_rods_az500_nutation5.json"), 0.5);
    let drift = |rtol: f64, s: &mut Scenario| {
        s.tolerances.rtol = rtol;
        run(s).summary.max_coupled_jacobi_relative_drift.unwrap()
    };
    let (coarse, fine) = (drift(1e-8, &mut s), drift(1e-11, &mut s));
    assert!(fine < 1e-12, "J drift at rtol 1e-11: {fine:e}");
    assert!(
        fine < coarse,
        "drift shrinks with the tolerance: {coarse:e} -> {fine:e}"
    );
}

#[test]
fn attitude_and_orbit_response_do_not_depend_on_the_mass_scale() {
    let s = short(load("v2_rods_az500_nutation5.json"), 0.2);
    let mut heavy = s.clone();
    for (k, v) in heavy.model.params.iter_mut() {
        if k.starts_with('m') || k.starts_with('i') {
            *v *= 25.0;
        }
    }
    let (a, b) = (run(&s), run(&heavy));
    for col in ["zeta_deg", "alpha_deg", "delta_km"] {
        let (x, y) = (last(&a, col), last(&b, col));
        assert!(
            (x - y).abs() <= 1e-7 * x.abs().max(1e-6),
            "{col}: {x} vs {y}"
        );
    }
}

/// Euler's equations with gravity-gradient torque along the reference, written independently:
/// state (e1..e4, omega^{ab} in b) and the nondimensional reference, fixed-step RK4.
fn attitude_only(
    inertia: [f64; 3],
    e0: [f64; 4],
    az_km: f64,
    seconds: f64,
    steps: usize,
) -> [f64; 4] {
    let orbit = halo_orbit(
        &Cr3bp::default(),
        LibrationPoint::L1,
        Branch::Northern,
        az_km,
    )
    .unwrap();
    let cr3bp = Cr3bp::default();
    let (ts, omega) = (t_star_s(), omega_rad_s());
    let mut x0 = e0.to_vec();
    x0.extend([0.0; 3]);
    x0.extend(orbit.state0.iter());
    let mut f = |_: f64, x: &[f64]| -> Vec<f64> {
        let e = [x[0], x[1], x[2], x[3]];
        let w = [x[4], x[5], x[6]];
        let c = dcm_from_euler_parameters(e);
        let a3 = [c[2][0], c[2][1], c[2][2]];
        let wn: [f64; 3] = std::array::from_fn(|k| w[k] + omega * a3[k]);
        let r_o = [x[7] * L_STAR_M, x[8] * L_STAR_M, x[9] * L_STAR_M];
        let mut torque = [0.0; 3];
        for (px, gm) in [
            (-MU * L_STAR_M, gm_earth_m3_s2()),
            ((1.0 - MU) * L_STAR_M, gm_moon_m3_s2()),
        ] {
            let rb = mat_t_vec(&c, [r_o[0] - px, r_o[1], r_o[2]]);
            let n = (rb[0] * rb[0] + rb[1] * rb[1] + rb[2] * rb[2]).sqrt();
            let ir = std::array::from_fn(|k| inertia[k] * rb[k]);
            let m = cross(rb, ir);
            for k in 0..3 {
                torque[k] += 3.0 * gm / n.powi(5) * m[k];
            }
        }
        let iw: [f64; 3] = std::array::from_fn(|k| inertia[k] * wn[k]);
        let gyro = cross(wn, iw);
        let a3_rate = cross(a3, w);
        let mut out = vec![
            0.5 * (w[0] * e[3] - w[1] * e[2] + w[2] * e[1]),
            0.5 * (w[0] * e[2] + w[1] * e[3] - w[2] * e[0]),
            0.5 * (-w[0] * e[1] + w[1] * e[0] + w[2] * e[3]),
            -0.5 * (w[0] * e[0] + w[1] * e[1] + w[2] * e[2]),
        ];
        for k in 0..3 {
            out.push((torque[k] - gyro[k]) / inertia[k] - omega * a3_rate[k]);
        }
        let s = kane_runtime::nalgebra::Vector6::from_column_slice(&x[7..13]);
        out.extend((cr3bp.rhs(&s, &kane_runtime::nalgebra::Vector3::zeros()) / ts).iter());
        out
    };
    let x = rk4::integrate(
        &mut f,
        &x0,
        0.0,
        seconds / steps as f64,
        steps,
        &mut |_, _| {},
    );
    [x[0], x[1], x[2], x[3]]
}

#[test]
fn rigid_body_attitude_matches_an_attitude_only_integration() {
    let s = short(load("v1_rigid_az5000_perturbed.json"), 0.25);
    let r = run(&s);
    let seconds = last(&r, "t_s");
    let e = r.summary.final_q[..4].to_vec();
    let e0 = {
        let c = kane_runtime::attitude::dcm_from_321([5f64.to_radians(); 3]);
        kane_runtime::attitude::euler_parameters_from_dcm(&c)
    };
    let want = attitude_only([7.083, 11.333, 12.417], e0, 5000.0, seconds, 20_000);
    for k in 0..4 {
        // Both at integrator precision over 0.25 rev (RK4 with 37 s steps: ~1e-11).
        assert!(
            (e[k] - want[k]).abs() < 1e-8,
            "e{}: {} vs {}",
            k + 1,
            e[k],
            want[k]
        );
    }
    assert_eq!(
        last(&r, "delta_km"),
        0.0,
        "a single body's center of mass stays on the reference"
    );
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
        (edit("\"duration\"", "\"duraton\""), "duraton"),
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
        (edit("\"az_km\": 5000", "\"az_km\": -5"), "reference.az_km"),
        (
            edit("\"az_km\": 5000", "\"az_km\": 5000000"),
            "reference orbit",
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
            edit("\"rate_rad_s\": 0.1", "\"rate_rad_s\": 0.1, \"spin\": 2"),
            "spin",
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
            Ok(s) => match run_scenario(&s, &mut |_, _| {}) {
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
    for axis in ["x", "y", "z"] {
        let g = |r: &Report| {
            last(r, &format!("reference_{axis}_km")) + last(r, &format!("delta_{axis}_km"))
        };
        // Both runs integrate the same motion with rtol 1e-10 about different references.
        assert!(
            (g(&a) - g(&b)).abs() < 1e-3,
            "G* {axis}: {} vs {} km",
            g(&a),
            g(&b)
        );
    }
    for col in ["theta_deg", "phi_deg", "psi_deg"] {
        assert!((last(&a, col) - last(&b, col)).abs() < 1e-6, "{col}");
    }
}
