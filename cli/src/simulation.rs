//! A scenario flown as a coupled run of any registered model: the reference orbit, the initial
//! state, the tolerances and output times, then the trajectory table of `trajectory.csv` and
//! the facts of `summary.json`.

use std::sync::{Arc, Mutex};
use std::time::Instant;

use kane_runtime::attitude::{
    angles_321, angles_323, dcm_from_321, dcm_from_323, dcm_from_euler_parameters,
    euler_parameters_from_dcm, normalized_euler_parameters, Unwrapper,
};
use kane_runtime::constants::{omega_rad_s, t_star_s, L_STAR_KM};
use kane_runtime::coupled::{
    monitor::euler_norm_error, run, CoupledSystem, CoupledTolerances, InitialConditions,
    ReferenceSource, RunOptions, RunResult, Sample, StopReason, Translation,
};
use kane_runtime::cr3bp::{
    halo_orbit, lyapunov_orbit, sail_orbit, sunlight_frame_rate_rad_s, Branch, Cr3bp, Dynamics,
    LibrationPoint, PeriodicOrbit, ReferenceTrajectory, State,
};
use kane_runtime::loads::user::{LoadContext, LoadSource, ModelInfo};
use kane_runtime::loads::{Environment, SailEnvironment};
use kane_runtime::nalgebra::Vector3;
use kane_runtime::{FloatingRoot, KaneModel};
use serde::Serialize;

use crate::error::Error;
use crate::joints::{joint_columns, joint_state, speed_columns};
use crate::registry::{Progress, RegisteredLoad};
use crate::scenario::{OrientationSpec, ReferenceMode, ReferenceSpec, Scenario};
use crate::validate::{
    check_state, configure, finite, nonnegative, positive, unit_euler_parameters, vector,
};
use kane_runtime::display::rounded;

/// Longest run accepted (days): 100 years.
pub const MAX_DURATION_DAYS: f64 = 36_525.0;
/// Smallest relative tolerance accepted.
pub const MIN_RTOL: f64 = 1e-14;
/// Largest halo or Lyapunov amplitude of a reference (km): the Earth-Moon distance.
pub const MAX_AMPLITUDE_KM: f64 = L_STAR_KM;
/// Largest a_c of a sail reference (nondimensional).
pub const MAX_REFERENCE_AC: f64 = 1.0;
/// Smallest rectification threshold accepted (km): 1 m. Below it every step would rectify.
pub const MIN_RECTIFY_KM: f64 = 1e-3;

/// The reference orbit of a scenario.
pub struct Reference {
    /// The CR3BP (with the sail's forcing for a sail orbit).
    pub dynamics: Dynamics,
    /// The state at t = 0 (nondimensional).
    pub state0: State,
    /// Nondimensional period, if periodic.
    pub period: Option<f64>,
    /// The stored trajectory, for the `stored` reference mode.
    pub stored: Option<ReferenceTrajectory>,
}

/// A positive number of at most `max`.
fn at_most(key: &str, x: f64, max: f64) -> Result<f64, Error> {
    if positive(key, x)? <= max {
        Ok(x)
    } else {
        Err(Error::key(
            key,
            format!("must be at most {}, found {}", rounded(max), rounded(x)),
        ))
    }
}

fn libration_point(p: &str) -> Result<LibrationPoint, Error> {
    p.parse::<LibrationPoint>()
        .map_err(|e| Error::key("reference.point", e.to_string()))
}

/// Periodic orbits already computed in this process, by their specification. Correcting an
/// orbit (a family continuation) costs far more than a short run, so a sweep computes each
/// reference once; the result is deterministic, so reuse changes no bit.
static ORBITS: Mutex<Vec<(ReferenceSpec, PeriodicOrbit)>> = Mutex::new(Vec::new());

/// Most orbits kept in [`ORBITS`] (each a few kilobytes).
const CACHED_ORBITS: usize = 256;

/// The periodic orbit of `spec` (`None` for an explicit state), computed once per process.
fn periodic_orbit(spec: &ReferenceSpec) -> Result<Option<PeriodicOrbit>, Error> {
    let cached = |orbits: &[(ReferenceSpec, PeriodicOrbit)]| {
        orbits
            .iter()
            .find(|(s, _)| s == spec)
            .map(|(_, o)| o.clone())
    };
    if let Some(o) = cached(&ORBITS.lock().unwrap_or_else(|e| e.into_inner())) {
        return Ok(Some(o));
    }
    let model = Cr3bp::default();
    let orbit = match spec {
        ReferenceSpec::Halo {
            point,
            branch,
            az_km,
        } => {
            let b: Branch = branch
                .parse()
                .map_err(|e: kane_runtime::cr3bp::UnknownBranch| {
                    Error::key("reference.branch", e.to_string())
                })?;
            let az = at_most("reference.az_km", *az_km, MAX_AMPLITUDE_KM)?;
            halo_orbit(&model, libration_point(point)?, b, az)?
        }
        ReferenceSpec::Lyapunov { point, ay_km } => {
            let ay = at_most("reference.ay_km", *ay_km, MAX_AMPLITUDE_KM)?;
            lyapunov_orbit(&model, libration_point(point)?, ay)?
        }
        ReferenceSpec::Sail { point, ac } => {
            let ac = at_most("reference.ac", *ac, MAX_REFERENCE_AC)?;
            sail_orbit(&model, libration_point(point)?, ac)?
        }
        ReferenceSpec::State { .. } => return Ok(None),
    };
    let mut orbits = ORBITS.lock().unwrap_or_else(|e| e.into_inner());
    if orbits.len() == CACHED_ORBITS {
        // A sweep over a continuous size draws a new orbit per run: keep the recent ones.
        orbits.remove(0);
    }
    orbits.push((spec.clone(), orbit.clone()));
    Ok(Some(orbit))
}

/// Builds the reference orbit (and its stored trajectory when asked; an explicit state is
/// stored up to `t_end_nd`).
pub fn reference(
    spec: &ReferenceSpec,
    mode: ReferenceMode,
    t_end_nd: Option<f64>,
) -> Result<Reference, Error> {
    let model = Cr3bp::default();
    let orbit = periodic_orbit(spec)?;
    let (dynamics, state0, period) = match (&orbit, spec) {
        (Some(o), _) => (o.dynamics, o.state0, Some(o.period)),
        (None, ReferenceSpec::State { state, period }) => {
            let s = State::from(vector::<6>("reference.state", state)?);
            let p = period
                .map(|p| positive("reference.period", p))
                .transpose()?;
            (Dynamics::natural(model), s, p)
        }
        (None, _) => unreachable!("every orbit kind builds an orbit"),
    };
    let stored = match (mode, &orbit) {
        (ReferenceMode::Integrated, _) => None,
        (ReferenceMode::Stored, Some(o)) => Some(ReferenceTrajectory::periodic(o)?),
        (ReferenceMode::Stored, None) => {
            let t1 = t_end_nd.ok_or_else(|| {
                Error::key("duration", "a stored explicit reference needs a duration")
            })?;
            Some(ReferenceTrajectory::propagate(dynamics, state0, 0.0, t1)?)
        }
    };
    Ok(Reference {
        dynamics,
        state0,
        period,
        stored,
    })
}

/// Everything `kane run` writes to `summary.json`.
#[derive(Debug, Serialize)]
pub struct Summary {
    /// The scenario's name.
    pub name: Option<String>,
    /// The registered model name.
    pub model: String,
    /// `integrated` or `stored`.
    pub reference_mode: ReferenceMode,
    /// The reference state at t = 0 (nondimensional).
    pub reference_state0: Vec<f64>,
    /// The reference's period (days), if periodic.
    pub reference_period_days: Option<f64>,
    /// The requested duration (s).
    pub duration_s: f64,
    /// Whether the run ended before its duration (`stop` says why); the table and this summary
    /// then hold what was computed until then.
    pub partial: bool,
    /// `finished`, or why the run stopped early.
    pub stop: String,
    /// Time of the last state (s).
    pub final_time_s: f64,
    /// q at the last state.
    pub final_q: Vec<f64>,
    /// u at the last state.
    pub final_u: Vec<f64>,
    /// Largest |delta| over the samples (km).
    pub max_delta_km: f64,
    /// Smallest and largest value of each Euler angle (deg).
    pub extremes_deg: Extremes,
    /// Smallest and largest value of each joint coordinate, by its `trajectory.csv` column
    /// (`beta_deg`: deg for a revolute joint, m for a prismatic one, a spherical joint's Euler
    /// parameters by their names), as integrated (not wrapped); in the table's column order.
    #[serde(serialize_with = "as_map")]
    pub joint_extremes: Vec<(String, [f64; 2])>,
    /// Largest | |eps| - 1 | over the samples.
    pub max_euler_norm_error: f64,
    /// Largest |C - C0| of the reference (natural references, before any rectification).
    pub max_reference_jacobi_drift: Option<f64>,
    /// Largest |J - J0| / |J0| of the coupled Jacobi integral (conservative scenarios only).
    pub max_coupled_jacobi_relative_drift: Option<f64>,
    /// Largest drift of the spacecraft's own part of J, J - M J_O (J; conservative scenarios,
    /// up to the first rectification): see `CoupledSystem::coupled_jacobi_parts` for what it
    /// resolves.
    pub max_spacecraft_jacobi_drift_j: Option<f64>,
    /// Accepted integrator steps.
    pub accepted_steps: usize,
    /// Rejected integrator steps.
    pub rejected_steps: usize,
    /// Right-hand-side evaluations.
    pub rhs_evaluations: usize,
    /// Times (s) at which the reference was re-based on G*.
    pub rectifications_s: Vec<f64>,
    /// Wall-clock time of the integration (s).
    pub wall_time_s: f64,
    /// Accepted steps per wall-clock second.
    pub steps_per_second: f64,
    /// Evaluations per wall-clock second.
    pub evaluations_per_second: f64,
}

/// `(name, value)` pairs as a JSON object, in their order.
fn as_map<S: serde::Serializer>(pairs: &[(String, [f64; 2])], s: S) -> Result<S::Ok, S::Error> {
    s.collect_map(pairs.iter().map(|(k, v)| (k, v)))
}

/// `[min, max]` of each Euler angle over a run (deg).
#[derive(Debug, Serialize, Default, Clone, Copy)]
pub struct Extremes {
    /// 3-2-1 first angle.
    pub theta: [f64; 2],
    /// 3-2-1 second angle.
    pub phi: [f64; 2],
    /// 3-2-1 third angle.
    pub psi: [f64; 2],
    /// 3-2-3 first angle.
    pub alpha: [f64; 2],
    /// 3-2-3 second angle.
    pub zeta: [f64; 2],
    /// 3-2-3 third angle.
    pub gamma: [f64; 2],
}

impl Extremes {
    fn include(&mut self, row: &Row, first: bool) {
        let [theta, phi, psi] = row.angles_321_deg;
        let [alpha, zeta, gamma] = row.angles_323_deg;
        for (range, x) in [
            (&mut self.theta, theta),
            (&mut self.phi, phi),
            (&mut self.psi, psi),
            (&mut self.alpha, alpha),
            (&mut self.zeta, zeta),
            (&mut self.gamma, gamma),
        ] {
            *range = if first {
                [x, x]
            } else {
                [range[0].min(x), range[1].max(x)]
            };
        }
    }
}

/// One sample of a run: a row of `trajectory.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Time since the reference epoch (s).
    pub t_s: f64,
    /// Time in reference periods (NaN for an aperiodic reference).
    pub revolutions: f64,
    /// 3-2-1 angles (theta, phi, psi) of the root frame relative to a, unwrapped (deg).
    pub angles_321_deg: [f64; 3],
    /// 3-2-3 angles (alpha, zeta, gamma), unwrapped (deg).
    pub angles_323_deg: [f64; 3],
    /// Joint coordinates as integrated (continuous, not wrapped): revolute in deg, prismatic
    /// in m, in the order of [`Trajectory::joint_columns`].
    pub joints: Vec<f64>,
    /// delta = r^{G*/O}, a components (km).
    pub delta_km: [f64; 3],
    /// |delta| (km).
    pub delta_norm_km: f64,
    /// The reference point O relative to the barycenter, a components (km).
    pub reference_km: [f64; 3],
    /// The generalized speeds u (SI).
    pub u: Vec<f64>,
    /// | |eps| - 1 |.
    pub euler_norm_error: f64,
    /// C - C0 of the reference (NaN where not defined).
    pub reference_jacobi_drift: f64,
    /// (J - J0) / |J0| of the coupled Jacobi integral (NaN where not defined).
    pub coupled_jacobi_relative_drift: f64,
    /// Change of the spacecraft's part of J, J - M J_O, since the start (J; NaN where not
    /// defined: not conservative, or after a rectification re-based the reference).
    pub spacecraft_jacobi_drift_j: f64,
    /// The user load sources' outputs, in the order of [`Trajectory::load_columns`].
    pub loads: Vec<f64>,
}

impl Row {
    /// G* relative to the barycenter, a components (km): the reference plus delta.
    pub fn center_of_mass_km(&self) -> [f64; 3] {
        std::array::from_fn(|i| self.reference_km[i] + self.delta_km[i])
    }
}

/// Columns of `trajectory.csv` that every run has, before the joint columns.
const ATTITUDE_COLUMNS: [&str; 8] = [
    "t_s",
    "revolutions",
    "theta_deg",
    "phi_deg",
    "psi_deg",
    "alpha_deg",
    "zeta_deg",
    "gamma_deg",
];
/// Columns every run has, between the joint and the speed columns.
const POSITION_COLUMNS: [&str; 7] = [
    "delta_x_km",
    "delta_y_km",
    "delta_z_km",
    "delta_km",
    "reference_x_km",
    "reference_y_km",
    "reference_z_km",
];
/// Columns every run has, between the speed and the load-source columns.
const CHECK_COLUMNS: [&str; 4] = [
    "euler_norm_error",
    "reference_jacobi_drift",
    "coupled_jacobi_relative_drift",
    "spacecraft_jacobi_drift_J",
];

/// The names of the model- and load-dependent columns, made distinct from every column before
/// them: a joint or speed column named like an earlier one (a joint angle `phi` against the
/// 3-2-1 angle `phi_deg`) gets the prefix `joint_` or `speed_`, an output of the k-th load
/// source (1-based) that an earlier column has (two `pd_attitude` sources) the prefix
/// `load<k>_`; should that name be taken too, `_2`, `_3`, ... follow it.
struct ColumnNames {
    taken: std::collections::HashSet<String>,
}

impl ColumnNames {
    fn new() -> ColumnNames {
        ColumnNames {
            taken: ATTITUDE_COLUMNS
                .iter()
                .chain(&POSITION_COLUMNS)
                .chain(&CHECK_COLUMNS)
                .map(|c| c.to_string())
                .collect(),
        }
    }

    /// `name`, or `prefix` + `name` if a column already has it, and so on.
    fn claim(&mut self, name: &str, prefix: &str) -> String {
        let first = if self.taken.contains(name) {
            format!("{prefix}{name}")
        } else {
            name.to_string()
        };
        let mut chosen = first.clone();
        let mut k = 2;
        while self.taken.contains(&chosen) {
            chosen = format!("{first}_{k}");
            k += 1;
        }
        self.taken.insert(chosen.clone());
        chosen
    }
}

/// The table of a run: its rows and the names of the model-dependent columns.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Joint coordinate columns with their unit (`beta_deg`, `x_m`).
    pub joint_columns: Vec<String>,
    /// Each joint column's smallest and largest value over every accepted step and sample, in
    /// the column's unit (denser than the rows, which a coarse output would alias).
    pub joint_ranges: Vec<[f64; 2]>,
    /// Generalized speed columns (the model's names with their unit: `u4_rad_s`, `v1_m_s`).
    pub speed_columns: Vec<String>,
    /// The user load sources' output columns (e.g. `pointing_error_deg`), last in the table.
    pub load_columns: Vec<String>,
    /// One row per sample, the last at the run's last state.
    pub rows: Vec<Row>,
}

impl Trajectory {
    /// Column names of `trajectory.csv`, no two alike (a private `ColumnNames` gives the
    /// suffixes that keep them apart).
    pub fn header(&self) -> Vec<String> {
        let mut h: Vec<String> = ATTITUDE_COLUMNS.map(String::from).to_vec();
        h.extend(self.joint_columns.iter().cloned());
        h.extend(POSITION_COLUMNS.map(String::from));
        h.extend(self.speed_columns.iter().cloned());
        h.extend(CHECK_COLUMNS.map(String::from));
        h.extend(self.load_columns.iter().cloned());
        h
    }

    /// The table as CSV, 13 significant digits.
    pub fn csv(&self) -> String {
        let mut out = self.header().join(",");
        out.push('\n');
        for r in &self.rows {
            let mut cells = vec![r.t_s, r.revolutions];
            cells.extend(r.angles_321_deg);
            cells.extend(r.angles_323_deg);
            cells.extend(&r.joints);
            cells.extend(r.delta_km);
            cells.push(r.delta_norm_km);
            cells.extend(r.reference_km);
            cells.extend(&r.u);
            cells.extend([
                r.euler_norm_error,
                r.reference_jacobi_drift,
                r.coupled_jacobi_relative_drift,
                r.spacecraft_jacobi_drift_j,
            ]);
            cells.extend(&r.loads);
            let cells: Vec<String> = cells.iter().map(|x| format!("{x:.12e}")).collect();
            out.push_str(&cells.join(","));
            out.push('\n');
        }
        out
    }

    /// One quantity over the run.
    pub fn series(&self, pick: impl Fn(&Row) -> f64) -> Vec<f64> {
        self.rows.iter().map(pick).collect()
    }

    /// The row at the run's last state.
    pub fn last(&self) -> &Row {
        self.rows
            .last()
            .expect("a run has at least its first sample")
    }
}

/// The result of a run: the table and the summary.
#[derive(Debug)]
pub struct Report {
    /// Why the run ended.
    pub stop: StopReason,
    /// The samples.
    pub trajectory: Trajectory,
    /// What `summary.json` holds.
    pub summary: Summary,
    /// `control.json` and the control figure's paths, for a scenario with a `control` section.
    pub control: Option<crate::control::ControlReport>,
}

/// The root's orientation from `initial.orientation` (default aligned).
pub(crate) fn orientation(s: &Scenario) -> Result<[f64; 4], Error> {
    euler_parameters_of(
        "initial.orientation",
        "initial.orientation.",
        &s.initial.orientation,
    )
}

/// Euler parameters from an orientation given one of three ways (none: aligned); `group` names
/// the keys together, `prefix` is what precedes each key's own name in messages.
pub fn euler_parameters_of(
    group: &str,
    prefix: &str,
    o: &OrientationSpec,
) -> Result<[f64; 4], Error> {
    let key = |way: &str| format!("{prefix}{way}");
    match (&o.euler_parameters, &o.euler_321_deg, &o.euler_323_deg) {
        (None, None, None) => Ok([0.0, 0.0, 0.0, 1.0]),
        (Some(e), None, None) => {
            let k = key("euler_parameters");
            unit_euler_parameters(&k, vector::<4>(&k, e)?)
        }
        (None, Some(a), None) => Ok(euler_parameters_from_dcm(&dcm_from_321(
            vector::<3>(&key("euler_321_deg"), a)?.map(f64::to_radians),
        ))),
        (None, None, Some(a)) => Ok(euler_parameters_from_dcm(&dcm_from_323(
            vector::<3>(&key("euler_323_deg"), a)?.map(f64::to_radians),
        ))),
        _ => Err(Error::key(
            group,
            format!(
                "give only one of {}, {}, {}",
                key("euler_parameters"),
                key("euler_321_deg"),
                key("euler_323_deg")
            ),
        )),
    }
}

/// The body rates `initial.angular_velocity` gives (`body_rad_s` or the spin), root-frame
/// components (rad/s), without the sunlight frame's rate.
pub fn specified_rates(s: &Scenario) -> Result<Vector3<f64>, Error> {
    let w = &s.initial.angular_velocity;
    let rates = match (&w.body_rad_s, w.spin_rad_s, w.spin_axis) {
        (Some(_), Some(_), _) => {
            return Err(Error::key(
                "initial.angular_velocity",
                "give body_rad_s or spin_rad_s, not both",
            ))
        }
        (Some(v), None, _) => vector::<3>("initial.angular_velocity.body_rad_s", v)?,
        (None, Some(rate), axis) => {
            let axis = axis.unwrap_or(3);
            if !(1..=3).contains(&axis) {
                return Err(Error::key(
                    "initial.angular_velocity.spin_axis",
                    format!("must be 1, 2 or 3, found {axis}"),
                ));
            }
            let mut v = [0.0; 3];
            v[axis as usize - 1] = finite("initial.angular_velocity.spin_rad_s", rate)?;
            v
        }
        (None, None, Some(_)) => {
            return Err(Error::key(
                "initial.angular_velocity.spin_axis",
                "needs spin_rad_s",
            ))
        }
        (None, None, None) => [0.0; 3],
    };
    Ok(Vector3::from(rates))
}

/// omega^{a b} in root-frame components from `initial.angular_velocity` (rad/s).
fn angular_velocity(s: &Scenario, e: &[f64; 4]) -> Result<Vector3<f64>, Error> {
    let mut omega_ab = specified_rates(s)?;
    if s.initial.angular_velocity.track_sunlight {
        // The sunlight frame turns at -W_l about a3 relative to a.
        omega_ab += dcm_from_euler_parameters(e).transpose() * sunlight_frame_rate_rad_s();
    }
    Ok(omega_ab)
}

/// The root's part of the initial state from the scenario's `initial` block.
fn initial_conditions(s: &Scenario) -> Result<InitialConditions, Error> {
    let init = &s.initial;
    let orientation = orientation(s)?;
    let delta = match &init.delta_km {
        Some(d) => Vector3::from(vector::<3>("initial.delta_km", d)?) * 1e3,
        None => Vector3::zeros(),
    };
    let translation = match (&init.relative_velocity_m_s, &init.linear_speeds_m_s) {
        (Some(_), Some(_)) => {
            return Err(Error::key(
                "initial",
                "give relative_velocity_m_s or linear_speeds_m_s, not both",
            ))
        }
        (Some(v), None) => Translation::RelativeVelocity(Vector3::from(vector::<3>(
            "initial.relative_velocity_m_s",
            v,
        )?)),
        (None, Some(v)) => {
            Translation::LinearSpeeds(Vector3::from(vector::<3>("initial.linear_speeds_m_s", v)?))
        }
        (None, None) => Translation::RelativeVelocity(Vector3::zeros()),
    };
    Ok(InitialConditions {
        orientation,
        angular_velocity: angular_velocity(s, &orientation)?,
        delta,
        translation,
    })
}

pub(crate) fn environment(s: &Scenario) -> Result<Environment, Error> {
    let sail = match &s.environment.sail {
        Some(sail) => Some(SailEnvironment {
            ac: nonnegative("environment.sail.ac", sail.ac)?,
            reference: None,
        }),
        None => None,
    };
    Ok(Environment {
        gravity_gradient: s.environment.gravity_gradient,
        sail,
    })
}

/// The run's end time (s), given the reference's nondimensional period if any.
fn duration(s: &Scenario, period: Option<f64>) -> Result<f64, Error> {
    match (s.duration.revolutions, s.duration.days) {
        (Some(r), None) => {
            let p = period.ok_or_else(|| {
                Error::key(
                    "duration.revolutions",
                    "the reference is not periodic: give duration.days",
                )
            })?;
            let t_end = positive("duration.revolutions", r)? * p * t_star_s();
            if t_end > MAX_DURATION_DAYS * 86_400.0 {
                return Err(Error::key(
                    "duration.revolutions",
                    format!(
                        "{} revolutions are {} days; at most {} days (100 years) are flown",
                        rounded(r),
                        rounded(t_end / 86_400.0),
                        rounded(MAX_DURATION_DAYS)
                    ),
                ));
            }
            Ok(t_end)
        }
        (None, Some(d)) => {
            if positive("duration.days", d)? > MAX_DURATION_DAYS {
                return Err(Error::key(
                    "duration.days",
                    format!(
                        "{} days is too long; at most {} days (100 years) are flown",
                        rounded(d),
                        rounded(MAX_DURATION_DAYS)
                    ),
                ));
            }
            Ok(d * 86_400.0)
        }
        _ => Err(Error::key(
            "duration",
            "give exactly one of revolutions, days",
        )),
    }
}

fn output_times(s: &Scenario, t_end: f64, period_s: Option<f64>) -> Result<Vec<f64>, Error> {
    let dt = match (s.output.interval_revolutions, s.output.interval_s) {
        (Some(_), Some(_)) => {
            return Err(Error::key(
                "output",
                "give at most one of interval_revolutions, interval_s",
            ))
        }
        (Some(r), None) => {
            positive("output.interval_revolutions", r)?
                * period_s.ok_or_else(|| {
                    Error::key(
                        "output.interval_revolutions",
                        "the reference is not periodic",
                    )
                })?
        }
        (None, Some(dt)) => positive("output.interval_s", dt)?,
        (None, None) => t_end / 1000.0,
    };
    // A whole number of intervals up to rounding (0.01 / 0.001 is 9.999...).
    let n = (t_end / dt * (1.0 + 1e-12)).floor() as usize;
    if n > 5_000_000 {
        return Err(Error::key(
            "output",
            format!("{n} output samples is too many"),
        ));
    }
    let mut times: Vec<f64> = (0..=n).map(|k| (k as f64 * dt).min(t_end)).collect();
    if t_end - times[n] > 1e-9 * t_end {
        times.push(t_end);
    } else {
        times[n] = t_end;
    }
    Ok(times)
}

fn coupled_tolerances(s: &Scenario) -> Result<CoupledTolerances, Error> {
    let t = &s.tolerances;
    Ok(CoupledTolerances {
        rtol: {
            let rtol = positive("tolerances.rtol", t.rtol)?;
            if rtol < MIN_RTOL {
                return Err(Error::key(
                    "tolerances.rtol",
                    format!(
                        "{} is below {} (about 100 times the rounding of a double): DOP853 cannot meet it",
                        rounded(rtol),
                        rounded(MIN_RTOL)
                    ),
                ));
            }
            rtol
        },
        reference: positive("tolerances.atol_reference", t.atol_reference)?,
        attitude: positive("tolerances.atol_attitude", t.atol_attitude)?,
        translation: positive("tolerances.atol_translation", t.atol_translation)?,
    })
}

/// Flies a scenario with the model `M` (its parameters set from the scenario). `NX` and `NS`
/// are the coupled state sizes with an integrated and a stored reference.
pub fn run_model<
    M,
    const NQ: usize,
    const NU: usize,
    const NB: usize,
    const NA: usize,
    const NX: usize,
    const NS: usize,
>(
    s: &Scenario,
    loads: &[RegisteredLoad],
    progress: Progress,
) -> Result<Report, Error>
where
    M: KaneModel<NQ, NU, NB, NA> + Default + Sync,
{
    let model = configured::<M, NQ, NU, NB, NA>(s)?;
    match s.reference_mode {
        ReferenceMode::Integrated => fly::<M, NQ, NU, NB, NA, NX>(model, s, loads, progress),
        ReferenceMode::Stored => fly::<M, NQ, NU, NB, NA, NS>(model, s, loads, progress),
    }
}

/// The scenario's model with its parameters set and checked (`model.params`).
pub(crate) fn configured<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
    s: &Scenario,
) -> Result<M, Error>
where
    M: KaneModel<NQ, NU, NB, NA> + Default,
{
    let mut model = M::default();
    configure(&mut model, &s.model.kind, &s.model.params, omega_rad_s()).map_err(|e| match e {
        // The model's declaration, not its parameters.
        Error::Coupled(_) => e,
        e => Error::key("model.params", e.to_string()),
    })?;
    Ok(model)
}

/// The reference, its period (s) and the end time (s): the duration needs the period, and a
/// stored explicit reference needs the duration.
fn reference_and_duration(s: &Scenario) -> Result<(Reference, f64), Error> {
    let probe = reference(&s.reference, ReferenceMode::Integrated, None)?;
    let t_end = duration(s, probe.period)?;
    let refr = match s.reference_mode {
        ReferenceMode::Integrated => probe,
        ReferenceMode::Stored => reference(
            &s.reference,
            ReferenceMode::Stored,
            Some(t_end / t_star_s()),
        )?,
    };
    Ok((refr, t_end))
}

/// The scenario's `environment.loads`, built for model `M`.
pub(crate) fn user_loads<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
    s: &Scenario,
    registered: &[RegisteredLoad],
) -> Result<Vec<Arc<dyn LoadSource>>, Error>
where
    M: KaneModel<NQ, NU, NB, NA>,
{
    let info = ModelInfo::of::<M, NQ, NU, NB, NA>();
    s.environment
        .loads
        .iter()
        .enumerate()
        .map(|(i, spec)| {
            let key = format!("environment.loads[{i}]");
            let known = registered
                .iter()
                .find(|l| l.name == spec.kind)
                .ok_or_else(|| {
                    let names: Vec<&str> = registered.iter().map(|l| l.name).collect();
                    Error::key(
                        &key,
                        format!(
                            "unknown load `{}`; registered loads: {}",
                            spec.kind,
                            names.join(", ")
                        ),
                    )
                })?;
            (known.build)(&spec.params, &info).map_err(|e| Error::key(&key, e))
        })
        .collect()
}

fn fly<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize, const NX: usize>(
    model: M,
    s: &Scenario,
    loads: &[RegisteredLoad],
    progress: Progress,
) -> Result<Report, Error>
where
    M: KaneModel<NQ, NU, NB, NA> + Sync,
{
    let root = M::FLOATING_ROOT
        .ok_or_else(|| Error::key("model.kind", "the model has no floating root"))?;
    let (refr, t_end) = reference_and_duration(s)?;
    let period_s = refr.period.map(|p| p * t_star_s());
    let source = match refr.stored.clone() {
        Some(traj) => ReferenceSource::Stored(traj),
        None => ReferenceSource::Integrated(refr.dynamics),
    };
    let sources = user_loads::<M, NQ, NU, NB, NA>(s, loads)?;
    let system = CoupledSystem::new(model, environment(s)?, source)?.with_user_loads(sources);
    let (joint_q, joint_u) = joint_state::<M, NQ, NU, NB, NA>(s)?;
    let (q0, u0) = initial_conditions(s)?.state(system.model(), &root, joint_q, joint_u);
    let y0 = system.join::<NX>(&refr.state0, &q0, &u0)?;
    // A singular start (a body at a primary's center, a singular mass matrix) is named here,
    // not reported as an integration failure at t = 0.
    check_state(
        system.model(),
        [refr.state0[0], refr.state0[1], refr.state0[2]],
        &q0,
        &u0,
    )
    .map_err(|e| Error::key("initial", e.to_string()))?;
    let km = |key: &str, x: Option<f64>| x.map(|v| positive(key, v).map(|v| v * 1e3)).transpose();
    if let Some(r) = s.stop.rectify_above_km {
        if positive("stop.rectify_above_km", r)? < MIN_RECTIFY_KM {
            return Err(Error::key(
                "stop.rectify_above_km",
                format!(
                    "{} km is below the smallest threshold, {} km (1 m): the run would rectify on every step",
                    rounded(r),
                    rounded(MIN_RECTIFY_KM)
                ),
            ));
        }
    }
    let opts = RunOptions {
        t0: 0.0,
        t_end,
        tolerances: coupled_tolerances(s)?.per_component::<NQ, NU, NX>(&root),
        output_times: output_times(s, t_end, period_s)?,
        max_delta_m: km("stop.max_delta_km", s.stop.max_delta_km)?,
        rectify_above_m: km("stop.rectify_above_km", s.stop.rectify_above_km)?,
        max_steps: s.tolerances.max_steps,
        interrupt: crate::interrupt::flag(),
    };
    let started = Instant::now();
    let (result, control) = match &s.control {
        None => (run(&system, y0, &opts, &mut |t| progress(t, t_end))?, None),
        Some(spec) => {
            let reference = match &refr.stored {
                Some(traj) => traj.clone(),
                None => ReferenceTrajectory::periodic(
                    &periodic_orbit(&s.reference)?
                        .ok_or_else(|| Error::key("control", "needs a periodic sail reference"))?,
                )?,
            };
            let (result, report) = crate::control::fly(
                &system,
                s,
                spec,
                &reference,
                (q0, u0),
                y0,
                &opts,
                &mut |t| progress(t, t_end),
            )?;
            (result, Some(report))
        }
    };
    let wall = started.elapsed().as_secs_f64();
    let trajectory = tabulate(&system, &root, &refr, &result, period_s);
    let summary = summarize(s, &refr, t_end, period_s, &trajectory, &result, wall);
    Ok(Report {
        stop: result.stop,
        trajectory,
        summary,
        control,
    })
}

/// The samples of a run as rows, the last at the run's last state.
fn tabulate<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
    system: &CoupledSystem<M, NQ, NU, NB, NA>,
    root: &FloatingRoot,
    refr: &Reference,
    result: &RunResult<NQ, NU>,
    period_s: Option<f64>,
) -> Trajectory
where
    M: KaneModel<NQ, NU, NB, NA>,
{
    let joints = joint_columns::<M, NQ, NU, NB, NA>();
    let mut samples: Vec<&Sample<NQ, NU>> = result.samples.iter().collect();
    if samples
        .last()
        .is_none_or(|l| l.t < result.last.t * (1.0 - 1e-12))
    {
        samples.push(&result.last);
    }
    let jacobi0 = system.reference_jacobi(&refr.state0);
    // J and its split, formed once per sample (J is the sum of the parts).
    let own0 = samples
        .first()
        .and_then(|s0| system.coupled_jacobi_parts(s0));
    // A rectification re-bases the reference, and with it the split of J.
    let rebased = |t: f64| result.rectifications.first().is_some_and(|&r| t >= r);
    let mut un321 = Unwrapper::<3>::new();
    let mut un323 = Unwrapper::<3>::new();
    let rows = samples
        .iter()
        .map(|smp| {
            let e = root.orientation.map(|i| smp.q[i]);
            let c = dcm_from_euler_parameters(&normalized_euler_parameters(&e));
            let d = Vector3::from_fn(|i, _| smp.q[root.position[i]]) / 1e3;
            // After a rectification the reference is a new trajectory: drift is not defined.
            let jacobi = if result.rectifications.is_empty() {
                jacobi0.zip(system.reference_jacobi(&smp.reference))
            } else {
                None
            };
            let parts = own0.zip(system.coupled_jacobi_parts(smp));
            let coupled = parts.map(|(a, b)| (a.orbit + a.spacecraft, b.orbit + b.spacecraft));
            let own = parts.filter(|_| !rebased(smp.t));
            Row {
                t_s: smp.t,
                revolutions: period_s.map_or(f64::NAN, |p| smp.t / p),
                angles_321_deg: un321.unwrap(angles_321(&c)).map(f64::to_degrees),
                angles_323_deg: un323.unwrap(angles_323(&c)).map(f64::to_degrees),
                joints: joints.iter().map(|&(q, _, k)| smp.q[q] * k).collect(),
                delta_km: [d.x, d.y, d.z],
                delta_norm_km: d.norm(),
                reference_km: std::array::from_fn(|i| smp.reference[i] * L_STAR_KM),
                u: smp.u.iter().copied().collect(),
                euler_norm_error: euler_norm_error(root, M::JOINTS, &smp.q),
                reference_jacobi_drift: jacobi.map_or(f64::NAN, |(a, b)| b - a),
                coupled_jacobi_relative_drift: coupled.map_or(f64::NAN, |(a, b)| (b - a) / a.abs()),
                spacecraft_jacobi_drift_j: own
                    .map_or(f64::NAN, |(a, b)| b.spacecraft - a.spacecraft),
                loads: load_outputs(system, smp).into_iter().map(|o| o.2).collect(),
            }
        })
        .collect();
    let mut names = ColumnNames::new();
    let joint_columns = claim_joint_columns(&mut names, &joints);
    let speed_columns = speed_columns::<M, NQ, NU, NB, NA>()
        .iter()
        .map(|n| names.claim(n, "speed_"))
        .collect();
    let load_columns = samples
        .first()
        .map(|smp| {
            load_outputs(system, smp)
                .into_iter()
                .map(|(source, name, _)| names.claim(&name, &format!("load{}_", source + 1)))
                .collect()
        })
        .unwrap_or_default();
    let joint_ranges = joints
        .iter()
        .map(|&(q, _, factor)| {
            let (a, b) = (result.ranges.min[q] * factor, result.ranges.max[q] * factor);
            [a.min(b), a.max(b)]
        })
        .collect();
    Trajectory {
        joint_columns,
        joint_ranges,
        speed_columns,
        load_columns,
        rows,
    }
}

/// The joint columns' names in `trajectory.csv` (the first the table claims after its fixed
/// columns, so they depend on the model alone).
fn claim_joint_columns(names: &mut ColumnNames, joints: &[(usize, String, f64)]) -> Vec<String> {
    joints.iter().map(|j| names.claim(&j.1, "joint_")).collect()
}

/// The joint columns of model `M`'s `trajectory.csv`, as every run of it names them.
pub fn joint_column_names<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
) -> Vec<String>
where
    M: KaneModel<NQ, NU, NB, NA>,
{
    claim_joint_columns(
        &mut ColumnNames::new(),
        &joint_columns::<M, NQ, NU, NB, NA>(),
    )
}

/// Every user load source's outputs at a sample, in source order: (the source's index, name,
/// value).
fn load_outputs<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
    system: &CoupledSystem<M, NQ, NU, NB, NA>,
    smp: &Sample<NQ, NU>,
) -> Vec<(usize, String, f64)>
where
    M: KaneModel<NQ, NU, NB, NA>,
{
    if system.user_loads.is_empty() {
        return Vec::new();
    }
    let kinematics = system.model().kinematics(&smp.q, &smp.u);
    let ctx = LoadContext {
        t: smp.t,
        reference: &smp.reference,
        q: smp.q.as_slice(),
        u: smp.u.as_slice(),
        kinematics: &kinematics,
        mass: &system.mass,
    };
    system
        .user_loads
        .iter()
        .enumerate()
        .flat_map(|(k, source)| {
            source
                .outputs(&ctx)
                .into_iter()
                .map(move |(name, value)| (k, name, value))
        })
        .collect()
}

/// Largest |x| of a column, `None` if no row defines it.
fn max_abs(t: &Trajectory, pick: impl Fn(&Row) -> f64) -> Option<f64> {
    t.rows
        .iter()
        .map(pick)
        .filter(|x| !x.is_nan())
        .map(f64::abs)
        .reduce(f64::max)
}

/// What to check after a stop whose usual cause is in the scenario, for the command's message
/// (not for `summary.json` or a sweep's table, which hold the stop alone).
pub fn stop_advice(stop: &StopReason) -> Option<&'static str> {
    match stop {
        StopReason::Crawling { .. } => Some("fast or growing motion does this: a stiff spring, an unstable controller, a rate or angle in the wrong unit; check those, or raise tolerances.max_steps"),
        _ => None,
    }
}

/// The `stop` of `summary.json`.
pub fn stop_text(stop: &StopReason) -> String {
    match *stop {
        StopReason::Finished => "finished".into(),
        StopReason::DeltaExceeded { t, delta_m } => {
            format!("|delta| reached {:.3} km at t = {t:.1} s", delta_m / 1e3)
        }
        StopReason::Collision {
            t,
            primary,
            reference,
        } => format!(
            "collision: {} reached the surface of {primary} at t = {t:.1} s",
            if reference {
                "the reference point O"
            } else {
                "the center of mass G*"
            }
        ),
        StopReason::MaxSteps { t, max_steps } => format!(
            "step budget tolerances.max_steps = {max_steps} reached at t = {t:.1} s"
        ),
        StopReason::Crawling {
            t,
            step_s,
            projected,
        } => format!(
            "the run crawls: at t = {t:.1} s its steps average {} s, so the rest would take about {} steps, more than {} times tolerances.max_steps",
            rounded(step_s),
            rounded(projected),
            kane_runtime::coupled::simulate::CRAWL_FACTOR
        ),
        StopReason::RectificationStalled { t } => format!(
            "rectification made no progress: {} rectifications in a row less than {} steps apart, the last at t = {t:.1} s",
            kane_runtime::coupled::simulate::MAX_STALLED_RECTIFICATIONS,
            kane_runtime::coupled::simulate::MIN_STEPS_BETWEEN_RECTIFICATIONS
        ),
        StopReason::IntegrationFailed { t, cause } => {
            format!("integration failed after t = {t:.1} s: {cause}")
        }
        StopReason::Interrupted { t } => format!("interrupted at t = {t:.1} s"),
    }
}

fn summarize<const NQ: usize, const NU: usize>(
    s: &Scenario,
    refr: &Reference,
    t_end: f64,
    period_s: Option<f64>,
    trajectory: &Trajectory,
    result: &RunResult<NQ, NU>,
    wall: f64,
) -> Summary {
    let mut extremes = Extremes::default();
    for (k, row) in trajectory.rows.iter().enumerate() {
        extremes.include(row, k == 0);
    }
    let joint_extremes = trajectory
        .joint_columns
        .iter()
        .cloned()
        .zip(trajectory.joint_ranges.iter().copied())
        .collect();
    let stats = result.stats;
    Summary {
        name: s.name.clone(),
        model: s.model.kind.clone(),
        reference_mode: s.reference_mode,
        reference_state0: refr.state0.iter().copied().collect(),
        reference_period_days: period_s.map(|p| p / 86_400.0),
        duration_s: t_end,
        partial: result.stop.is_partial(),
        stop: stop_text(&result.stop),
        final_time_s: result.last.t,
        final_q: result.last.q.iter().copied().collect(),
        final_u: result.last.u.iter().copied().collect(),
        max_delta_km: max_abs(trajectory, |r| r.delta_norm_km).unwrap_or(0.0),
        extremes_deg: extremes,
        joint_extremes,
        max_euler_norm_error: max_abs(trajectory, |r| r.euler_norm_error).unwrap_or(0.0),
        max_reference_jacobi_drift: max_abs(trajectory, |r| r.reference_jacobi_drift),
        max_coupled_jacobi_relative_drift: max_abs(trajectory, |r| r.coupled_jacobi_relative_drift),
        max_spacecraft_jacobi_drift_j: max_abs(trajectory, |r| r.spacecraft_jacobi_drift_j),
        accepted_steps: stats.accepted,
        rejected_steps: stats.rejected,
        rhs_evaluations: stats.evaluations,
        rectifications_s: result.rectifications.clone(),
        wall_time_s: wall,
        steps_per_second: stats.accepted as f64 / wall.max(1e-9),
        evaluations_per_second: stats.evaluations as f64 / wall.max(1e-9),
    }
}

#[cfg(test)]
mod tests {
    use super::ColumnNames;

    #[test]
    fn joint_ranges_are_written_in_the_tables_order() {
        #[derive(serde::Serialize)]
        struct Ranges {
            #[serde(serialize_with = "super::as_map")]
            joint_extremes: Vec<(String, [f64; 2])>,
        }
        let r = Ranges {
            joint_extremes: vec![("w_deg".into(), [-1.0, 2.0]), ("a_m".into(), [0.0, 0.5])],
        };
        assert_eq!(
            serde_json::to_string(&r).unwrap(),
            r#"{"joint_extremes":{"w_deg":[-1.0,2.0],"a_m":[0.0,0.5]}}"#
        );
    }

    #[test]
    fn column_names_never_repeat() {
        let mut names = ColumnNames::new();
        // A joint angle `phi` against the 3-2-1 angle, twice over.
        assert_eq!(names.claim("phi_deg", "joint_"), "joint_phi_deg");
        assert_eq!(names.claim("beta_deg", "joint_"), "beta_deg");
        assert_eq!(
            names.claim("joint_phi_deg", "joint_"),
            "joint_joint_phi_deg"
        );
        assert_eq!(names.claim("u1_rad_s", "speed_"), "u1_rad_s");
        // Two sources with the same output; a third whose prefixed name is taken as well.
        assert_eq!(names.claim("error_deg", "load1_"), "error_deg");
        assert_eq!(names.claim("error_deg", "load2_"), "load2_error_deg");
        assert_eq!(
            names.claim("load2_error_deg", "load3_"),
            "load3_load2_error_deg"
        );
        assert_eq!(names.claim("error_deg", "load2_"), "load2_error_deg_2");
    }
}
