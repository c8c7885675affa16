//! Sweeps: a family of scenarios from one base file, over a grid and a random sample of any
//! scenario values, run in parallel and collected in one table with a row per run.
//!
//! A sweep file:
//!
//! ```json
//! {
//!   "base": "v2_rods_az5000_nutation5.json",
//!   "grid": {"reference.az_km": [500, 5000, 10000], "initial.joints.u4_rad_s": [0, 10]},
//!   "random": {"samples": 20, "seed": 7,
//!              "values": {"initial.orientation.euler_323_deg[1]": {"uniform": [0, 10]},
//!                         "model.params.m_r": {"normal": [100, 5]}}}
//! }
//! ```
//!
//! The runs are the grid's Cartesian product (first key slowest) times the random samples
//! (none: one run per grid point). Run k's random values come from a generator seeded by the
//! seed and k alone, so any subset of the runs (a shard) gives the same rows as the whole sweep.
//! `base` is relative to the sweep file. A path is a dotted key into the scenario's JSON, with
//! `[i]` for an element of an array that the base file has; a missing key is created, so
//! defaults can be varied.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;
use serde_json::Value;

use crate::error::{parse_json, Error};
use crate::registry::Registry;
use crate::scenario::Scenario;
use crate::simulation::Summary;
use crate::validate::finite;

/// Most runs one sweep may hold (a bound, so a typo cannot start a year of computing).
pub const MAX_RUNS: usize = 1_000_000;

/// A sweep file as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// The base scenario file, relative to the sweep file.
    pub base: String,
    /// Values to take in every combination, by path.
    #[serde(default)]
    pub grid: BTreeMap<String, Vec<f64>>,
    /// Random values, by path.
    #[serde(default)]
    pub random: Option<RandomSpec>,
}

/// A Monte Carlo sample.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomSpec {
    /// Samples per grid point.
    pub samples: usize,
    /// The generator's seed.
    pub seed: u64,
    /// Distributions by path.
    pub values: BTreeMap<String, Distribution>,
}

/// A distribution of one value.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Distribution {
    /// Uniform on [low, high].
    Uniform([f64; 2]),
    /// Normal with [mean, standard deviation].
    Normal([f64; 2]),
}

/// A checked sweep: the base scenario as JSON and the values of every run.
#[derive(Debug, Clone)]
pub struct Sweep {
    base: Value,
    grid: Vec<(String, Vec<f64>)>,
    random: Vec<(String, Distribution)>,
    samples: usize,
    seed: u64,
}

/// splitmix64 (Steele, Lea and Flood 2014): a small, well-mixed generator; one per run.
struct SplitMix(u64);

impl SplitMix {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform on [0, 1) with 53 random bits.
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    fn draw(&mut self, d: Distribution) -> f64 {
        match d {
            Distribution::Uniform([lo, hi]) => lo + (hi - lo) * self.unit(),
            Distribution::Normal([mean, sd]) => {
                // Box-Muller; 1 - unit() is in (0, 1], so the logarithm is finite.
                let (u1, u2) = (1.0 - self.unit(), self.unit());
                mean + sd * (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
            }
        }
    }
}

/// One segment of a path: a key or an array index.
enum Segment<'a> {
    Key(&'a str),
    Index(usize),
}

fn segments(path: &str) -> Result<Vec<Segment<'_>>, Error> {
    let bad = |why: &str| Error::key(path, format!("not a scenario path: {why}"));
    let mut out = Vec::new();
    for part in path.split('.') {
        let (key, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if key.is_empty() {
            return Err(bad("empty key"));
        }
        out.push(Segment::Key(key));
        while !rest.is_empty() {
            let close = rest.find(']').ok_or_else(|| bad("unclosed ["))?;
            let index = rest[1..close]
                .parse()
                .map_err(|_| bad("an index must be a whole number"))?;
            out.push(Segment::Index(index));
            rest = &rest[close + 1..];
            if !rest.is_empty() && !rest.starts_with('[') {
                return Err(bad("text after ]"));
            }
        }
    }
    Ok(out)
}

/// Sets the value at `path` in `doc`, creating missing object keys.
fn set(doc: &mut Value, path: &str, value: f64) -> Result<(), Error> {
    let mut at = doc;
    for seg in segments(path)? {
        at = match seg {
            Segment::Key(k) => match at {
                Value::Object(map) => map.entry(k).or_insert(Value::Object(Default::default())),
                _ => {
                    return Err(Error::key(
                        path,
                        format!("`{k}` is inside a value that is not an object"),
                    ))
                }
            },
            Segment::Index(i) => match at {
                Value::Array(items) if i < items.len() => &mut items[i],
                _ => return Err(Error::key(path, format!("no element [{i}] here"))),
            },
        };
    }
    *at = json_number(value).ok_or_else(|| Error::key(path, "not a finite number"))?;
    Ok(())
}

/// `value` as a JSON number: a whole number within f64's exact integers as an integer, so
/// that whole-number keys (`tolerances.max_steps`, seeds) accept it, any other finite value
/// as a float (which every real-valued key accepts either way).
fn json_number(value: f64) -> Option<Value> {
    const EXACT: f64 = 9_007_199_254_740_992.0; // 2^53
    if value.fract() == 0.0 && value.abs() <= EXACT {
        Some(Value::from(value as i64))
    } else {
        serde_json::Number::from_f64(value).map(Value::Number)
    }
}

impl Sweep {
    /// Reads a sweep file and its base scenario.
    pub fn load(path: &Path) -> Result<Sweep, Error> {
        let read = |p: &Path| {
            std::fs::read_to_string(p).map_err(|source| Error::Read {
                path: p.display().to_string(),
                source,
            })
        };
        let spec: SweepSpec = parse_json(&read(path)?, &format!("sweep file {}", path.display()))?;
        let base_path = path.parent().unwrap_or(Path::new(".")).join(&spec.base);
        let base_text = read(&base_path)?;
        Scenario::from_json(&base_text).map_err(|e| e.in_file(&base_path))?;
        let base: Value = parse_json(
            &base_text,
            &format!("scenario file {}", base_path.display()),
        )?;
        Sweep::new(base, spec).map_err(|e| e.in_file(path))
    }

    /// A sweep over `base` (a scenario as JSON).
    pub fn new(base: Value, spec: SweepSpec) -> Result<Sweep, Error> {
        for (path, values) in &spec.grid {
            if values.is_empty() {
                return Err(Error::key(
                    &format!("grid.{path}"),
                    "needs at least one value",
                ));
            }
            for v in values {
                finite(&format!("grid.{path}"), *v)?;
            }
        }
        let (samples, seed, random) = match spec.random {
            Some(r) => {
                if r.samples == 0 || r.values.is_empty() {
                    return Err(Error::key(
                        "random",
                        "needs samples >= 1 and at least one value",
                    ));
                }
                for (path, d) in &r.values {
                    let key = format!("random.values.{path}");
                    let (Distribution::Uniform([a, b]) | Distribution::Normal([a, b])) = *d;
                    finite(&key, a)?;
                    finite(&key, b)?;
                    if matches!(d, Distribution::Normal(_)) && b < 0.0 {
                        return Err(Error::key(
                            &key,
                            "the standard deviation must not be negative",
                        ));
                    }
                }
                (r.samples, r.seed, r.values.into_iter().collect())
            }
            None => (1, 0, Vec::new()),
        };
        let sweep = Sweep {
            base,
            grid: spec.grid.into_iter().collect(),
            random,
            samples,
            seed,
        };
        let runs = sweep.grid_points().checked_mul(samples);
        match runs {
            Some(n) if n <= MAX_RUNS => {}
            _ => {
                return Err(Error::Argument(format!(
                    "the sweep has more than {MAX_RUNS} runs; split it into several sweeps"
                )))
            }
        }
        // Every path must lead to a valid scenario.
        sweep.scenario(0)?;
        Ok(sweep)
    }

    fn grid_points(&self) -> usize {
        self.grid
            .iter()
            .try_fold(1usize, |n, (_, v)| n.checked_mul(v.len()))
            .unwrap_or(usize::MAX)
    }

    /// Number of runs.
    pub fn len(&self) -> usize {
        self.grid_points() * self.samples
    }

    /// Whether the sweep has no runs (never: a checked sweep has at least one).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The varied paths, grid first, as table columns.
    pub fn paths(&self) -> Vec<&str> {
        self.grid
            .iter()
            .map(|(p, _)| p.as_str())
            .chain(self.random.iter().map(|(p, _)| p.as_str()))
            .collect()
    }

    /// The varied values of run `k`, in the order of [`Self::paths`].
    pub fn values(&self, k: usize) -> Vec<f64> {
        let mut point = k / self.samples;
        let mut grid = vec![0.0; self.grid.len()];
        for (slot, (_, values)) in grid.iter_mut().zip(&self.grid).rev() {
            *slot = values[point % values.len()];
            point /= values.len();
        }
        let mut rng = SplitMix(self.seed ^ (k as u64).wrapping_mul(0xd1b5_4a32_d192_ed03));
        grid.extend(self.random.iter().map(|(_, d)| rng.draw(*d)));
        grid
    }

    /// The scenario of run `k`.
    pub fn scenario(&self, k: usize) -> Result<Scenario, Error> {
        let mut doc = self.base.clone();
        for (path, v) in self.paths().into_iter().zip(self.values(k)) {
            set(&mut doc, path, v)?;
        }
        Scenario::from_value(
            doc,
            &format!("run {k}'s scenario (the base with the sweep's values)"),
        )
    }
}

/// The runs of shard `index` (1-based) of `count`: every run k with k mod count = index - 1.
pub fn shard(runs: usize, index: usize, count: usize) -> Vec<usize> {
    (0..runs).filter(|k| k % count == index - 1).collect()
}

/// A CSV field: quoted when it holds a comma, a quote or a line break.
fn field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// A number of the table: the shortest decimal that reads back as the same double (`2e0`,
/// `1.2417e1`), in scientific form so that tiny and huge figures stay short.
fn number(x: f64) -> String {
    format!("{x:e}")
}

/// The summary figures of a run, as table columns.
const FIGURES: [&str; 15] = [
    "stop",
    "final_time_s",
    "max_delta_km",
    "theta_min_deg",
    "theta_max_deg",
    "zeta_min_deg",
    "zeta_max_deg",
    "max_euler_norm_error",
    "max_reference_jacobi_drift",
    "max_coupled_jacobi_relative_drift",
    "max_spacecraft_jacobi_drift_j",
    "accepted_steps",
    "rejected_steps",
    "rhs_evaluations",
    "rectifications",
];

fn figures(s: &Summary) -> [String; 15] {
    [
        field(&s.stop),
        number(s.final_time_s),
        number(s.max_delta_km),
        number(s.extremes_deg.theta[0]),
        number(s.extremes_deg.theta[1]),
        number(s.extremes_deg.zeta[0]),
        number(s.extremes_deg.zeta[1]),
        number(s.max_euler_norm_error),
        s.max_reference_jacobi_drift.map_or(String::new(), number),
        s.max_coupled_jacobi_relative_drift
            .map_or(String::new(), number),
        s.max_spacecraft_jacobi_drift_j
            .map_or(String::new(), number),
        s.accepted_steps.to_string(),
        s.rejected_steps.to_string(),
        s.rhs_evaluations.to_string(),
        s.rectifications_s.len().to_string(),
    ]
}

/// The columns of one joint coordinate's range: `beta_deg` -> `beta_min_deg`, `beta_max_deg`
/// (the unit last, as in `theta_min_deg`); a spherical joint's `e1` -> `e1_min`, `e1_max`.
fn range_columns(joint: &str) -> [String; 2] {
    ["min", "max"].map(|bound| {
        match ["_deg", "_m"]
            .iter()
            .find_map(|unit| joint.strip_suffix(unit).map(|stem| (stem, unit)))
        {
            Some((stem, unit)) => format!("{stem}_{bound}{unit}"),
            None => format!("{joint}_{bound}"),
        }
    })
}

/// The table's header line: the varied paths, the status, the summary figures, then the range
/// of each of the model's joint coordinates (`joints`, its `trajectory.csv` columns).
pub fn header(sweep: &Sweep, joints: &[String]) -> String {
    let mut cols = vec!["run".to_string()];
    cols.extend(sweep.paths().into_iter().map(field));
    cols.extend(["status", "error"].map(String::from));
    cols.extend(FIGURES.map(String::from));
    cols.extend(joints.iter().flat_map(|j| range_columns(j)));
    cols.join(",")
}

/// How one run of a sweep ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// It ran to its end: status `ok`.
    Finished,
    /// It ended before its end time, as `summary.json`'s `partial` says (a guard, or the
    /// scenario's own `stop.max_delta_km`; the `stop` column says why, the figures are of what
    /// was integrated): status `partial`.
    Partial,
    /// It failed (the message is in the `error` column): status `error`.
    Failed(String),
}

/// Runs run `k` and returns its table line (the varied values, the status, the error message
/// of a failed run, and the summary figures and the ranges of `joints`, empty for a failed
/// run) and how it ended. Wall-clock times are not in the table, so the same run gives the
/// same line wherever and whenever it runs.
pub fn run_line(
    registry: &Registry,
    sweep: &Sweep,
    joints: &[String],
    k: usize,
) -> (String, Outcome) {
    let mut cells = vec![k.to_string()];
    cells.extend(sweep.values(k).iter().map(|&v| number(v)));
    let outcome = match sweep
        .scenario(k)
        .and_then(|s| registry.run(&s, &mut |_, _| {}))
    {
        Ok(report) => {
            let partial = report.summary.partial;
            cells.extend([
                if partial { "partial" } else { "ok" }.to_string(),
                String::new(),
            ]);
            cells.extend(figures(&report.summary));
            // Every run of a sweep flies the base's model (the varied values are numbers,
            // never `model.kind`), so its joints are `joints`.
            for joint in joints {
                let range = report
                    .summary
                    .joint_extremes
                    .iter()
                    .find(|(name, _)| name == joint)
                    .map(|(_, r)| r);
                cells.extend([0, 1].map(|i| range.map_or(String::new(), |r| number(r[i]))));
            }
            if partial {
                Outcome::Partial
            } else {
                Outcome::Finished
            }
        }
        Err(e) => {
            let message = e.to_string();
            cells.extend(["error".to_string(), field(&message)]);
            cells.extend(FIGURES.map(|_| String::new()));
            cells.extend(joints.iter().flat_map(|_| [String::new(), String::new()]));
            Outcome::Failed(message)
        }
    };
    (cells.join(","), outcome)
}

/// The run index at the start of a table line.
fn run_index(line: &str) -> Option<usize> {
    line.split(',').next()?.parse().ok()
}

/// Joins shard tables (their text) into the table of the whole sweep: one header, the rows in
/// run order. Every shard must have the same header, and the runs must be 0..N, each once.
pub fn merge(tables: &[(String, String)]) -> Result<String, Error> {
    let mut header: Option<&str> = None;
    let mut rows: Vec<(usize, &str)> = Vec::new();
    for (name, text) in tables {
        let mut lines = text.lines();
        let h = lines
            .next()
            .ok_or_else(|| Error::Argument(format!("{name}: empty table")))?;
        match header {
            None => header = Some(h),
            Some(first) if first != h => {
                return Err(Error::Argument(format!(
                    "{name}: its columns differ from the first table's (another sweep?)"
                )))
            }
            Some(_) => {}
        }
        for line in lines.filter(|l| !l.is_empty()) {
            let k = run_index(line)
                .ok_or_else(|| Error::Argument(format!("{name}: a row without a run index")))?;
            rows.push((k, line));
        }
    }
    rows.sort_by_key(|r| r.0);
    for (expected, (k, _)) in rows.iter().enumerate() {
        if *k != expected {
            return Err(Error::Argument(if *k < expected {
                format!("run {k} appears twice")
            } else {
                format!("run {expected} is missing (a shard not run or not given?)")
            }));
        }
    }
    let mut out = String::from(header.unwrap_or_default());
    out.push('\n');
    for (_, line) in rows {
        out.push_str(line);
        out.push('\n');
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sweep(grid: &[(&str, &[f64])], random: Option<RandomSpec>) -> Sweep {
        let base = serde_json::json!({
            "model": {"kind": "rigid_body", "params": {"m": 100, "i1": 7.083, "i2": 11.333, "i3": 12.417}},
            "reference": {"kind": "halo", "point": "L1", "branch": "northern", "az_km": 5000},
            "duration": {"revolutions": 0.001}
        });
        let spec = SweepSpec {
            base: String::new(),
            grid: grid
                .iter()
                .map(|(p, v)| (p.to_string(), v.to_vec()))
                .collect(),
            random,
        };
        Sweep::new(base, spec).unwrap()
    }

    #[test]
    fn joint_ranges_put_the_unit_last() {
        assert_eq!(range_columns("beta_deg"), ["beta_min_deg", "beta_max_deg"]);
        assert_eq!(range_columns("x_m"), ["x_min_m", "x_max_m"]);
        assert_eq!(range_columns("e1"), ["e1_min", "e1_max"]);
        assert_eq!(range_columns("joint_phi_deg")[0], "joint_phi_min_deg");
    }

    #[test]
    fn grid_order_is_first_key_slowest_and_random_values_depend_on_the_run_only() {
        let r = RandomSpec {
            samples: 3,
            seed: 42,
            values: [(
                "initial.orientation.euler_321_deg[0]".to_string(),
                Distribution::Uniform([-1.0, 1.0]),
            )]
            .into(),
        };
        let s = sweep(
            &[
                ("model.params.m", &[1.0, 2.0]),
                ("reference.az_km", &[500.0, 600.0, 700.0]),
            ],
            None,
        );
        assert_eq!(s.len(), 6);
        assert_eq!(s.values(0), [1.0, 500.0]);
        assert_eq!(s.values(1), [1.0, 600.0]);
        assert_eq!(s.values(3), [2.0, 500.0]);
        assert_eq!(s.scenario(5).unwrap().model.params["m"], 2.0);
        let spec = SweepSpec {
            base: String::new(),
            grid: BTreeMap::new(),
            random: Some(r),
        };
        let mut doc = s.base.clone();
        doc["initial"] = serde_json::json!({"orientation": {"euler_321_deg": [0, 0, 0]}});
        let m = Sweep::new(doc, spec).unwrap();
        let a: Vec<f64> = (0..3).map(|k| m.values(k)[0]).collect();
        assert!(a.iter().all(|x| (-1.0..=1.0).contains(x)));
        assert!(a[0] != a[1] && a[1] != a[2], "{a:?}");
        assert_eq!(m.values(2), m.values(2), "deterministic");
    }

    #[test]
    fn bad_paths_and_empty_grids_name_the_key() {
        let base = serde_json::json!({"model": {"kind": "rigid_body"}});
        for (path, want) in [
            ("model.kind.x", "not an object"),
            ("reference[3]", "no element [3]"),
            ("a..b", "empty key"),
        ] {
            let mut doc = base.clone();
            let err = set(&mut doc, path, 1.0).unwrap_err().to_string();
            assert!(err.contains(path) && err.contains(want), "{err}");
        }
        let spec = SweepSpec {
            base: String::new(),
            grid: [("reference.az_km".to_string(), vec![])].into(),
            random: None,
        };
        let err = Sweep::new(base, spec).unwrap_err().to_string();
        assert!(err.contains("grid.reference.az_km"), "{err}");
    }

    #[test]
    fn merge_needs_every_run_once_and_one_header() {
        let t = |rows: &str| format!("run,x\n{rows}");
        let ok = merge(&[("a".into(), t("1,b\n")), ("b".into(), t("0,a\n2,c\n"))]).unwrap();
        assert_eq!(ok, "run,x\n0,a\n1,b\n2,c\n");
        let missing = merge(&[("a".into(), t("0,a\n2,c\n"))]).unwrap_err();
        assert!(missing.to_string().contains("run 1 is missing"));
        let twice = merge(&[("a".into(), t("0,a\n")), ("b".into(), t("0,a\n"))]).unwrap_err();
        assert!(twice.to_string().contains("run 0 appears twice"));
        let other = merge(&[
            ("a".into(), t("0,a\n")),
            ("b".into(), "run,y\n1,b\n".into()),
        ]);
        assert!(other.unwrap_err().to_string().contains("columns differ"));
        assert_eq!(field("a,b \"c\""), "\"a,b \"\"c\"\"\"");
    }
}
