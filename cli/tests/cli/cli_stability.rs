//! `kane stability`: output shape, the physics it must show, and error exits.

use super::common::{run, scenario_json, scratch, write_scenario};

/// c2 = (1 - mu)/d^3 + mu/r^3 at L1 (nondimensional), from the collinear-point quintic solved
/// here by Newton's method: gamma^5 - (3 - mu) gamma^4 + (3 - 2 mu) gamma^3 - mu gamma^2
/// + 2 mu gamma - mu = 0 (distance from the Moon).
fn c2_l1() -> f64 {
    let mu = 0.012150585609624;
    let p = |g: f64| {
        g.powi(5) - (3.0 - mu) * g.powi(4) + (3.0 - 2.0 * mu) * g.powi(3) - mu * g * g
            + 2.0 * mu * g
            - mu
    };
    let mut g = (mu / 3.0).cbrt();
    for _ in 0..50 {
        let h = 1e-7;
        g -= p(g) / ((p(g + h) - p(g - h)) / (2.0 * h));
    }
    (1.0 - mu) / (1.0 - g).powi(3) + mu / g.powi(3)
}

#[test]
fn equilibrium_json_gives_the_gravity_gradient_pitch_frequency() {
    let out = run(&["stability", "equilibrium", "--point", "L1", "--json"]);
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    let v: serde_json::Value = serde_json::from_str(&out.stdout).unwrap();
    assert_eq!(v["stable"], true);
    assert_eq!(v["a"].as_array().unwrap().len(), 13);
    assert_eq!(v["b"].as_array().unwrap()[0].as_array().unwrap().len(), 6);
    // Pitch: theta3'' = -3 c2 Omega^2 (I2 - I1)/I3 theta3 for the V.I body.
    let t_star = (384_400.0f64.powi(3) / 403_503.241_866).sqrt();
    let expected = (3.0 * c2_l1() * (11.333 - 7.083) / 12.417).sqrt() / t_star;
    let pitch = v["pitch"]["eigenvalues_per_s"].as_array().unwrap();
    assert_eq!(pitch.len(), 2);
    for e in pitch {
        let im = e[1].as_f64().unwrap().abs();
        assert!(
            (im - expected).abs() < 1e-9 * expected,
            "{im} vs {expected}"
        );
        assert!(e[0].as_f64().unwrap().abs() < 1e-12 * expected);
    }
}

#[test]
fn an_unstable_body_is_reported_unstable() {
    // Largest inertia along the Earth-Moon line: pitch and roll-yaw both unstable.
    let out = run(&[
        "stability",
        "equilibrium",
        "--point",
        "L2",
        "--inertia",
        "20,12,10",
    ]);
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    assert!(out.stdout.contains("pitch: unstable"), "{}", out.stdout);
    assert!(out.stdout.contains("roll-yaw: unstable"), "{}", out.stdout);
    assert!(out.stdout.contains("attitude: unstable"), "{}", out.stdout);
}

/// The attitude eigenvalues of `kane stability equilibrium ... --json` (1/s), sorted.
fn eigenvalues(args: &[&str]) -> Vec<(f64, f64)> {
    let out = run(args);
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    let v: serde_json::Value = serde_json::from_str(&out.stdout).unwrap();
    let mut e: Vec<(f64, f64)> = v["attitude"]["eigenvalues_per_s"]
        .as_array()
        .unwrap()
        .iter()
        .map(|z| (z[0].as_f64().unwrap(), z[1].as_f64().unwrap()))
        .collect();
    e.sort_by(|a, b| a.1.total_cmp(&b.1));
    e
}

/// `kane stability equilibrium --point L1 --scenario path` and `more`.
fn at_rest(path: &str, more: &[&str]) -> super::common::Outcome {
    let mut args = vec![
        "stability",
        "equilibrium",
        "--point",
        "L1",
        "--scenario",
        path,
    ];
    args.extend(more);
    run(&args)
}

#[test]
fn a_scenarios_spacecraft_is_linearized_at_rest() {
    let dir = scratch("stability-scenario");
    // The V.I body's scenario gives the eigenvalues of `--inertia` with its inertias (the same
    // computation through the registry: to the last bits).
    let rigid = write_scenario(&dir, "rigid", &scenario_json("v1_rigid_az5000_unperturbed"));
    let by_file = eigenvalues(&[
        "stability",
        "equilibrium",
        "--point",
        "L1",
        "--scenario",
        &rigid,
        "--json",
    ]);
    let by_inertia = eigenvalues(&["stability", "equilibrium", "--point", "L1", "--json"]);
    assert_eq!(by_file.len(), 6);
    let scale = by_inertia.iter().map(|z| z.1.abs()).fold(0.0, f64::max);
    for (a, b) in by_file.iter().zip(&by_inertia) {
        assert!(
            (a.0 - b.0).abs() < 1e-12 * scale && (a.1 - b.1).abs() < 1e-12 * scale,
            "{a:?} vs {b:?}"
        );
    }
    // The V.II rods aligned (the help's example): unstable at rest, stable with the rotor
    // spinning (beta left out: 7 attitude slots, theta, omega and beta').
    let mut rods = scenario_json("v2_rods_az5000_spin10");
    let spinning = write_scenario(&dir, "spinning", &rods);
    let out = at_rest(&spinning, &[]);
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    assert!(
        out.stdout.contains("spinning steadily: beta")
            && out.stdout.contains("the root held at O: stable"),
        "{}",
        out.stdout
    );
    // One line per eigenvalue (each ends with its value in units of Omega; the file's path
    // on the first line may hold any text).
    let lines = out.stdout.lines().filter(|l| l.ends_with("Omega)")).count();
    assert_eq!(lines, 7, "{}", out.stdout);
    rods["initial"]["joints"]["u4_rad_s"] = serde_json::json!(0.0);
    let still = write_scenario(&dir, "still", &rods);
    let out = at_rest(&still, &[]);
    assert!(
        out.stdout.contains("the root held at O: unstable"),
        "{}",
        out.stdout
    );
    // Not equilibria: the perturbed body, named by the rate farthest from rest, with the hint;
    // the rotor 1 cm off its axis, whose motion depends on its angle, named.
    let error = |name: &str| {
        let path = write_scenario(&dir, name, &scenario_json(name));
        let out = at_rest(&path, &[]);
        assert_eq!(out.code, Some(1), "{name}: {out:?}");
        out.error_line().to_string()
    };
    let line = error("v1_rigid_az5000_perturbed");
    assert!(
        line.contains("not an equilibrium: its rate of change farthest from rest is u")
            && line.contains("--find-rest"),
        "{line}"
    );
    let line = error("speed_rotor_offset_10rad_s");
    assert!(
        line.contains("`beta`") && line.contains("depends on it"),
        "{line}"
    );
    let out = at_rest(&rigid, &["--inertia", "1,2,2"]);
    assert_eq!(out.code, Some(2), "one body or the other: {}", out.stderr);
}

#[test]
fn the_rest_is_found_from_the_scenarios_attitude() {
    let dir = scratch("stability-rest");
    // The wheel spacecraft 39 deg off `a`, its controller taken out: Newton's method finds a
    // rest (tests/tests/physics/stability.rs checks it against the whole spacecraft's principal
    // axes) and the linearization there.
    let mut wheels = scenario_json("wheels_slew_az5000");
    wheels["environment"]["loads"] = serde_json::json!([]);
    let free = write_scenario(&dir, "free", &wheels);
    let args = |path: &str| at_rest(path, &["--find-rest", "--json"]);
    let out = args(&free);
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    let v: serde_json::Value = serde_json::from_str(&out.stdout).unwrap();
    let rest = &v["rest"];
    for joint in ["a1_deg", "a2_deg", "a3_deg"] {
        assert!(rest["joints"][joint].is_number(), "{joint}: {rest}");
    }
    // From 39 deg off it walks to the rest nearby, a few hundredths of a degree from `a`.
    let angles: Vec<f64> =
        serde_json::from_value(rest["orientation_euler_321_deg"].clone()).unwrap();
    assert!(angles.iter().all(|a| a.abs() < 0.1), "{angles:?}");
    assert_eq!(v["stable"], true);
    // With its PD law holding the target the wheels spin up against the gravity gradient: no
    // rest, one error line.
    let held = write_scenario(&dir, "held", &scenario_json("wheels_slew_az5000"));
    let out = args(&held);
    assert_eq!(out.code, Some(1), "{out:?}");
    assert!(out.error_line().contains("no rest found"), "{}", out.stderr);
    let out = run(&["stability", "equilibrium", "--point", "L1", "--find-rest"]);
    assert_eq!(
        out.code,
        Some(2),
        "--find-rest needs --scenario: {}",
        out.stderr
    );
    // The gimballed payload, its payload on a spherical joint charted as the root is: at rest
    // aligned it is unstable (+-3.86 +-0.76i Omega); given its turning payload, no rest; with
    // a sail, not the natural point's rest.
    let mut gimballed = scenario_json("gimballed_payload_az5000");
    let turning = write_scenario(&dir, "turning", &gimballed);
    let out = at_rest(&turning, &["--find-rest"]);
    assert!(out.error_line().contains("speed `x1`"), "{}", out.stderr);
    gimballed["initial"]["joints"]
        .as_object_mut()
        .unwrap()
        .remove("P_rad_s");
    let resting = write_scenario(&dir, "resting", &gimballed);
    let out = args(&resting);
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    let v: serde_json::Value = serde_json::from_str(&out.stdout).unwrap();
    assert_eq!(v["stable"], false);
    let omega = 1.0 / (384_400e3f64.powi(3) / 403_503.241_866e9).sqrt();
    let largest = &v["attitude"]["eigenvalues_per_s"][0];
    let (re, im) = (
        largest[0].as_f64().unwrap() / omega,
        largest[1].as_f64().unwrap() / omega,
    );
    assert!(
        (re.abs() - 3.86009).abs() < 1e-4 && (im.abs() - 0.76415).abs() < 1e-4,
        "{re} {im}"
    );
    // The rods 5 deg off, spinning: back to the aligned rest in a few steps (a rotor row of
    // rounding, equilibrated, once sent the step 85 deg away).
    let nutated = write_scenario(
        &dir,
        "nutated",
        &scenario_json("v2_rods_az5000_nutation5_spin10"),
    );
    let out = args(&nutated);
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    let v: serde_json::Value = serde_json::from_str(&out.stdout).unwrap();
    assert!(
        v["rest"]["newton_steps"].as_u64().unwrap() <= 5,
        "{}",
        v["rest"]
    );
    let angles: Vec<f64> =
        serde_json::from_value(v["rest"]["orientation_euler_321_deg"].clone()).unwrap();
    assert!(angles.iter().all(|a| a.abs() < 1e-6), "{angles:?}");
    gimballed["environment"]["sail"] = serde_json::json!({"ac": 0.01});
    let sailing = write_scenario(&dir, "sailing", &gimballed);
    let out = at_rest(&sailing, &[]);
    assert!(
        out.error_line().contains("environment.sail"),
        "{}",
        out.stderr
    );
}

#[test]
fn map_writes_its_table_and_plot() {
    let dir = scratch("stability-map");
    let (csv, png) = (dir.join("map.csv"), dir.join("map.png"));
    let out = run(&[
        "stability",
        "map",
        "--point",
        "L1",
        "--cells",
        "20",
        "--csv",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    let table = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<Vec<&str>> = table
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 400);
    // Pitch stability is exactly k2 > k1 (I2 > I1).
    for r in &rows {
        let (k1, k2): (f64, f64) = (r[0].parse().unwrap(), r[1].parse().unwrap());
        if (k2 - k1).abs() > 1e-9 {
            assert_eq!(r[5] == "true", k2 > k1, "pitch at ({k1}, {k2})");
        }
    }
    let stable = rows.iter().filter(|r| r[7] == "true").count();
    assert!(stable > 40 && stable < 200, "{stable} stable cells");
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
}

#[test]
fn family_writes_members_with_symplectic_multipliers() {
    let dir = scratch("stability-family");
    let (csv, png) = (dir.join("f.csv"), dir.join("f.png"));
    let out = run(&[
        "stability",
        "family",
        "--point",
        "L1",
        "--az-km",
        "500..2000",
        "--members",
        "2",
        "--pitch-rate",
        "0,4.8",
        "--csv",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    let table = std::fs::read_to_string(&csv).unwrap();
    let mut lines = table.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 4);
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    // From rest: one turn per period relative to a, one unstable multiplier; from 4.8 Omega:
    // two turns, every multiplier on the unit circle (README).
    for r in &rows {
        let expected = if r[col("branch")] == 0.0 { 1.0 } else { 0.0 };
        assert_eq!(r[col("unstable_multipliers")], expected, "{r:?}");
    }
    for r in &rows {
        // Unit Euler parameters, residual below the shooting tolerance.
        let n: f64 = (0..4).map(|k| r[col("e1") + k].powi(2)).sum::<f64>().sqrt();
        assert!((n - 1.0).abs() < 1e-12);
        assert!(r[col("residual")] < 1e-9);
        // The multipliers of a Hamiltonian flow: product 1.
        let m1 = col("multiplier1_re");
        let (mut re, mut im) = (1.0f64, 0.0f64);
        for k in 0..6 {
            let (a, b) = (r[m1 + 2 * k], r[m1 + 2 * k + 1]);
            (re, im) = (re * a - im * b, re * b + im * a);
        }
        assert!(
            (re - 1.0).abs() < 1e-8 && im.abs() < 1e-8,
            "product {re} {im}"
        );
        assert!(r[col("stability_index")] >= 1.0);
    }
    assert_eq!(rows[0][col("az_km")], 500.0);
    assert_eq!(rows[2][col("pitch_rate_guess")], 4.8);
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
}

#[test]
fn bad_input_is_one_error_line_and_nothing_written() {
    let dir = scratch("stability-errors");
    let csv = dir.join("x.csv");
    let c = csv.to_str().unwrap();
    let txt = dir.join("x.txt");
    for (args, code) in [
        (vec!["stability", "equilibrium", "--point", "L4"], 1),
        (vec!["stability", "equilibrium", "--point", "L7"], 2),
        (
            vec![
                "stability",
                "equilibrium",
                "--point",
                "L1",
                "--inertia",
                "1,2,5",
            ],
            2,
        ),
        (
            vec![
                "stability",
                "equilibrium",
                "--point",
                "L1",
                "--inertia",
                "1,2",
            ],
            2,
        ),
        (
            vec![
                "stability",
                "map",
                "--point",
                "L1",
                "--cells",
                "0",
                "--csv",
                c,
            ],
            1,
        ),
        (
            vec!["stability", "map", "--point", "L1", "--csv", c, "--plot", c],
            1,
        ),
        (
            vec![
                "stability",
                "map",
                "--point",
                "L1",
                "--plot",
                txt.to_str().unwrap(),
            ],
            1,
        ),
        (
            vec![
                "stability",
                "family",
                "--az-km",
                "500..600",
                "--members",
                "0",
                "--csv",
                c,
            ],
            1,
        ),
        (
            vec![
                "stability",
                "family",
                "--az-km",
                "500..600",
                "--periods",
                "0",
                "--csv",
                c,
            ],
            1,
        ),
        (
            vec!["stability", "family", "--az-km", "500..500000", "--csv", c],
            1,
        ),
        (
            vec![
                "stability",
                "family",
                "--az-km",
                "500..600",
                "--pitch-rate",
                "1e9",
                "--csv",
                c,
            ],
            1,
        ),
        (
            vec![
                "stability",
                "family",
                "--az-km",
                "500..600",
                "--pitch-rate",
                "x",
                "--csv",
                c,
            ],
            2,
        ),
    ] {
        let out = run(&args);
        assert_eq!(out.code, Some(code), "{args:?}: {}", out.stderr);
        if code == 1 {
            let line = out.error_line();
            assert!(line.len() > 20, "{args:?}: {line}");
        }
        assert!(!csv.exists() && !txt.exists(), "{args:?} wrote a file");
    }
}

#[test]
fn help_has_examples() {
    for sub in ["equilibrium", "map", "family"] {
        let out = run(&["stability", sub, "--help"]);
        assert_eq!(out.code, Some(0));
        let text = &out.stdout;
        assert!(
            text.contains("Example:\n  kane stability")
                || text.contains("Examples:\n  kane stability"),
            "{sub}"
        );
    }
}

#[test]
fn a_branch_without_a_first_member_is_reported_and_the_others_written() {
    let dir = scratch("stability-branches");
    let csv = dir.join("b.csv");
    let c = csv.to_str().unwrap();
    // About the L2 halo of 500 km, Newton from rest does not converge; from 4.8 Omega it does.
    let base = [
        "stability",
        "family",
        "--point",
        "L2",
        "--az-km",
        "500..500",
    ];
    let only_rest = [
        &base[..],
        &["--members", "1", "--pitch-rate", "0", "--csv", c],
    ]
    .concat();
    let out = run(&only_rest);
    assert_eq!(out.code, Some(1), "{}", out.stderr);
    assert!(out
        .error_line()
        .contains("--pitch-rate 0 has no first member"));
    assert!(!csv.exists());
    let both = [
        &base[..],
        &["--members", "1", "--pitch-rate", "0,4.8", "--csv", c],
    ]
    .concat();
    let out = run(&both);
    assert_eq!(out.code, Some(3), "{}", out.stderr);
    assert!(out
        .error_line()
        .contains("--pitch-rate 0 has no first member"));
    let table = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<&str> = table.lines().skip(1).collect();
    assert_eq!(rows.len(), 1);
    assert!(rows[0].starts_with("0,4.8,0,500,"), "{}", rows[0]);
}
