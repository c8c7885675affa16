//! Turn-and-hold corrections in `kane run`: the scenario's `control` section checked and turned
//! into a plan, the controlled flight, `control.json`, and the paths the control figure draws
//! (paper Figs. 25-27).

use kane_runtime::constants::{t_star_s, L_STAR_KM};
use kane_runtime::control::{
    fly_station_keeping, fly_turn_and_hold, BoxHalfWidths, ControlError, ControlledRun,
    CoupledSegments, DesignModel, FiniteDifferenceSteps, Hold, Replan, SolverOptions,
    StationKeepingPlan, TurnAndHold, TurnAndHoldPlan, MAX_PATCH_POINTS,
};
use kane_runtime::coupled::{CoupledSystem, RunOptions, RunResult};
use kane_runtime::cr3bp::{Forcing, ReferenceTrajectory, State};
use kane_runtime::nalgebra::{SVector, Vector3};
use kane_runtime::KaneModel;
use serde::Serialize;

use crate::error::Error;
use crate::scenario::{BoxSpec, ControlSpec, DesignModelSpec, ReferenceMode, Scenario};
use crate::validate::finite;
use kane_runtime::display::rounded;

/// Newton iterations of a design with the coupled model: each costs 19 coupled runs per
/// segment, so the budget is smaller than the decoupled design's 100.
pub const COUPLED_NEWTON_ITERATIONS: usize = 25;

/// A time with G*'s or the reference's barycentric state (nondimensional, `a` frame).
#[derive(Debug, Clone, Serialize)]
pub struct TimedState {
    /// Seconds from the reference epoch.
    pub t_s: f64,
    /// x, y, z, x', y', z' (L*, L*/t*).
    pub state: [f64; 6],
}

/// One held normal in `control.json`.
#[derive(Debug, Clone, Serialize)]
pub struct SegmentJson {
    /// Time of the turn (s).
    pub t_start_s: f64,
    /// Time of the next turn (s).
    pub t_end_s: f64,
    /// The commanded normal's `l`-frame components.
    pub sail_normal_l: [f64; 3],
}

/// One design in `control.json`.
#[derive(Debug, Clone, Serialize)]
pub struct DesignJson {
    /// Time the design starts from (s).
    pub t_s: f64,
    /// Newton converged and the re-flown normals end inside the box.
    pub converged: bool,
    /// Newton iterations.
    pub newton_iterations: usize,
    /// |F| reached (nondimensional).
    pub residual: f64,
    /// Why the iteration stopped.
    pub stop: &'static str,
    /// The designed path's end against the target (km): the normals re-flown from the start
    /// by the design model.
    pub final_position_error_km: f64,
    /// The same in velocity (m/s).
    pub final_velocity_error_m_s: f64,
    /// Largest gap between the re-flown path and the design's patch states (km).
    pub max_patch_gap_km: f64,
    /// Per component x, y, z, x', y', z': +1/-1 at the upper/lower box face, 0 inside.
    pub box_faces: [i8; 6],
    /// Segments within 3 deg of edge-on to the Sun.
    pub edge_on_segments: Vec<usize>,
    /// Wall time of the design (s).
    pub wall_time_s: f64,
}

/// The coupled spacecraft flown with the corrections, in `control.json`.
#[derive(Debug, Clone, Serialize)]
pub struct CoupledJson {
    /// |G* - target| in position at the window's end (km).
    pub final_position_error_km: f64,
    /// |G* - target| in velocity (m/s).
    pub final_velocity_error_m_s: f64,
    /// G*'s final offset is inside the box in every component.
    pub inside_box: bool,
    /// Largest |delta| over the controlled span (km).
    pub max_delta_km: f64,
}

/// Half-widths in `control.json`.
#[derive(Debug, Clone, Serialize)]
pub struct BoxJson {
    /// Position half-width per component (km).
    pub position_km: f64,
    /// Velocity half-width per component (m/s).
    pub velocity_m_s: f64,
}

/// What `control.json` holds.
#[derive(Debug, Clone, Serialize)]
pub struct ControlJson {
    /// `turn_and_hold` or `station_keeping`.
    pub kind: &'static str,
    /// `decoupled` or `coupled`.
    pub design_model: &'static str,
    /// G* where the control starts.
    pub start: TimedState,
    /// The reference state at the window's end (station keeping: the run's end).
    pub target: TimedState,
    /// The box around the target.
    #[serde(rename = "box")]
    pub half_widths: BoxJson,
    /// Every held normal, in order.
    pub segments: Vec<SegmentJson>,
    /// The first design (turn and hold), or `null`.
    pub design: Option<DesignJson>,
    /// Every design, in order (for turn and hold, the first and the re-designs).
    pub replans: Vec<DesignJson>,
    /// The coupled flight against the target; `null` if the run ended early.
    pub coupled: Option<CoupledJson>,
    /// Largest |delta| over the controlled span (km); `null` if the run ended early.
    pub max_delta_km: Option<f64>,
}

/// The paths of the control figure (km, `a` frame; NaN rows break a path).
#[derive(Debug, Clone, Default)]
pub struct ControlPaths {
    /// The reference over the controlled span.
    pub reference: Vec<[f64; 3]>,
    /// Start of the control.
    pub start: [f64; 3],
    /// Target (window's end).
    pub target: [f64; 3],
    /// Patch points of the first design (turn and hold) or the re-plan points (station
    /// keeping).
    pub patch_points: Vec<[f64; 3]>,
    /// The initial guess's multiple-shooting arcs (turn and hold, decoupled model).
    pub initial_arcs: Vec<[f64; 3]>,
    /// The first design's normals re-flown from the start by the point-mass model.
    pub designed: Vec<[f64; 3]>,
    /// The model the corrections were designed with.
    pub design_model: Option<DesignModel>,
    /// Window of the controlled span (s), for picking the coupled path from the trajectory.
    pub span_s: (f64, f64),
}

/// A controlled run's extra outputs.
#[derive(Debug, Clone)]
pub struct ControlReport {
    /// `control.json`.
    pub json: ControlJson,
    /// What the control figure draws besides the trajectory.
    pub paths: ControlPaths,
}

fn state6(s: &State) -> [f64; 6] {
    std::array::from_fn(|i| s[i])
}

fn km(s: &State) -> [f64; 3] {
    std::array::from_fn(|i| s[i] * L_STAR_KM)
}

fn half_widths(key: &str, b: &BoxSpec) -> Result<BoxHalfWidths, Error> {
    let ok = |x: f64| x.is_finite() && x > 0.0;
    if !(ok(b.position_km) && ok(b.velocity_m_s)) {
        return Err(Error::key(
            key,
            format!(
                "half-widths must be positive, found {} km and {} m/s",
                rounded(b.position_km),
                rounded(b.velocity_m_s)
            ),
        ));
    }
    Ok(BoxHalfWidths {
        position_km: b.position_km,
        velocity_m_s: b.velocity_m_s,
    })
}

fn design_model(d: DesignModelSpec) -> DesignModel {
    match d {
        DesignModelSpec::Decoupled => DesignModel::Decoupled,
        DesignModelSpec::Coupled => DesignModel::Coupled,
    }
}

fn solver(model: DesignModel) -> SolverOptions {
    match model {
        DesignModel::Decoupled => SolverOptions::default(),
        DesignModel::Coupled => SolverOptions {
            max_iterations: COUPLED_NEWTON_ITERATIONS,
            ..SolverOptions::default()
        },
    }
}

/// A time in revolutions within the run, in seconds.
fn revolutions_in_run(key: &str, r: f64, period_s: f64, t_end: f64) -> Result<f64, Error> {
    let t = finite(key, r)? * period_s;
    if r < 0.0 || t > t_end * (1.0 + 1e-12) {
        return Err(Error::key(
            key,
            format!(
                "{} revolutions is outside the run (0 to {} revolutions)",
                rounded(r),
                rounded(t_end / period_s)
            ),
        ));
    }
    Ok(t.min(t_end))
}

/// The checks that do not depend on the plan's kind: a sail reference and a sailing
/// spacecraft, no rectification.
fn check_scenario(s: &Scenario, reference: &ReferenceTrajectory) -> Result<(), Error> {
    if !matches!(reference.dynamics().forcing, Forcing::Sail(_)) {
        return Err(Error::key(
            "control",
            "turn-and-hold control steers a solar sail: the reference must be a sail orbit (reference.kind = \"sail\")",
        ));
    }
    if s.environment.sail.is_none() {
        return Err(Error::key(
            "control",
            "the spacecraft has no sail (environment.sail): turning it cannot steer its orbit",
        ));
    }
    if s.reference_mode != ReferenceMode::Stored {
        return Err(Error::key(
            "control",
            "needs \"reference_mode\": \"stored\": the corrections steer G* to the periodic reference orbit, and an integrated reference itself leaves the unstable sail orbit within about 1.5 revolutions",
        ));
    }
    if s.stop.rectify_above_km.is_some() {
        return Err(Error::key(
            "control",
            "cannot be combined with stop.rectify_above_km: the corrections steer G* back to the reference, rectification would move the reference",
        ));
    }
    Ok(())
}

/// Flies a scenario with its `control` section: returns the whole run and the control outputs.
#[allow(clippy::too_many_arguments)]
pub fn fly<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize, const NX: usize>(
    system: &CoupledSystem<M, NQ, NU, NB, NA>,
    s: &Scenario,
    spec: &ControlSpec,
    reference: &ReferenceTrajectory,
    joints: (SVector<f64, NQ>, SVector<f64, NU>),
    y0: SVector<f64, NX>,
    opts: &RunOptions<NX>,
    progress: &mut dyn FnMut(f64),
) -> Result<(RunResult<NQ, NU>, ControlReport), Error>
where
    M: KaneModel<NQ, NU, NB, NA> + Sync,
{
    check_scenario(s, reference)?;
    let period_s = reference
        .period()
        .ok_or_else(|| Error::key("control", "needs a periodic sail reference orbit"))?
        * t_star_s();
    let segments = CoupledSegments {
        system,
        reference,
        hold: Hold {
            rates_relative_to_l: crate::simulation::specified_rates(s)?,
        },
        joints,
        tolerances: opts.tolerances,
        max_steps: opts.max_steps,
        steps: FiniteDifferenceSteps::default(),
        interrupt: opts.interrupt.clone(),
    };
    match *spec {
        ControlSpec::TurnAndHold {
            design_model: dm,
            start_revolutions,
            end_revolutions,
            patch_points,
            half_widths: ref b,
            iterations,
        } => {
            let t_a = revolutions_in_run(
                "control.start_revolutions",
                start_revolutions,
                period_s,
                opts.t_end,
            )?;
            let t_b = revolutions_in_run(
                "control.end_revolutions",
                end_revolutions,
                period_s,
                opts.t_end,
            )?;
            if t_a >= t_b {
                return Err(Error::key(
                    "control",
                    format!(
                        "start_revolutions ({}) must be before end_revolutions ({})",
                        rounded(start_revolutions),
                        rounded(end_revolutions)
                    ),
                ));
            }
            if patch_points == 0 || patch_points > MAX_PATCH_POINTS {
                return Err(Error::key(
                    "control.patch_points",
                    format!("must be 1 to {MAX_PATCH_POINTS}, found {patch_points}"),
                ));
            }
            if iterations == 0 || iterations > patch_points {
                return Err(Error::key(
                    "control.iterations",
                    format!(
                        "must be 1 (design once) to {patch_points} (a re-design at every patch point but the last), found {iterations}"
                    ),
                ));
            }
            let model = design_model(dm);
            let plan = TurnAndHoldPlan {
                design_model: model,
                t_start_s: t_a,
                t_end_s: t_b,
                patch_points,
                half_widths: half_widths("control.box", b)?,
                iterations,
                solver: solver(model),
            };
            let run =
                fly_turn_and_hold(&segments, y0, opts, &plan, progress).map_err(interrupted)?;
            let paths = turn_and_hold_paths(reference, &run, &plan)?;
            Ok((
                run.run.clone(),
                report("turn_and_hold", model, &plan.half_widths, &run, paths),
            ))
        }
        ControlSpec::StationKeeping {
            design_model: dm,
            start_revolutions,
            horizon_revolutions,
            patch_spacing_revolutions,
            half_widths: ref b,
        } => {
            let t_a = revolutions_in_run(
                "control.start_revolutions",
                start_revolutions,
                period_s,
                opts.t_end,
            )?;
            let spacing = finite(
                "control.patch_spacing_revolutions",
                patch_spacing_revolutions,
            )?;
            let horizon = finite("control.horizon_revolutions", horizon_revolutions)?;
            let per = horizon / spacing;
            if !(spacing > 0.0 && horizon > 0.0) || (per - per.round()).abs() > 1e-9 || per < 2.0 {
                return Err(Error::key(
                    "control",
                    format!(
                        "horizon_revolutions ({}) must be a whole number (2 or more) of patch_spacing_revolutions ({})",
                        rounded(horizon),
                        rounded(spacing)
                    ),
                ));
            }
            if per.round() as usize > MAX_PATCH_POINTS + 1 {
                return Err(Error::key(
                    "control",
                    format!(
                        "{} patch points per horizon; at most {}",
                        per.round() - 1.0,
                        MAX_PATCH_POINTS
                    ),
                ));
            }
            let model = design_model(dm);
            let plan = StationKeepingPlan {
                design_model: model,
                t_start_s: t_a,
                horizon_s: horizon * period_s,
                spacing_s: spacing * period_s,
                half_widths: half_widths("control.box", b)?,
                solver: solver(model),
            };
            let run =
                fly_station_keeping(&segments, y0, opts, &plan, progress).map_err(interrupted)?;
            let paths = ControlPaths {
                reference: reference_path(reference, run.start.0, opts.t_end)?,
                start: km(&run.start.1),
                target: km(&run.target.1),
                patch_points: run.replans.iter().map(|r| km(&r.start)).collect(),
                initial_arcs: Vec::new(),
                designed: Vec::new(),
                span_s: (run.start.0, opts.t_end),
                design_model: Some(model),
            };
            Ok((
                run.run.clone(),
                report("station_keeping", model, &plan.half_widths, &run, paths),
            ))
        }
    }
}

/// An interrupt during a design is the program's interrupt (exit status 130), with nothing
/// written.
fn interrupted(e: ControlError) -> Error {
    match e {
        ControlError::Interrupted => Error::Interrupted(
            "during the turn-and-hold design in the coupled model; nothing written".into(),
        ),
        e => Error::Control(e),
    }
}

fn design_json(r: &Replan) -> DesignJson {
    let d = &r.design;
    DesignJson {
        t_s: r.t_s,
        converged: d.converged,
        newton_iterations: d.iterations,
        residual: d.residual,
        stop: d.stop,
        final_position_error_km: d.final_position_error_km,
        final_velocity_error_m_s: d.final_velocity_error_m_s,
        max_patch_gap_km: d.max_patch_gap_km,
        box_faces: d.box_faces,
        edge_on_segments: d.edge_on_segments.clone(),
        wall_time_s: r.wall_s,
    }
}

fn report<const NQ: usize, const NU: usize>(
    kind: &'static str,
    model: DesignModel,
    b: &BoxHalfWidths,
    run: &ControlledRun<NQ, NU>,
    paths: ControlPaths,
) -> ControlReport {
    let replans: Vec<DesignJson> = run.replans.iter().map(design_json).collect();
    ControlReport {
        json: ControlJson {
            kind,
            design_model: model.name(),
            start: TimedState {
                t_s: run.start.0,
                state: state6(&run.start.1),
            },
            target: TimedState {
                t_s: run.target.0,
                state: state6(&run.target.1),
            },
            half_widths: BoxJson {
                position_km: b.position_km,
                velocity_m_s: b.velocity_m_s,
            },
            segments: run
                .segments
                .iter()
                .map(|g| SegmentJson {
                    t_start_s: g.t_start_s,
                    t_end_s: g.t_end_s,
                    sail_normal_l: [g.normal_l.x, g.normal_l.y, g.normal_l.z],
                })
                .collect(),
            design: (kind == "turn_and_hold")
                .then(|| replans.first().cloned())
                .flatten(),
            replans,
            coupled: run.coupled.map(|c| CoupledJson {
                final_position_error_km: c.final_position_error_km,
                final_velocity_error_m_s: c.final_velocity_error_m_s,
                inside_box: c.inside_box,
                max_delta_km: c.max_delta_km,
            }),
            max_delta_km: run.coupled.map(|c| c.max_delta_km),
        },
        paths,
    }
}

/// Sub-steps per segment of the drawn point-mass paths.
const PATH_STEPS: usize = 40;

/// The reference from `t_a` to `t_b` (s), 400 points (km).
fn reference_path(
    reference: &ReferenceTrajectory,
    t_a: f64,
    t_b: f64,
) -> Result<Vec<[f64; 3]>, Error> {
    let ts = t_star_s();
    (0..=400)
        .map(|k| {
            let t = (t_a + (t_b - t_a) * k as f64 / 400.0) / ts;
            reference
                .state(t)
                .map(|s| km(&s))
                .map_err(|e| Error::Control(e.into()))
        })
        .collect()
}

/// The point-mass path from `s0` at `t0` to `t1` (nondimensional) with the normal `u_l` held,
/// in [`PATH_STEPS`] pieces (km), starting with `s0`.
fn point_mass_arc(
    model: &TurnAndHold,
    s0: &State,
    t0: f64,
    t1: f64,
    u_l: &Vector3<f64>,
) -> Result<(Vec<[f64; 3]>, State), Error> {
    let mut s = *s0;
    let mut out = vec![km(&s)];
    for k in 0..PATH_STEPS {
        let a = t0 + (t1 - t0) * k as f64 / PATH_STEPS as f64;
        let b = t0 + (t1 - t0) * (k + 1) as f64 / PATH_STEPS as f64;
        s = model
            .propagate(&s, a, b, u_l, 1e-12)
            .map_err(|e| Error::Control(e.into()))?;
        out.push(km(&s));
    }
    Ok((out, s))
}

/// The paths of Figs. 25-26: the reference over the window, the initial guess's arcs (from the
/// reference's patch states with the reference normal), the first design's patch points and
/// its normals re-flown from the start.
fn turn_and_hold_paths<const NQ: usize, const NU: usize>(
    reference: &ReferenceTrajectory,
    run: &ControlledRun<NQ, NU>,
    plan: &TurnAndHoldPlan,
) -> Result<ControlPaths, Error> {
    let Forcing::Sail(sail) = reference.dynamics().forcing else {
        unreachable!("checked: a sail reference");
    };
    let model = TurnAndHold::new(reference.dynamics().model, sail.ac);
    let normal = kane_runtime::control::normal_in_sunlight_frame(&sail);
    let mut paths = ControlPaths {
        reference: reference_path(reference, plan.t_start_s, plan.t_end_s)?,
        start: km(&run.start.1),
        target: km(&run.target.1),
        span_s: (plan.t_start_s, plan.t_end_s),
        design_model: Some(plan.design_model),
        ..ControlPaths::default()
    };
    let Some(first) = run.replans.first() else {
        return Ok(paths);
    };
    let d = &first.design;
    paths.patch_points = d.patch_states[1..].iter().map(km).collect();
    let mut s = run.start.1;
    for k in 0..d.normals_l.len() {
        let (t0, t1) = (d.times[k], d.times[k + 1]);
        let guess0 = if k == 0 {
            run.start.1
        } else {
            reference.state(t0).map_err(|e| Error::Control(e.into()))?
        };
        let (arc, _) = point_mass_arc(&model, &guess0, t0, t1, &normal)?;
        paths.initial_arcs.extend(arc);
        paths.initial_arcs.push([f64::NAN; 3]);
        let (flown, end) = point_mass_arc(&model, &s, t0, t1, &d.normals_l[k])?;
        paths.designed.extend(flown);
        s = end;
    }
    Ok(paths)
}
