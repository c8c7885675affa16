//! A scenario turned into a coupled run: reference orbit, initial state, tolerances, outputs
//! (the rows of `trajectory.csv` and the facts of `summary.json`).

use std::time::Instant;

use kane_runtime::attitude::{
    angles_321, angles_323, dcm_from_321, dcm_from_323, dcm_from_euler_parameters,
    euler_parameters_from_dcm, Unwrapper,
};
use kane_runtime::constants::{omega_rad_s, t_star_s, L_STAR_KM, SUNLIGHT_RATE};
use kane_runtime::coupled::{
    monitor::euler_norm_error, run, CoupledSystem, ReferenceSource, RunOptions, Sample, StopReason,
};
use kane_runtime::cr3bp::{
    halo_orbit, lyapunov_orbit, sail_orbit, Branch, Cr3bp, Dynamics, LibrationPoint,
    ReferenceTrajectory, State,
};
use kane_runtime::integrate::{Tolerance, Tolerances};
use kane_runtime::loads::{Environment, SailEnvironment};
use kane_runtime::nalgebra::{SVector, Vector3};
use kane_runtime::KaneModel;
use serde::Serialize;

use crate::derivative::configure;
use crate::scenario::{
    finite, key_error, positive, vector, ReferenceMode, ReferenceSpec, Scenario, ScenarioError,
};
use crate::{LockedTwoBody, RigidBody, TwoBody};

/// The reference orbit of a scenario.
pub struct Reference {
    pub dynamics: Dynamics,
    pub state0: State,
    /// Nondimensional period, if periodic.
    pub period: Option<f64>,
    pub stored: Option<ReferenceTrajectory>,
}

/// Builds the reference orbit (and its stored trajectory when asked).
pub fn reference(
    spec: &ReferenceSpec,
    mode: ReferenceMode,
    t_end_nd: Option<f64>,
) -> Result<Reference, ScenarioError> {
    let model = Cr3bp::default();
    let point = |p: &str| {
        p.parse::<LibrationPoint>()
            .map_err(|e| key_error("reference.point", e.to_string()))
    };
    let orbit = match spec {
        ReferenceSpec::Halo {
            point: p,
            branch,
            az_km,
        } => {
            let b: Branch = branch
                .parse()
                .map_err(|e: kane_runtime::cr3bp::UnknownBranch| {
                    key_error("reference.branch", e.to_string())
                })?;
            Some(halo_orbit(
                &model,
                point(p)?,
                b,
                positive("reference.az_km", *az_km)?,
            )?)
        }
        ReferenceSpec::Lyapunov { point: p, ay_km } => Some(lyapunov_orbit(
            &model,
            point(p)?,
            positive("reference.ay_km", *ay_km)?,
        )?),
        ReferenceSpec::Sail { point: p, ac } => Some(sail_orbit(
            &model,
            point(p)?,
            positive("reference.ac", *ac)?,
        )?),
        ReferenceSpec::State { .. } => None,
    };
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
                key_error("duration", "a stored explicit reference needs a duration")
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

/// Everything `kane run` writes.
#[derive(Debug, Serialize)]
pub struct Summary {
    pub name: Option<String>,
    pub model: String,
    pub reference_mode: ReferenceMode,
    pub reference_state0: Vec<f64>,
    pub reference_period_days: Option<f64>,
    pub duration_s: f64,
    pub stop: String,
    pub final_time_s: f64,
    pub final_q: Vec<f64>,
    pub final_u: Vec<f64>,
    pub max_delta_km: f64,
    pub extremes_deg: Extremes,
    pub max_euler_norm_error: f64,
    pub max_reference_jacobi_drift: Option<f64>,
    /// Largest |J - J0| / |J0| of the coupled Jacobi integral (conservative scenarios only).
    pub max_coupled_jacobi_relative_drift: Option<f64>,
    pub accepted_steps: usize,
    pub rejected_steps: usize,
    pub rhs_evaluations: usize,
    pub rectifications_s: Vec<f64>,
    pub wall_time_s: f64,
    pub steps_per_second: f64,
    pub evaluations_per_second: f64,
}

#[derive(Debug, Serialize, Default)]
pub struct Extremes {
    pub theta: [f64; 2],
    pub phi: [f64; 2],
    pub psi: [f64; 2],
    pub alpha: [f64; 2],
    pub zeta: [f64; 2],
    pub gamma: [f64; 2],
}

/// The result of a run: a table (header and rows) and the summary.
pub struct Report {
    pub header: Vec<String>,
    pub rows: Vec<Vec<f64>>,
    pub summary: Summary,
}

impl Report {
    /// A column by name.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.header.iter().position(|h| h == name)?;
        Some(self.rows.iter().map(|r| r[i]).collect())
    }

    pub fn csv(&self) -> String {
        let mut out = self.header.join(",");
        out.push('\n');
        for r in &self.rows {
            let cells: Vec<String> = r.iter().map(|x| format!("{x:.12e}")).collect();
            out.push_str(&cells.join(","));
            out.push('\n');
        }
        out
    }
}

fn tolerances<const NQ: usize, const NU: usize, const NX: usize>(
    s: &Scenario,
    root: &kane_runtime::FloatingRoot,
) -> Result<Tolerances<NX>, ScenarioError> {
    let t = &s.tolerances;
    positive("tolerances.rtol", t.rtol)?;
    let r = NX - NQ - NU;
    let mut atol =
        SVector::<f64, NX>::from_element(positive("tolerances.atol_attitude", t.atol_attitude)?);
    for i in 0..r {
        atol[i] = positive("tolerances.atol_reference", t.atol_reference)?;
    }
    let tr = positive("tolerances.atol_translation", t.atol_translation)?;
    for &i in &root.position {
        atol[r + i] = tr;
    }
    for &i in &root.linear {
        atol[r + NQ + i] = tr;
    }
    Ok(Tolerances {
        rtol: Tolerance::Scalar(t.rtol),
        atol: Tolerance::PerComponent(atol),
    })
}

/// Indices of the joint coordinates in q and joint speeds in u (everything but the root's).
fn joint_indices<const NQ: usize, const NU: usize>(
    root: &kane_runtime::FloatingRoot,
) -> (Vec<usize>, Vec<usize>) {
    let q = (0..NQ)
        .filter(|i| !root.orientation.contains(i) && !root.position.contains(i))
        .collect();
    let u = (0..NU)
        .filter(|i| !root.angular.contains(i) && !root.linear.contains(i))
        .collect();
    (q, u)
}

/// The model's state at t = 0 from the scenario's `initial` block.
fn initial_state<M: KaneModel<NQ, NU, NB>, const NQ: usize, const NU: usize, const NB: usize>(
    model: &M,
    s: &Scenario,
    root: &kane_runtime::FloatingRoot,
) -> Result<(SVector<f64, NQ>, SVector<f64, NU>), ScenarioError> {
    let init = &s.initial;
    let o = &init.orientation;
    let given = [
        o.euler_parameters.is_some(),
        o.euler_321_deg.is_some(),
        o.euler_323_deg.is_some(),
    ];
    if given.iter().filter(|&&g| g).count() > 1 {
        return Err(key_error(
            "initial.orientation",
            "give only one of euler_parameters, euler_321_deg, euler_323_deg",
        ));
    }
    let e = if let Some(e) = &o.euler_parameters {
        let e = vector::<4>("initial.orientation.euler_parameters", e)?;
        let n = e.iter().map(|x| x * x).sum::<f64>().sqrt();
        if (n - 1.0).abs() > 1e-6 {
            return Err(key_error(
                "initial.orientation.euler_parameters",
                format!("|eps| = {n} is not 1 (within 1e-6)"),
            ));
        }
        e
    } else if let Some(a) = &o.euler_321_deg {
        euler_parameters_from_dcm(&dcm_from_321(
            vector::<3>("initial.orientation.euler_321_deg", a)?.map(f64::to_radians),
        ))
    } else if let Some(a) = &o.euler_323_deg {
        euler_parameters_from_dcm(&dcm_from_323(
            vector::<3>("initial.orientation.euler_323_deg", a)?.map(f64::to_radians),
        ))
    } else {
        [0.0, 0.0, 0.0, 1.0]
    };
    let w = &init.angular_velocity;
    let omega_ab = match (&w.body_rad_s, w.spin_rad_s) {
        (Some(_), Some(_)) => {
            return Err(key_error(
                "initial.angular_velocity",
                "give body_rad_s or spin_rad_s, not both",
            ))
        }
        (Some(v), None) => vector::<3>("initial.angular_velocity.body_rad_s", v)?,
        (None, Some(rate)) => {
            let axis = w.spin_axis.unwrap_or(3);
            if !(1..=3).contains(&axis) {
                return Err(key_error(
                    "initial.angular_velocity.spin_axis",
                    format!("must be 1, 2 or 3, found {axis}"),
                ));
            }
            let mut v = [0.0; 3];
            v[axis as usize - 1] = finite("initial.angular_velocity.spin_rad_s", rate)?;
            v
        }
        (None, None) => {
            if w.spin_axis.is_some() {
                return Err(key_error(
                    "initial.angular_velocity.spin_axis",
                    "needs spin_rad_s",
                ));
            }
            [0.0; 3]
        }
    };
    let c_ab = dcm_from_euler_parameters(&e);
    let omega_ab = if w.track_sunlight {
        let l_rate = c_ab.transpose() * Vector3::new(0.0, 0.0, -SUNLIGHT_RATE / t_star_s());
        [0, 1, 2].map(|k| omega_ab[k] + l_rate[k])
    } else {
        omega_ab
    };
    let (joint_q, joint_u) = joint_indices::<NQ, NU>(root);
    let mut q = SVector::<f64, NQ>::zeros();
    let mut u = SVector::<f64, NU>::zeros();
    for k in 0..4 {
        q[root.orientation[k]] = e[k];
    }
    for k in 0..3 {
        u[root.angular[k]] = omega_ab[k];
    }
    match (&init.joint, joint_q.as_slice(), joint_u.as_slice()) {
        (None, _, _) => {}
        (Some(j), [qa], [ua]) => {
            q[*qa] = finite("initial.joint.angle_deg", j.angle_deg)?.to_radians();
            u[*ua] = finite("initial.joint.rate_rad_s", j.rate_rad_s)?;
        }
        (Some(_), _, _) => {
            return Err(key_error(
                "initial.joint",
                format!("model `{}` has no single free joint", s.model.kind),
            ))
        }
    }
    let delta = match &init.delta_km {
        Some(d) => vector::<3>("initial.delta_km", d)?,
        None => [0.0; 3],
    };
    for k in 0..3 {
        q[root.position[k]] = delta[k] * 1e3;
    }
    let target = match &init.relative_velocity_m_s {
        Some(v) => Vector3::from(vector::<3>("initial.relative_velocity_m_s", v)?),
        None => Vector3::zeros(),
    };
    // g' = C_ab u_lin + (terms without u_lin): solve for the root's velocity relative to O.
    let g_rate = |qd: &SVector<f64, NQ>| Vector3::from_fn(|i, _| qd[root.position[i]]);
    let free = g_rate(&model.qdot(&q, &u));
    let v = c_ab.transpose() * (target - free);
    for k in 0..3 {
        u[root.linear[k]] = v[k];
    }
    Ok((q, u))
}

fn environment(s: &Scenario) -> Result<Environment, ScenarioError> {
    let sail = match &s.environment.sail {
        Some(sail) => Some(SailEnvironment {
            ac: finite("environment.sail.ac", sail.ac)?,
            reference: None,
        }),
        None => None,
    };
    Ok(Environment {
        gravity_gradient: s.environment.gravity_gradient,
        sail,
    })
}

/// The run's end time (s) and the nondimensional period if any.
fn duration(s: &Scenario, period: Option<f64>) -> Result<f64, ScenarioError> {
    match (s.duration.revolutions, s.duration.days) {
        (Some(r), None) => {
            let p = period.ok_or_else(|| {
                key_error(
                    "duration.revolutions",
                    "the reference is not periodic: give duration.days",
                )
            })?;
            Ok(positive("duration.revolutions", r)? * p * t_star_s())
        }
        (None, Some(d)) => Ok(positive("duration.days", d)? * 86_400.0),
        _ => Err(key_error(
            "duration",
            "give exactly one of revolutions, days",
        )),
    }
}

fn output_times(
    s: &Scenario,
    t_end: f64,
    period_s: Option<f64>,
) -> Result<Vec<f64>, ScenarioError> {
    let dt = match (s.output.interval_revolutions, s.output.interval_s) {
        (Some(_), Some(_)) => {
            return Err(key_error(
                "output",
                "give at most one of interval_revolutions, interval_s",
            ))
        }
        (Some(r), None) => {
            positive("output.interval_revolutions", r)?
                * period_s.ok_or_else(|| {
                    key_error(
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
        return Err(key_error(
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

fn run_model<M, const NQ: usize, const NU: usize, const NB: usize, const NX: usize>(
    mut model: M,
    s: &Scenario,
    progress: &mut dyn FnMut(f64, f64),
) -> Result<Report, ScenarioError>
where
    M: KaneModel<NQ, NU, NB>,
{
    configure(&mut model, &s.model.kind, &s.model.params)?;
    if let Some(rate) = M::RATE_PARAMETER {
        model.set_parameter(rate, omega_rad_s());
    }
    let root = M::FLOATING_ROOT
        .ok_or_else(|| key_error("model.kind", "the model has no floating root"))?;
    // The duration needs the period; a stored explicit reference needs the duration.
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
    let period_s = refr.period.map(|p| p * t_star_s());
    let source = match refr.stored.clone() {
        Some(traj) => ReferenceSource::Stored(traj),
        None => ReferenceSource::Integrated(refr.dynamics),
    };
    let system = CoupledSystem::new(model, environment(s)?, source)?;
    let (q0, u0) = initial_state(&system.model, s, &root)?;
    let y0 = system.join::<NX>(&refr.state0, &q0, &u0)?;
    let km = |key: &str, x: Option<f64>| x.map(|v| positive(key, v).map(|v| v * 1e3)).transpose();
    let opts = RunOptions {
        t0: 0.0,
        t_end,
        tolerances: tolerances::<NQ, NU, NX>(s, &root)?,
        output_times: output_times(s, t_end, period_s)?,
        max_delta_m: km("stop.max_delta_km", s.stop.max_delta_km)?,
        rectify_above_m: km("stop.rectify_above_km", s.stop.rectify_above_km)?,
        max_steps: s.tolerances.max_steps,
    };
    let started = Instant::now();
    let result = run(&system, y0, &opts, &mut |t| progress(t, t_end))?;
    let wall = started.elapsed().as_secs_f64();

    // Table.
    let (joint_q, _) = joint_indices::<NQ, NU>(&root);
    let mut header: Vec<String> = [
        "t_s",
        "revolutions",
        "theta_deg",
        "phi_deg",
        "psi_deg",
        "alpha_deg",
        "zeta_deg",
        "gamma_deg",
    ]
    .map(String::from)
    .to_vec();
    header.extend(joint_q.iter().map(|&i| format!("{}_deg", M::Q_NAMES[i])));
    header.extend(
        [
            "delta_x_km",
            "delta_y_km",
            "delta_z_km",
            "delta_km",
            "reference_x_km",
            "reference_y_km",
            "reference_z_km",
        ]
        .map(String::from),
    );
    header.extend(M::U_NAMES.iter().map(|n| n.to_string()));
    header.extend(
        [
            "euler_norm_error",
            "reference_jacobi_drift",
            "coupled_jacobi_relative_drift",
        ]
        .map(String::from),
    );
    let mut un321 = Unwrapper::<3>::new();
    let mut un323 = Unwrapper::<3>::new();
    let mut unjoint: Vec<Unwrapper<1>> = joint_q.iter().map(|_| Unwrapper::new()).collect();
    let jacobi0 = system.reference_jacobi(&refr.state0);
    let coupled0 = result
        .samples
        .first()
        .and_then(|s0| system.coupled_jacobi(s0));
    let mut rows = Vec::with_capacity(result.samples.len());
    let mut ext = Extremes::default();
    let mut max_delta = 0.0f64;
    let mut max_norm = 0.0f64;
    let mut max_jacobi: Option<f64> = None;
    let mut max_coupled: Option<f64> = None;
    let mut samples: Vec<&Sample<NQ, NU>> = result.samples.iter().collect();
    if samples
        .last()
        .is_none_or(|l| l.t < result.last.t * (1.0 - 1e-12))
    {
        samples.push(&result.last);
    }
    let track = |range: &mut [f64; 2], x: f64, first: bool| {
        if first {
            *range = [x, x];
        } else {
            range[0] = range[0].min(x);
            range[1] = range[1].max(x);
        }
    };
    for (k, smp) in samples.iter().enumerate() {
        let e = root.orientation.map(|i| smp.q[i]);
        let c = dcm_from_euler_parameters(&kane_runtime::attitude::normalized_euler_parameters(&e));
        let a321 = un321.unwrap(angles_321(&c)).map(f64::to_degrees);
        let a323 = un323.unwrap(angles_323(&c)).map(f64::to_degrees);
        let d = Vector3::from_fn(|i, _| smp.q[root.position[i]]) / 1e3;
        let first = k == 0;
        for (range, x) in [
            (&mut ext.theta, a321[0]),
            (&mut ext.phi, a321[1]),
            (&mut ext.psi, a321[2]),
            (&mut ext.alpha, a323[0]),
            (&mut ext.zeta, a323[1]),
            (&mut ext.gamma, a323[2]),
        ] {
            track(range, x, first);
        }
        let mut row = vec![smp.t, period_s.map_or(f64::NAN, |p| smp.t / p)];
        row.extend(a321);
        row.extend(a323);
        for (j, &i) in joint_q.iter().enumerate() {
            row.push(unjoint[j].unwrap([smp.q[i]])[0].to_degrees());
        }
        row.extend([d.x, d.y, d.z, d.norm()]);
        row.extend((0..3).map(|i| smp.reference[i] * L_STAR_KM));
        row.extend(smp.u.iter());
        let norm = euler_norm_error(&root, &smp.q);
        // After a rectification the reference is a new trajectory: drift is not defined.
        let jac = if result.rectifications.is_empty() {
            jacobi0
                .zip(system.reference_jacobi(&smp.reference))
                .map(|(a, b)| b - a)
        } else {
            None
        };
        let coupled = coupled0
            .zip(system.coupled_jacobi(smp))
            .map(|(a, b)| (b - a) / a.abs());
        row.extend([norm, jac.unwrap_or(f64::NAN), coupled.unwrap_or(f64::NAN)]);
        max_delta = max_delta.max(d.norm());
        max_norm = max_norm.max(norm);
        max_jacobi = jac.map(|j| max_jacobi.unwrap_or(0.0).max(j.abs()));
        max_coupled = coupled.map(|j| max_coupled.unwrap_or(0.0).max(j.abs()));
        rows.push(row);
    }
    let stats = result.stats;
    let summary = Summary {
        name: s.name.clone(),
        model: s.model.kind.clone(),
        reference_mode: s.reference_mode,
        reference_state0: refr.state0.iter().copied().collect(),
        reference_period_days: period_s.map(|p| p / 86_400.0),
        duration_s: t_end,
        stop: match result.stop {
            StopReason::Finished => "finished".into(),
            StopReason::DeltaExceeded { t, delta_m } => {
                format!("|delta| reached {:.3} km at t = {t:.1} s", delta_m / 1e3)
            }
        },
        final_time_s: result.last.t,
        final_q: result.last.q.iter().copied().collect(),
        final_u: result.last.u.iter().copied().collect(),
        max_delta_km: max_delta,
        extremes_deg: ext,
        max_euler_norm_error: max_norm,
        max_reference_jacobi_drift: max_jacobi,
        max_coupled_jacobi_relative_drift: max_coupled,
        accepted_steps: stats.accepted,
        rejected_steps: stats.rejected,
        rhs_evaluations: stats.evaluations,
        rectifications_s: result.rectifications.clone(),
        wall_time_s: wall,
        steps_per_second: stats.accepted as f64 / wall.max(1e-9),
        evaluations_per_second: stats.evaluations as f64 / wall.max(1e-9),
    };
    Ok(Report {
        header,
        rows,
        summary,
    })
}

/// Runs a scenario. `progress(t, t_end)` is called after every accepted step (s).
pub fn run_scenario(
    s: &Scenario,
    progress: &mut dyn FnMut(f64, f64),
) -> Result<Report, ScenarioError> {
    let integrated = s.reference_mode == ReferenceMode::Integrated;
    let zero_two = TwoBody::zeroed();
    match (s.model.kind.as_str(), integrated) {
        ("rigid_body", true) => run_model::<_, 7, 6, 1, 19>(RigidBody::zeroed(), s, progress),
        ("rigid_body", false) => run_model::<_, 7, 6, 1, 13>(RigidBody::zeroed(), s, progress),
        ("two_body", true) => run_model::<_, 8, 7, 2, 21>(zero_two, s, progress),
        ("two_body", false) => run_model::<_, 8, 7, 2, 15>(zero_two, s, progress),
        ("locked_two_body", true) => {
            run_model::<_, 7, 6, 2, 19>(LockedTwoBody::from(zero_two), s, progress)
        }
        ("locked_two_body", false) => {
            run_model::<_, 7, 6, 2, 13>(LockedTwoBody::from(zero_two), s, progress)
        }
        (other, _) => Err(key_error(
            "model.kind",
            format!("unknown model `{other}`; expected rigid_body, two_body or locked_two_body"),
        )),
    }
}
