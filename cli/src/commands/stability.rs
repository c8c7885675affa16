//! `kane stability`: the attitude stability of a rigid body (the paper's V.I body by default)
//! or of a scenario's spacecraft at rest at a collinear point, of a rigid body over the
//! inertia-ratio plane and along periodic orbit-attitude solutions of a halo family (runtime
//! `stability`).

use super::family::{check_members, prepare_outputs, SizeRange};
use super::orbit::{bounded, MAX_AMPLITUDE_KM};
use super::run::load;
use crate::error::Error;
use crate::output::stdout;
use crate::plot::{plot_series, region_map_png, MapCell, Series};
use crate::registry::Registry;
use clap::Subcommand;
use indicatif::{ProgressBar, ProgressStyle};
use kane_models::RigidBody;
use kane_runtime::constants::omega_rad_s;
use kane_runtime::coupled::{CoupledSystem, ReferenceSource};
use kane_runtime::cr3bp::{Branch, Cr3bp, Dynamics, LibrationPoint};
use kane_runtime::loads::Environment;
use kane_runtime::nalgebra::{Complex, DMatrix, SVector};
use kane_runtime::stability::equilibrium::{linearize, Linearization, Spectrum};
use kane_runtime::stability::family::{attitude_family, FamilyMember};
use kane_runtime::stability::map::{ratios_from_inertias, stability_map, AttitudeModes};
use kane_runtime::stability::periodic::ShootingOptions;
use kane_runtime::stability::StabilityError;
use serde_json::{json, Value};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::time::Instant;

/// The V.I body's principal inertias (kg m^2).
const V1_INERTIA: &str = "7.083,11.333,12.417";
/// The body's mass (kg; the attitude does not depend on it).
const MASS_KG: f64 = 100.0;
/// Most cells per side of the map.
const MAX_CELLS: usize = 400;
/// Largest initial pitch-rate guess (units of Omega).
const MAX_PITCH_RATE: f64 = 1000.0;
/// Most branches of one `kane stability family`.
const MAX_BRANCHES: usize = 10;
/// Most reference periods the attitude may take to repeat.
const MAX_PERIODS: usize = 20;

/// Which analysis.
#[derive(Subcommand)]
pub enum StabilityCommand {
    /// The linearized attitude of a rigid body at rest at a collinear point, principal axes
    /// along a (b1 toward the Moon along the Earth-Moon line, b3 along the orbit normal), or of
    /// a scenario's spacecraft, any registered model, at rest there.
    #[command(
        after_help = "Examples:\n  kane stability equilibrium --point L1 --inertia 7.083,11.333,12.417 --json\n  kane stability equilibrium --point L1 --scenario scenarios/v2_rods_az5000_spin10.json\n  kane stability equilibrium --point L1 --scenario my_sat.json --find-rest --json\n\nWith --scenario: the scenario's model, parameters, environment and loads (a controller\nincluded), O at rest at the point in place of its reference orbit, the spacecraft at rest in\nthe rotating frame with its initial.orientation and initial.joints; a joint given a speed\nspins steadily (the motion must not depend on its angle, as for a balanced rotor). The\ninitial offset and body rates are not used. --find-rest first moves the attitude and the\njoints that do not spin to a rest by Newton's method, starting from the scenario's."
    )]
    Equilibrium {
        /// Libration point (L1, L2 or L3).
        #[arg(long)]
        point: LibrationPoint,
        /// Principal inertias I1,I2,I3 (kg m^2) along b1, b2, b3.
        #[arg(long, default_value = V1_INERTIA)]
        inertia: Inertia,
        /// A scenario file whose spacecraft to linearize instead of the rigid body.
        #[arg(long, conflicts_with = "inertia")]
        scenario: Option<PathBuf>,
        /// With --scenario: first find a rest by Newton's method from its attitude and joints
        /// (steps of at most 0.1 rad, so usually the rest near them), and linearize there.
        #[arg(long, requires = "scenario")]
        find_rest: bool,
        /// Print one JSON object (with A and B) instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// The same over the plane of inertia ratios k1 = (I3-I2)/I1, k2 = (I3-I1)/I2 (CSV, PNG).
    #[command(
        after_help = "Example:\n  kane stability map --point L1 --cells 200 --csv map_l1.csv --plot map_l1.png"
    )]
    Map {
        /// Libration point (L1, L2 or L3).
        #[arg(long)]
        point: LibrationPoint,
        /// Cells per side of the (-1, 1)^2 square (1 to 400).
        #[arg(long, default_value_t = 100)]
        cells: usize,
        /// A body to mark on the map, I1,I2,I3 (kg m^2).
        #[arg(long, default_value = V1_INERTIA)]
        inertia: Inertia,
        /// CSV file to write (stdout when neither --csv nor --plot is given).
        #[arg(long)]
        csv: Option<PathBuf>,
        /// PNG file to draw.
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// Periodic attitude motions that repeat with the halo orbits from A to B km, and their
    /// Floquet multipliers (CSV, PNG of the stability index against Az).
    #[command(
        after_help = "Example:\n  kane stability family --point L1 --az-km 500..70000 --members 50 \\\n      --csv attitude_l1.csv --plot attitude_l1.png"
    )]
    Family {
        /// Libration point (L1, L2 or L3).
        #[arg(long, default_value = "L1")]
        point: LibrationPoint,
        /// Branch: northern or southern.
        #[arg(long, default_value = "northern")]
        branch: Branch,
        /// Range of Az in km, as A..B.
        #[arg(long, allow_hyphen_values = true)]
        az_km: SizeRange,
        /// Number of members, evenly spaced in Az (1 to 1000; 1 only for A..A).
        #[arg(long, default_value_t = 50)]
        members: usize,
        /// Reference periods after which the attitude repeats (1 to 20).
        #[arg(long, default_value_t = 1)]
        periods: usize,
        /// Principal inertias I1,I2,I3 (kg m^2).
        #[arg(long, default_value = V1_INERTIA)]
        inertia: Inertia,
        /// The first member's initial guess of each branch: aligned with a, turning about b3
        /// relative to a at this rate, in units of Omega (0: at rest); several, comma-separated,
        /// continue several branches (README: 0, 1.15, 4.8, -4.86, ...).
        #[arg(
            long,
            default_value = "0",
            value_delimiter = ',',
            allow_negative_numbers = true
        )]
        pitch_rate: Vec<f64>,
        /// CSV file to write (stdout when neither --csv nor --plot is given).
        #[arg(long)]
        csv: Option<PathBuf>,
        /// PNG file to draw.
        #[arg(long)]
        plot: Option<PathBuf>,
    },
}

/// Principal inertias I1,I2,I3 (kg m^2): positive, finite, and a triangle (each at most the sum
/// of the other two, 1e-12 relative slack).
#[derive(Debug, Clone, Copy)]
pub struct Inertia([f64; 3]);

impl FromStr for Inertia {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let v: Vec<f64> = s
            .split(',')
            .map(|p| {
                p.trim()
                    .parse::<f64>()
                    .map_err(|_| format!("`{p}` in `{s}` is not a number"))
            })
            .collect::<Result<_, _>>()?;
        let [a, b, c] = v[..] else {
            return Err(format!("`{s}` must be three inertias I1,I2,I3"));
        };
        if ![a, b, c].iter().all(|x| x.is_finite() && *x > 0.0) {
            return Err(format!("inertias `{s}` must be positive finite numbers"));
        }
        let tri = |x: f64, y: f64, z: f64| x <= (y + z) * (1.0 + 1e-12);
        if !(tri(a, b, c) && tri(b, c, a) && tri(c, a, b)) {
            return Err(format!(
                "inertias `{s}` violate the triangle inequality (each at most the sum of the other two)"
            ));
        }
        Ok(Inertia([a, b, c]))
    }
}

fn body(i: [f64; 3]) -> RigidBody {
    RigidBody {
        omega: omega_rad_s(),
        m: MASS_KG,
        i1: i[0],
        i2: i[1],
        i3: i[2],
    }
}

/// The body with inertias `i` linearized at rest at `point`, aligned with a.
fn linearized(i: [f64; 3], point: LibrationPoint) -> Result<Linearization, StabilityError> {
    let system = CoupledSystem::new(
        body(i),
        Environment::default(),
        ReferenceSource::Integrated(Dynamics::natural(Cr3bp::default())),
    )?;
    let mut q = SVector::<f64, 7>::zeros();
    q[3] = 1.0;
    linearize(&system, point, &q, &SVector::zeros())
}

fn collinear(point: LibrationPoint) -> Result<(), Error> {
    if point.is_collinear() {
        Ok(())
    } else {
        Err(StabilityError::NotCollinear(point).into())
    }
}

fn complex_json(e: &[Complex<f64>]) -> Value {
    Value::from(e.iter().map(|z| json!([z.re, z.im])).collect::<Vec<_>>())
}

fn rows(m: &DMatrix<f64>) -> Value {
    Value::from(
        (0..m.nrows())
            .map(|r| Value::from(m.row(r).iter().copied().collect::<Vec<f64>>()))
            .collect::<Vec<_>>(),
    )
}

fn spectrum_json(s: &Spectrum) -> Value {
    json!({"stable": s.stable, "max_real_per_s": s.max_real, "eigenvalues_per_s": complex_json(&s.eigenvalues)})
}

fn yes(b: bool) -> &'static str {
    if b {
        "stable"
    } else {
        "unstable"
    }
}

fn equilibrium(point: LibrationPoint, inertia: [f64; 3], as_json: bool) -> Result<(), Error> {
    collinear(point)?;
    let lin = linearized(inertia, point)?;
    let modes = AttitudeModes::of(&lin)?;
    let (k1, k2) = ratios_from_inertias(inertia);
    if as_json {
        let v = json!({
            "point": point.to_string(),
            "inertia_kg_m2": inertia,
            "k1": k1,
            "k2": k2,
            "stable": modes.all.stable,
            "pitch": spectrum_json(&modes.pitch),
            "roll_yaw": spectrum_json(&modes.roll_yaw),
            "attitude": spectrum_json(&modes.all),
            "state": {"q": lin.q, "u": lin.u},
            "a": rows(&lin.a),
            "b": rows(&lin.b),
        });
        return stdout(&format!("{v}\n"));
    }
    let mut out = format!(
        "rigid body I = ({}, {}, {}) kg m^2 at rest at {point}, principal axes along a\nk1 = (I3-I2)/I1 = {k1:.6}, k2 = (I3-I1)/I2 = {k2:.6}\n",
        inertia[0], inertia[1], inertia[2]
    );
    for (name, s) in [("pitch", &modes.pitch), ("roll-yaw", &modes.roll_yaw)] {
        let _ = writeln!(out, "{name}: {}", yes(s.stable));
        eigenvalue_lines(&mut out, s);
    }
    let _ = writeln!(out, "attitude: {}", yes(modes.all.stable));
    stdout(&out)
}

/// The regions of the map, by index.
const REGIONS: [&str; 4] = [
    "stable",
    "pitch unstable",
    "roll-yaw unstable",
    "both unstable",
];

fn region(m: &AttitudeModes) -> usize {
    match (m.pitch.stable, m.roll_yaw.stable) {
        (true, true) => 0,
        (false, true) => 1,
        (true, false) => 2,
        (false, false) => 3,
    }
}

fn map(
    point: LibrationPoint,
    cells: usize,
    inertia: [f64; 3],
    csv: Option<PathBuf>,
    plot: Option<PathBuf>,
) -> Result<(), Error> {
    collinear(point)?;
    if !(1..=MAX_CELLS).contains(&cells) {
        return Err(Error::Argument(format!(
            "--cells must be between 1 and {MAX_CELLS}, got {cells}"
        )));
    }
    let (csv_target, plot_target) = prepare_outputs(csv.as_deref(), plot.as_deref())?;
    let to_stdout = csv_target.is_none() && plot_target.is_none();
    let i3 = 10.0;
    let result = stability_map(cells, i3, |i| linearized(i, point))?;
    let mut table = String::from(
        "k1,k2,i1_kg_m2,i2_kg_m2,i3_kg_m2,pitch_stable,roll_yaw_stable,stable,max_real_per_s\n",
    );
    for c in &result {
        let i = kane_runtime::stability::map::inertias_from_ratios(c.k1, c.k2, i3)?;
        let _ = writeln!(
            table,
            "{},{},{},{},{},{},{},{},{:e}",
            c.k1,
            c.k2,
            i[0],
            i[1],
            i[2],
            c.modes.pitch.stable,
            c.modes.roll_yaw.stable,
            c.modes.all.stable,
            c.modes.all.max_real
        );
    }
    if to_stdout {
        stdout(&table)?;
    }
    if let Some(t) = csv_target {
        t.write(table.as_bytes())?;
    }
    if let Some(t) = plot_target {
        // DeBra-Delp axes: the "roll" ratio k2 across, the "yaw" ratio k1 up.
        let drawn: Vec<MapCell> = result
            .iter()
            .map(|c| MapCell {
                x: c.k2,
                y: c.k1,
                region: region(&c.modes),
            })
            .collect();
        let (k1, k2) = ratios_from_inertias(inertia);
        let label = format!("I = ({}, {}, {})", inertia[0], inertia[1], inertia[2]);
        region_map_png(
            t.temporary(),
            &format!("Attitude stability of a rigid body at rest at Earth-Moon {point}, principal axes along a"),
            ("k2 = (I3 - I1)/I2", "k1 = (I3 - I2)/I1"),
            cells,
            &drawn,
            &REGIONS,
            &[(k2, k1, &label)],
        )?;
        t.commit()?;
    }
    Ok(())
}

/// One continued branch: its initial pitch-rate guess (units of Omega) and its members.
struct Continued {
    pitch_rate: f64,
    members: Vec<FamilyMember<7, 6>>,
}

fn family_csv(branches: &[Continued]) -> String {
    let mut out = String::from("branch,pitch_rate_guess,member,az_km,orbit_period_days,orbit_stability_index,iterations,residual,e1,e2,e3,e4,w1_rad_s,w2_rad_s,w3_rad_s,stability_index,unstable_multipliers");
    for k in 1..=6 {
        let _ = write!(out, ",multiplier{k}_re,multiplier{k}_im");
    }
    out.push('\n');
    for (b, branch) in branches.iter().enumerate() {
        for (n, m) in branch.members.iter().enumerate() {
            let a = &m.attitude;
            let _ = write!(
                out,
                "{b},{},{n},{},{},{},{},{:e},{},{},{},{},{:e},{:e},{:e},{},{}",
                branch.pitch_rate,
                m.az_km,
                m.orbit_period_days,
                m.orbit_stability_index,
                a.iterations,
                a.residual,
                a.q[0],
                a.q[1],
                a.q[2],
                a.q[3],
                a.u[0],
                a.u[1],
                a.u[2],
                a.stability_index(),
                a.unstable_multipliers()
            );
            for z in &a.multipliers {
                let _ = write!(out, ",{},{}", z.re, z.im);
            }
            out.push('\n');
        }
    }
    out
}

/// The arguments of `kane stability family`.
struct FamilyRequest {
    point: LibrationPoint,
    branch: Branch,
    az_km: SizeRange,
    members: usize,
    periods: usize,
    inertia: [f64; 3],
    pitch_rates: Vec<f64>,
    csv: Option<PathBuf>,
    plot: Option<PathBuf>,
}

fn family(r: FamilyRequest) -> Result<(), Error> {
    collinear(r.point)?;
    check_members(r.members, &r.az_km)?;
    bounded("az-km", r.az_km.hi(), MAX_AMPLITUDE_KM)?;
    if !(1..=MAX_PERIODS).contains(&r.periods) {
        return Err(Error::Argument(format!(
            "--periods must be between 1 and {MAX_PERIODS}, got {}",
            r.periods
        )));
    }
    if r.pitch_rates.is_empty() || r.pitch_rates.len() > MAX_BRANCHES {
        return Err(Error::Argument(format!(
            "--pitch-rate takes 1 to {MAX_BRANCHES} values, got {}",
            r.pitch_rates.len()
        )));
    }
    if let Some(w) = r
        .pitch_rates
        .iter()
        .find(|w| !(w.is_finite() && w.abs() <= MAX_PITCH_RATE))
    {
        return Err(Error::Argument(format!(
            "--pitch-rate values must be finite and at most {MAX_PITCH_RATE} (units of Omega) in magnitude, got {w}"
        )));
    }
    let (csv_target, plot_target) = prepare_outputs(r.csv.as_deref(), r.plot.as_deref())?;
    let to_stdout = csv_target.is_none() && plot_target.is_none();
    crate::interrupt::catch();
    let targets = r.az_km.targets(r.members);
    let total = targets.len() * r.pitch_rates.len();
    let bar = ProgressBar::new(total as u64).with_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} ({eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_message("periodic attitude solutions");
    let opts = ShootingOptions {
        periods: r.periods,
        ..ShootingOptions::default()
    };
    let start = Instant::now();
    let mut branches = Vec::with_capacity(r.pitch_rates.len());
    let mut ended = Vec::new();
    for &pitch_rate in &r.pitch_rates {
        if crate::interrupt::interrupted() {
            break;
        }
        // Aligned with a, turning about b3 relative to a at the guessed rate.
        let mut q = SVector::<f64, 7>::zeros();
        q[3] = 1.0;
        let mut u = SVector::<f64, 6>::zeros();
        u[2] = pitch_rate * omega_rad_s();
        let result = attitude_family::<RigidBody, 7, 6, 1, 19, 380>(
            &body(r.inertia),
            Environment::default(),
            r.point,
            r.branch,
            &targets,
            (q, u),
            &opts,
            |_| {
                bar.inc(1);
                !crate::interrupt::interrupted()
            },
        );
        // A branch without a first member is left out (and reported); if every branch is, the
        // command fails with nothing written.
        let fam = match result {
            Ok(f) => f,
            Err(e) => {
                bar.inc(targets.len() as u64);
                ended.push(format!(
                    "the branch from --pitch-rate {pitch_rate} has no first member: {e}"
                ));
                continue;
            }
        };
        if let Some(why) = fam.ended {
            ended.push(format!("branch from --pitch-rate {pitch_rate} {why}"));
        }
        branches.push(Continued {
            pitch_rate,
            members: fam.members,
        });
    }
    bar.finish_and_clear();
    if branches.is_empty() {
        return Err(if crate::interrupt::interrupted() {
            Error::Interrupted("no member was computed; nothing written".into())
        } else {
            Error::Argument(ended.join("; "))
        });
    }
    let elapsed = start.elapsed().as_secs_f64();
    let done: usize = branches.iter().map(|b| b.members.len()).sum();
    let table = family_csv(&branches);
    if to_stdout {
        stdout(&table)?;
    }
    if let Some(t) = csv_target {
        t.write(table.as_bytes())?;
    }
    if let Some(t) = plot_target {
        let curves: Vec<(String, Vec<f64>, Vec<f64>)> = branches
            .iter()
            .map(|b| {
                (
                    format!("from w3(0) = {} Omega", b.pitch_rate),
                    b.members.iter().map(|m| m.az_km).collect(),
                    b.members
                        .iter()
                        .map(|m| m.attitude.stability_index())
                        .collect(),
                )
            })
            .collect();
        let series: Vec<Series> = curves
            .iter()
            .map(|(label, x, y)| Series {
                label,
                x,
                y,
                dashed: false,
            })
            .collect();
        let i = r.inertia;
        plot_series(
            t.temporary(),
            &format!(
                "Periodic attitude of the rigid body I = ({}, {}, {}) kg m^2 along the {} halo family",
                i[0], i[1], i[2], r.point
            ),
            "Az (km)",
            "attitude stability index (|lambda|max + 1/|lambda|max)/2",
            &series,
        )?;
        t.commit()?;
    }
    crate::output::note(&format!("{done} of {total} members in {elapsed:.2} s"));
    if crate::interrupt::interrupted() {
        return Err(Error::Interrupted(format!(
            "{done} of {total} members computed and written"
        )));
    }
    if !ended.is_empty() {
        return Err(Error::Incomplete(format!(
            "{done} of {total} members written; {}",
            ended.join("; ")
        )));
    }
    Ok(())
}

/// The spacecraft of the scenario at `path` at rest at `point`: the spectrum of its attitude
/// and joints, the root held at O.
fn scenario_equilibrium(
    registry: &Registry,
    path: &Path,
    point: LibrationPoint,
    find: bool,
    as_json: bool,
) -> Result<(), Error> {
    collinear(point)?;
    let s = load(path)?;
    let (model, eq) = registry
        .equilibrium(&s, point, find)
        .map_err(|e| match e {
            Error::Stability(StabilityError::NotEquilibrium { .. }) if !find => Error::Argument(
                format!("{e}; --find-rest looks for a rest from this attitude and these joints"),
            ),
            e => e,
        })
        .map_err(|e| e.in_file(path))?;
    let lin = eq.linearization;
    let spectrum = lin.attitude_spectrum()?;
    let (q_names, u_names) = (model.state_names)();
    let spinning: Vec<&str> = lin.spinning.iter().map(|&c| q_names[c]).collect();
    if as_json {
        let v = json!({
            "point": point.to_string(),
            "model": model.name,
            "stable": spectrum.stable,
            "attitude": spectrum_json(&spectrum),
            "spinning": spinning,
            "rest": eq.found.as_ref().map(|f| json!({
                "newton_steps": f.steps,
                "scaled_residual": f.residual,
                "orientation_euler_321_deg": f.orientation_321_deg,
                "joints": f.joints.iter().map(|(n, v)| (n.clone(), json!(v))).collect::<serde_json::Map<_, _>>(),
            })),
            "state": {"q_names": q_names, "q": lin.q, "u_names": u_names, "u": lin.u},
            "a": rows(&lin.a),
            "b": rows(&lin.b),
        });
        return stdout(&format!("{v}\n"));
    }
    let mut out = format!(
        "model `{}` of {} at rest at {point}{}\n",
        model.name,
        path.display(),
        if spinning.is_empty() {
            String::new()
        } else {
            format!(", spinning steadily: {}", spinning.join(", "))
        },
    );
    if let Some(f) = &eq.found {
        let [a, b, c] = f.orientation_321_deg;
        let _ = write!(
            out,
            "rest found in {} Newton steps (scaled accelerations {:.1e}): orientation euler_321_deg [{a:.9}, {b:.9}, {c:.9}]",
            f.steps, f.residual
        );
        for (name, v) in &f.joints {
            let _ = write!(out, ", {name} {v:.9}");
        }
        out.push('\n');
    }
    let _ = writeln!(
        out,
        "attitude and joints, the root held at O: {}",
        yes(spectrum.stable)
    );
    eigenvalue_lines(&mut out, &spectrum);
    stdout(&out)
}

/// One line per eigenvalue: 1/s, then in units of Omega.
fn eigenvalue_lines(out: &mut String, s: &Spectrum) {
    let w = omega_rad_s();
    for e in &s.eigenvalues {
        let _ = writeln!(
            out,
            "  {:+.6e} {:+.6e}i 1/s  ({:+.6} {:+.6}i Omega)",
            e.re,
            e.im,
            e.re / w,
            e.im / w
        );
    }
}

/// Run `kane stability ...`.
pub fn run(registry: &Registry, cmd: StabilityCommand) -> Result<(), Error> {
    match cmd {
        StabilityCommand::Equilibrium {
            point,
            scenario: Some(path),
            find_rest,
            json,
            ..
        } => scenario_equilibrium(registry, &path, point, find_rest, json),
        StabilityCommand::Equilibrium {
            point,
            inertia,
            json,
            ..
        } => equilibrium(point, inertia.0, json),
        StabilityCommand::Map {
            point,
            cells,
            inertia,
            csv,
            plot,
        } => map(point, cells, inertia.0, csv, plot),
        StabilityCommand::Family {
            point,
            branch,
            az_km,
            members,
            periods,
            inertia,
            pitch_rate,
            csv,
            plot,
        } => family(FamilyRequest {
            point,
            branch,
            az_km,
            members,
            periods,
            inertia: inertia.0,
            pitch_rates: pitch_rate,
            csv,
            plot,
        }),
    }
}
