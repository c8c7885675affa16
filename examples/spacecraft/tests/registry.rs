//! The template spacecraft through the registry, as a user flies it: the scenario file runs,
//! `kane derivative` answers for it, and the coupled Jacobi integral of the five-body model is
//! conserved, its spacecraft part J - M J_O too (an independent check of the derived
//! equations: J is computed from the body kinematics and mass properties alone, never from the
//! equations of motion).

use std::path::Path;
use std::process::Command;

use kane_cli::scenario::{JointValue, Scenario};
use kane_cli::{model, Registry};
use kane_example_spacecraft::Spacecraft;

fn scenario() -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("spacecraft.json");
    Scenario::from_json(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn registry() -> Registry {
    Registry::with(&[model::<Spacecraft>("spacecraft")]).unwrap()
}

#[test]
fn without_damping_the_scenario_conserves_the_jacobi_integral() {
    let mut s = scenario();
    s.model.params.insert("c_hinge".into(), 0.0);
    s.model.params.insert("c_boom".into(), 0.0);
    s.duration.revolutions = Some(0.05);
    s.output.interval_revolutions = Some(0.005);
    let report = registry().run(&s, &mut |_, _| {}).unwrap();
    let sm = &report.summary;
    assert_eq!(sm.stop, "finished");
    assert_eq!(
        report.trajectory.joint_columns,
        ["theta_p_deg", "theta_m_deg", "ext_m"]
    );
    // Gravity and gravity gradient about a natural halo, springs and no dampers: J (with the
    // springs' potential) is an integral of the motion. rtol 1e-10 over 0.05 rev of a five-body
    // model; the drift is integration error.
    let drift = sm.max_coupled_jacobi_relative_drift.unwrap();
    assert!(drift < 1e-10, "coupled Jacobi drift {drift:e}");
    // J is the orbit's to 3e-12 here (1.3e9 J against the swings' and springs' 4e-3 J), so
    // the spacecraft's own part J - M J_O is what sees the joints: conserved up to integration
    // error and the work of the MacCullagh force the model omits (~1e-9 J); a spring energy
    // left out of J, or a wrong spring force, would move it by ~1e-3 J.
    let energy = report.trajectory.series(|r| r.spacecraft_jacobi_drift_j);
    let own = sm.max_spacecraft_jacobi_drift_j.unwrap();
    println!("spacecraft part of J: drift {own:e} J");
    assert!(own < 1e-7, "spacecraft part of J drifts by {own:e} J");
    assert_eq!(energy[0], 0.0);
    assert!(sm.max_euler_norm_error < 1e-9);
    // The undamped panel keeps swinging about its deployed angle within its initial 5 deg.
    let theta_p = report.trajectory.series(|r| r.joints[0]);
    let swing = theta_p.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(swing > 1.0 && swing < 5.0 + 1e-6, "swing {swing} deg");
}

#[test]
fn its_rest_is_found_and_judged_however_stiff_the_hinges() {
    use kane_runtime::cr3bp::LibrationPoint;
    // The template's sprung hinges at their deployed angles, started 10 deg off in yaw. The
    // rest found there is unstable (a real root of 2.6 Omega); stiffer hinges add fast modes
    // (0.5 to 50 N m/rad: up to 1e5 Omega) beside it, which must neither hide it nor stop
    // Newton's method (before the rows were equilibrated, k = 0.5 stalled at 3e-8; before the
    // bound was in units of Omega, k = 20 hid a root of 0.33 Omega).
    for k in [0.5, 5.0, 20.0, 50.0] {
        let mut s = scenario();
        s.model.params.insert("k_hinge".into(), k);
        s.initial
            .joints
            .insert("w_p_rad_s".into(), JointValue::Number(0.0));
        let (_, eq) = registry()
            .equilibrium(&s, LibrationPoint::L1, true)
            .unwrap_or_else(|e| panic!("k = {k}: {e}"));
        let found = eq.found.unwrap();
        let spectrum = eq.linearization.attitude_spectrum().unwrap();
        let w = kane_runtime::constants::omega_rad_s();
        println!(
            "k_hinge {k}: rest in {} steps, largest real part {:.3} Omega",
            found.steps,
            spectrum.max_real / w
        );
        assert!(!spectrum.stable, "k = {k}: {:?}", spectrum.eigenvalues);
        assert!(found.steps <= 10, "k = {k}: {} steps", found.steps);
        let root = spectrum.max_real / w;
        assert!((root - 2.596).abs() < 0.01, "k = {k}: {root} Omega");
    }
    // The scenario's own panel rate: a sprung hinge cannot turn steadily.
    let err = match registry().equilibrium(&scenario(), LibrationPoint::L1, true) {
        Ok(_) => panic!("a turning sprung hinge is no rest"),
        Err(e) => e.to_string(),
    };
    assert!(
        err.contains("`theta_p`") && err.contains("sprung joint"),
        "{err}"
    );
}

#[test]
fn joint_ranges_hold_every_step_not_only_the_samples() {
    // The undamped panels swing 5 deg with a 57 s period; three samples over 2000 s catch
    // little of it, the ranges (over every accepted step and sample) all of it.
    let fly = |interval_s: f64| {
        let mut s = scenario();
        s.model.params.insert("c_hinge".into(), 0.0);
        s.duration.revolutions = Some(0.002);
        s.output.interval_revolutions = None;
        s.output.interval_s = Some(interval_s);
        registry().run(&s, &mut |_, _| {}).unwrap()
    };
    let (coarse, fine) = (fly(1000.0), fly(1.0));
    let span = |r: [f64; 2]| r[1] - r[0];
    let column = |report: &kane_cli::simulation::Report| {
        let theta = report.trajectory.series(|r| r.joints[0]);
        [
            theta.iter().copied().fold(f64::INFINITY, f64::min),
            theta.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        ]
    };
    let (ranged, fine_column) = (coarse.summary.joint_extremes[0].1, column(&fine));
    println!(
        "theta_p: coarse samples span {:.3} deg, its range {:.3} deg, 1 s samples {:.3} deg",
        span(column(&coarse)),
        span(ranged),
        span(fine_column)
    );
    assert_eq!(coarse.summary.joint_extremes[0].0, "theta_p_deg");
    assert!(span(ranged) > 9.0, "{ranged:?}");
    // As wide as the 1 s samples show, to the swing between step ends and samples (the steps
    // are the same in both runs: the output is read off the dense output).
    assert!(
        ranged[0] <= fine_column[0] + 0.02 && ranged[1] >= fine_column[1] - 0.02,
        "{ranged:?} against {fine_column:?}"
    );
    assert!(span(column(&coarse)) < 0.8 * span(ranged));
}

#[test]
fn the_damped_hinges_settle_and_the_boom_stays_deployed() {
    let mut s = scenario();
    s.duration.revolutions = Some(0.05);
    s.output.interval_revolutions = Some(0.005);
    let report = registry().run(&s, &mut |_, _| {}).unwrap();
    let sm = &report.summary;
    assert_eq!(sm.stop, "finished");
    // Damping ratio 0.3 at 0.11 rad/s: the swing decays as exp(-0.033 t), below 1e-6 deg
    // within 10 min, while 0.05 rev is about 14 hours. No damper: no Jacobi integral.
    assert!(sm.max_coupled_jacobi_relative_drift.is_none());
    let last = report.trajectory.rows.last().unwrap();
    assert!(
        last.joints[0].abs() < 1e-6 && last.joints[1].abs() < 1e-6,
        "{:?}",
        last.joints
    );
    // Gravity gradient pulls on the 5 kg boom with about 1e-10 N; the 0.05 N/m spring holds it
    // (a free boom slid out by 4.4 m in 0.25 rev).
    let ext = report.trajectory.series(|r| r.joints[2]);
    let reach = ext.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(reach < 1e-3, "the boom moved {reach} m");
}

#[test]
fn unknown_joint_names_are_errors_naming_the_expected_keys() {
    let mut s = scenario();
    s.initial.joints.insert("theta_deg".into(), 1.0.into());
    let err = registry().run(&s, &mut |_, _| {}).unwrap_err().to_string();
    assert!(
        err.contains("initial.joints.theta_deg") && err.contains("theta_p_deg"),
        "{err}"
    );
}

#[kane_runtime::kane_model(
    reference = rotating(axis = 3, rate = omega),
    root = floating(Bus, orientation = euler_parameters, angular = [w1, w2, w3], linear = [v1, v2, v3]),
    body(Bus, mass = 500.0, inertia = diag(200.0, 210.0, 190.0)),
    body(Payload, mass = 20.0, inertia = diag(1.0, 1.2, 0.8)),
    joint(spherical(Bus -> Payload, orientation = euler_parameters(p1, p2, p3, p4),
        angular = [x1, x2, x3], at = [0.0, 0.0, 1.0], to_child = [0.0, 0.0, 0.3])),
)]
struct Gimballed {
    omega: f64,
}

#[test]
fn a_spherical_joint_of_ones_own_model_has_scenario_keys() {
    let registry = Registry::with(&[model::<Gimballed>("gimballed")]).unwrap();
    let mut s = scenario();
    s.model.kind = "gimballed".into();
    s.model.params.clear();
    s.initial.joints.clear();
    s.initial.joints.insert(
        "Payload_euler_parameters".into(),
        JointValue::Numbers(vec![0.0, 0.0, 0.6, 0.9]),
    );
    let err = registry.run(&s, &mut |_, _| {}).unwrap_err().to_string();
    assert!(
        err.contains("initial.joints.Payload_euler_parameters") && err.contains("not unit"),
        "{err}"
    );
}

#[test]
fn the_program_runs_the_scenario_file_and_answers_derivative_requests() {
    let exe = env!("CARGO_BIN_EXE_my-kane");
    let out = std::env::temp_dir().join(format!("kane-template-{}", std::process::id()));
    let mut s = scenario();
    s.duration.revolutions = Some(0.01);
    let file = out.with_extension("json");
    std::fs::write(&file, s.to_json()).unwrap();
    let run = Command::new(exe)
        .args([
            "run",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--no-plots",
        ])
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    assert!(csv.lines().next().unwrap().contains("theta_p_deg"));

    let params = serde_json_params(&s);
    let request = format!(
        r#"{{"model": "spacecraft", "params": {params}, "t": 0, "reference": [0.8369, 0, 0, 0, 0, 0],
            "q": [0, 0, 0, 1, 0.1, -0.1, 0.2, 0, 0, 0], "u": [0, 0, 0.001, 0, 0, 0, 0, 0, 0]}}"#
    );
    let mut child = Command::new(exe)
        .arg("derivative")
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    use std::io::Write;
    child
        .stdin
        .take()
        .unwrap()
        .write_all(request.as_bytes())
        .unwrap();
    let answer = child.wait_with_output().unwrap();
    assert!(answer.status.success());
    let text = String::from_utf8(answer.stdout).unwrap();
    assert!(text.contains("\"udot\""), "{text}");
    std::fs::remove_dir_all(&out).ok();
    std::fs::remove_file(&file).ok();
}

/// The scenario's parameters as a JSON object.
fn serde_json_params(s: &Scenario) -> String {
    let items: Vec<String> = s
        .model
        .params
        .iter()
        .map(|(k, v)| format!("\"{k}\": {v}"))
        .collect();
    format!("{{{}}}", items.join(", "))
}
