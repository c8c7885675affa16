//! `kane sweep` end to end: shards merged equal the unsharded table byte for byte, a failing run
//! is a row with its error, and bad sweep files are errors naming the key.

use std::path::Path;

use super::common::Scratch;

/// Exit code, stdout and stderr of `kane args` (within the shared time limit).
fn kane(args: &[&str]) -> (i32, String, String) {
    let out = super::common::run(args);
    (out.code.unwrap_or(-1), out.stdout, out.stderr)
}

/// A scratch folder with a short base scenario (the rigid body of V.I) and a sweep file over it.
fn scratch(name: &str, sweep: &str) -> Scratch {
    scratch_over(name, "v1_rigid_az5000_perturbed", sweep)
}

/// The same over the repository's scenario `base`, cut to 0.01 revolutions.
fn scratch_over(name: &str, base: &str, sweep: &str) -> Scratch {
    let dir = Scratch::new(&format!("sweep-{name}"));
    let base = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../scenarios/{base}.json")),
    )
    .unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&base).unwrap();
    v["duration"] = serde_json::json!({"revolutions": 0.01});
    v["output"] = serde_json::json!({"interval_revolutions": 0.005});
    std::fs::write(dir.join("base.json"), v.to_string()).unwrap();
    std::fs::write(dir.join("sweep.json"), sweep).unwrap();
    dir
}

fn path(dir: &Path, name: &str) -> String {
    dir.join(name).display().to_string()
}

/// Runs `sweep` in a scratch folder: the folder, exit code, stdout, stderr and the table.
fn sweep_table(name: &str, sweep: &str) -> (Scratch, i32, String, String, String) {
    let dir = scratch(name, sweep);
    let table = path(&dir, "t.csv");
    let (code, out, err) = kane(&["sweep", &path(&dir, "sweep.json"), "--out", &table]);
    let text = std::fs::read_to_string(&table).unwrap_or_default();
    (dir, code, out, err, text)
}

#[test]
fn shards_merged_equal_the_unsharded_table_byte_for_byte() {
    let dir = scratch(
        "shards",
        r#"{"base": "base.json",
            "grid": {"reference.az_km": [500, 5000, 70000], "model.params.i3": [12.417, 13]},
            "random": {"samples": 2, "seed": 9,
                       "values": {"initial.orientation.euler_321_deg[0]": {"uniform": [-5, 5]}}}}"#,
    );
    let sweep = path(&dir, "sweep.json");
    let (code, out, err) = kane(&["sweep", &sweep, "--out", &path(&dir, "all.csv")]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("12 of 12 runs"), "{out}");
    let mut shards = Vec::new();
    for i in 1..=3 {
        let table = path(&dir, &format!("shard{i}.csv"));
        let shard = format!("{i}/3");
        let (code, _, err) = kane(&[
            "sweep", &sweep, "--out", &table, "--shard", &shard, "--jobs", "1",
        ]);
        assert_eq!(code, 0, "{err}");
        shards.push(table);
    }
    let merged = path(&dir, "merged.csv");
    let mut args = vec!["sweep", "merge"];
    args.extend(shards.iter().map(String::as_str));
    args.extend(["--out", &merged]);
    let (code, _, err) = kane(&args);
    assert_eq!(code, 0, "{err}");
    let all = std::fs::read_to_string(path(&dir, "all.csv")).unwrap();
    assert_eq!(all, std::fs::read_to_string(&merged).unwrap());
    assert_eq!(all.lines().count(), 13);
    assert!(all.lines().skip(1).all(|l| l.contains(",ok,")), "{all}");
    // A shard missing is an error, not a short table.
    let (code, _, err) = kane(&["sweep", "merge", &shards[0], &shards[2], "--out", &merged]);
    assert_eq!(code, 1);
    assert!(err.contains("run 1 is missing"), "{err}");
}

#[test]
fn a_failing_run_is_a_row_with_its_error() {
    // Az = 200 000 km is beyond the halo family: that run fails, the others do not.
    let (dir, code, out, err, text) = sweep_table(
        "failing",
        r#"{"base": "base.json", "grid": {"reference.az_km": [5000, 200000]}}"#,
    );
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("1 failed"), "{out}");
    let rows: Vec<&str> = text.lines().collect();
    assert!(rows[1].contains(",ok,"), "{}", rows[1]);
    assert!(
        rows[2].contains(",error,") && rows[2].contains("outside the family"),
        "{}",
        rows[2]
    );
    // The ok row's figures are its run's summary: the same scenario run alone gives them.
    let summary = run_alone(&dir, "base.json", "alone");
    let header = cells(rows[0]);
    let (ok, failed) = (cells(rows[1]), cells(rows[2]));
    assert!(ok.len() == header.len() && failed.len() == header.len());
    let cell =
        |row: &[String], name: &str| row[header.iter().position(|h| h == name).unwrap()].clone();
    let number = |key: &str| summary[key].as_f64().unwrap();
    let extreme = |angle: &str, k: usize| summary["extremes_deg"][angle][k].as_f64().unwrap();
    // Every figure column against its summary key (the rigid body's |delta| is 0 by the model:
    // its centre of mass rides the reference; the other figures are not).
    let figures: Vec<(&str, String)> = vec![
        ("stop", summary["stop"].as_str().unwrap().to_string()),
        ("final_time_s", format!("{:e}", number("final_time_s"))),
        ("max_delta_km", format!("{:e}", number("max_delta_km"))),
        ("theta_min_deg", format!("{:e}", extreme("theta", 0))),
        ("theta_max_deg", format!("{:e}", extreme("theta", 1))),
        ("zeta_min_deg", format!("{:e}", extreme("zeta", 0))),
        ("zeta_max_deg", format!("{:e}", extreme("zeta", 1))),
        (
            "max_euler_norm_error",
            format!("{:e}", number("max_euler_norm_error")),
        ),
        (
            "max_reference_jacobi_drift",
            format!("{:e}", number("max_reference_jacobi_drift")),
        ),
        (
            "max_coupled_jacobi_relative_drift",
            format!("{:e}", number("max_coupled_jacobi_relative_drift")),
        ),
        (
            "max_spacecraft_jacobi_drift_j",
            format!("{:e}", number("max_spacecraft_jacobi_drift_j")),
        ),
        ("accepted_steps", summary["accepted_steps"].to_string()),
        ("rejected_steps", summary["rejected_steps"].to_string()),
        ("rhs_evaluations", summary["rhs_evaluations"].to_string()),
        (
            "rectifications",
            summary["rectifications_s"]
                .as_array()
                .unwrap()
                .len()
                .to_string(),
        ),
    ];
    assert_eq!(
        figures.len(),
        header.len() - header.iter().position(|h| h == "stop").unwrap()
    );
    for (name, want) in &figures {
        let got = cell(&ok, name);
        // Numbers compared as doubles: the table writes scientific form (`5e3`), the summary
        // plain decimals (`5000.0`).
        let same = match (got.parse::<f64>(), want.parse::<f64>()) {
            (Ok(a), Ok(b)) => a.to_bits() == b.to_bits(),
            _ => &got == want,
        };
        assert!(same, "{name}: table {got}, summary {want}");
        assert_eq!(cell(&failed, name), "", "{name} of the failed run");
    }
}

#[test]
fn the_table_has_the_range_of_every_joint() {
    // The stacked rods: the rotor's angle beta, at two spin rates.
    let dir = scratch_over(
        "joints",
        "v2_rods_az5000_nutation5_spin0p1",
        r#"{"base": "base.json", "grid": {"initial.joints.u4_rad_s": [0.1, -2]}}"#,
    );
    let table = path(&dir, "t.csv");
    let (code, _, err) = kane(&["sweep", &path(&dir, "sweep.json"), "--out", &table]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&table).unwrap();
    let rows: Vec<Vec<String>> = text.lines().map(cells).collect();
    let column = |name: &str| rows[0].iter().position(|h| h == name).unwrap();
    let (lo, hi) = (column("beta_min_deg"), column("beta_max_deg"));
    assert_eq!(hi + 1, rows[0].len(), "the joint ranges come last");
    // The second run alone: its range against its own trajectory.csv's beta column.
    let mut base: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("base.json")).unwrap()).unwrap();
    base["initial"]["joints"]["u4_rad_s"] = serde_json::json!(-2);
    std::fs::write(dir.join("second.json"), base.to_string()).unwrap();
    let summary = run_alone(&dir, "second.json", "second");
    let trajectory = std::fs::read_to_string(dir.join("second/trajectory.csv")).unwrap();
    let header = cells(trajectory.lines().next().unwrap());
    let beta = header.iter().position(|h| h == "beta_deg").unwrap();
    let values: Vec<f64> = trajectory
        .lines()
        .skip(1)
        .map(|l| cells(l)[beta].parse().unwrap())
        .collect();
    let (min, max) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    // Spun backwards from 0 deg: it only falls (about -1.2e6 deg in 0.01 rev).
    assert!(max == 0.0 && min < -1e6, "beta in [{min}, {max}]");
    let read = |i: usize| rows[2][i].parse::<f64>().unwrap();
    // The table's exact double against the trajectory's 13 digits.
    assert!(
        (read(lo) - min).abs() <= 1e-12 * min.abs(),
        "{} against {min}",
        read(lo)
    );
    assert_eq!(read(hi), max);
    // And against the run's summary, exactly.
    let range = &summary["joint_extremes"]["beta_deg"];
    assert_eq!(read(lo), range[0].as_f64().unwrap());
    assert_eq!(read(hi), range[1].as_f64().unwrap());
    // The first run spins forwards: beta only rises.
    assert!(
        rows[1][lo].parse::<f64>().unwrap() == 0.0 && rows[1][hi].parse::<f64>().unwrap() > 0.0
    );
}

/// Runs the scenario `file` of `dir` on its own into `dir/out` and returns its summary.json.
fn run_alone(dir: &Path, file: &str, out: &str) -> serde_json::Value {
    let (code, _, err) = kane(&[
        "run",
        &path(dir, file),
        "--out",
        &path(dir, out),
        "--no-plots",
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(dir.join(out).join("summary.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// The cells of a CSV line, quoted fields (`"a, b"`, `""` for a quote) read whole.
fn cells(line: &str) -> Vec<String> {
    let (mut out, mut cell, mut quoted) = (Vec::new(), String::new(), false);
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cell.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cell)),
            _ => cell.push(c),
        }
    }
    out.push(cell);
    out
}

#[test]
fn a_run_stopped_by_a_guard_is_partial_and_a_sweep_of_failures_is_an_error() {
    // A step budget of 5 stops the first run early: `partial`, with the stop and the figures
    // of what was integrated.
    let (dir, code, out, err, text) = sweep_table(
        "partial",
        r#"{"base": "base.json", "grid": {"tolerances.max_steps": [5, 50000000]}}"#,
    );
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("1 stopped early, 0 failed"), "{out}");
    let rows: Vec<&str> = text.lines().collect();
    assert!(rows[1].contains(",partial,"), "{}", rows[1]);
    assert!(rows[1].contains("step budget"), "{}", rows[1]);
    assert!(rows[2].contains(",ok,"), "{}", rows[2]);
    // A mass of no body fails every run: each is a row, and the sweep exits non-zero.
    std::fs::write(
        dir.join("massless.json"),
        r#"{"base": "base.json", "grid": {"model.params.m": [0, -1]}}"#,
    )
    .unwrap();
    let table = path(&dir, "t.csv");
    let (code, _, err) = kane(&["sweep", &path(&dir, "massless.json"), "--out", &table]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("every one of the 2 runs failed"), "{err}");
    assert!(err.contains("mass"), "{err}");
    let text = std::fs::read_to_string(&table).unwrap();
    let failed = text.lines().skip(1).filter(|l| l.contains(",error,"));
    assert_eq!(failed.count(), 2, "{text}");
}

#[test]
fn byte_order_marks_are_accepted_in_sweep_and_base_files() {
    let dir = scratch(
        "bom",
        r#"{"base": "base.json", "grid": {"model.params.m": [100]}}"#,
    );
    for name in ["base.json", "sweep.json"] {
        let text = std::fs::read_to_string(dir.join(name)).unwrap();
        std::fs::write(dir.join(name), format!("\u{feff}{text}")).unwrap();
    }
    let table = path(&dir, "t.csv");
    let (code, _, err) = kane(&["sweep", &path(&dir, "sweep.json"), "--out", &table]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read_to_string(&table).unwrap().lines().count(), 2);
}

#[test]
fn bad_sweep_files_name_the_key() {
    for (sweep, want) in [
        (
            r#"{"base": "base.json", "grid": {"reference.az_km": []}}"#,
            "grid.reference.az_km",
        ),
        (
            r#"{"base": "base.json", "grid": {"reference.az_kn": [1]}}"#,
            "az_kn",
        ),
        (
            r#"{"base": "base.json", "grid": {"model.kind.x": [1]}}"#,
            "model.kind.x",
        ),
        (r#"{"base": "base.json", "gird": {}}"#, "gird"),
        // A path the scenario format does not have: named by key, with no line and column,
        // which would point into the scenario the sweep built, not into any file.
        (
            r#"{"base": "base.json", "grid": {"modle.params.m": [1, 2]}}"#,
            "run 0's scenario (the base with the sweep's values): key `modle`: unknown field `modle`, expected one of",
        ),
        (
            r#"{"base": "base.json", "grid": {"model.params.m": 0.5}}"#,
            "key `grid.model.params.m`: invalid type",
        ),
        (r#"{"base": "nothere.json"}"#, "nothere.json"),
        // A parameter the model does not have: before any run, with the nearest name.
        (
            r#"{"base": "base.json", "grid": {"model.params.i4": [1, 2]}}"#,
            "model `rigid_body` has no parameter `i4`",
        ),
        (
            r#"{"base": "base.json", "random": {"samples": 1, "seed": 1, "values": {"model.params.m": {"normal": [1, -1]}}}}"#,
            "standard deviation",
        ),
    ] {
        let dir = scratch("bad", sweep);
        let (code, _, err) = kane(&[
            "sweep",
            &path(&dir, "sweep.json"),
            "--out",
            &path(&dir, "t.csv"),
        ]);
        assert_eq!(code, 1, "{sweep}");
        assert!(
            err.starts_with("error: ") && err.contains(want),
            "{want}: {err}"
        );
        assert!(!err.contains("run 0's scenario") || !err.contains("column"), "{err}");
    }
    let (code, _, err) = kane(&["sweep", "x.json", "--out", "t.csv", "--shard", "4/3"]);
    assert_eq!(code, 2, "clap rejects a bad shard: {err}");
}
