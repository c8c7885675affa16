//! Flying the coupled model with turn-and-hold corrections: the paper's scheme (design, then
//! turn the coupled spacecraft at every patch time, re-designing from the coupled state at
//! later patch points), the same with the corrections designed in the coupled model, and
//! receding-horizon station keeping.
//!
//! Times here are seconds from the reference epoch unless a name says otherwise; designs work in
//! nondimensional time (t / t*), states are G*'s barycentric states (nondimensional, `a` frame).

use nalgebra::{SVector, Vector3};

use super::coupled::{gstar_state, turn, CoupledSegments};
use super::shooting::{
    BoxHalfWidths, ControlError, Design, Guess, Infeasibility, Problem, SolverOptions,
};
use crate::constants::{t_star_s, velocity_unit_m_s, L_STAR_KM};
use crate::coupled::{run, CoupledSystem, Ranges, RunOptions, RunResult, Sample, StopReason};
use crate::cr3bp::{ReferenceTrajectory, State};
use crate::integrate::Stats;
use crate::model::KaneModel;

/// Which model the corrections are designed with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DesignModel {
    /// The paper's point-mass turn-and-hold model (Section VI.III).
    Decoupled,
    /// The coupled orbit-attitude model itself, segment by segment from the turn.
    Coupled,
}

impl DesignModel {
    /// `"decoupled"` or `"coupled"`.
    pub fn name(self) -> &'static str {
        match self {
            DesignModel::Decoupled => "decoupled",
            DesignModel::Coupled => "coupled",
        }
    }
}

/// The paper's turn-and-hold correction over one window (times in s from the epoch).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TurnAndHoldPlan {
    /// The model the corrections are designed with.
    pub design_model: DesignModel,
    /// Start of the window: the run flies uncorrected until then (s).
    pub t_start_s: f64,
    /// End of the window: the target is the reference state then (s).
    pub t_end_s: f64,
    /// Intermediate patch points (the paper: 7).
    pub patch_points: usize,
    /// Box half-widths around the target.
    pub half_widths: BoxHalfWidths,
    /// Designs in all: the first from the start, then one re-design from the coupled state at
    /// each following patch point, until this many (1: design once and only fly it).
    pub iterations: usize,
    /// Newton settings of every design.
    pub solver: SolverOptions,
}

/// Receding-horizon station keeping: from `t_start_s` on, every `spacing_s` a new design over
/// the next `horizon_s` (patch points every `spacing_s`), of which only the first segment is
/// flown.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StationKeepingPlan {
    /// The model the corrections are designed with.
    pub design_model: DesignModel,
    /// First re-plan (s).
    pub t_start_s: f64,
    /// Look-ahead of each design (s); at least two spacings.
    pub horizon_s: f64,
    /// Time between re-plans, and between the patch points of a design (s).
    pub spacing_s: f64,
    /// Box half-widths around each design's target.
    pub half_widths: BoxHalfWidths,
    /// Newton settings of every design.
    pub solver: SolverOptions,
}

/// One held normal of the flight.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlownSegment {
    /// Time of the turn (s).
    pub t_start_s: f64,
    /// Time of the next turn or of the window's end (s).
    pub t_end_s: f64,
    /// The commanded normal, `l` components (unit).
    pub normal_l: Vector3<f64>,
}

/// One design of the flight.
#[derive(Clone, Debug, PartialEq)]
pub struct Replan {
    /// Time the design starts from (s).
    pub t_s: f64,
    /// G*'s state it starts from (nondimensional, `a` frame).
    pub start: State,
    /// The design (its `converged` is Newton's and the re-flight's verdict).
    pub design: Design,
    /// Wall time of the design (s).
    pub wall_s: f64,
}

/// Where the coupled spacecraft ended against the target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CoupledOutcome {
    /// |G* - target| in position at the window's end (km).
    pub final_position_error_km: f64,
    /// |G* - target| in velocity at the window's end (m/s).
    pub final_velocity_error_m_s: f64,
    /// G*'s final offset is inside the box in every component.
    pub inside_box: bool,
    /// Largest |delta| from the control's start to the window's end, over the samples and the
    /// patch times (km).
    pub max_delta_km: f64,
}

/// A flight with corrections.
#[derive(Clone, Debug)]
pub struct ControlledRun<const NQ: usize, const NU: usize> {
    /// The whole run, uncorrected part included.
    pub run: RunResult<NQ, NU>,
    /// Time (s) and G*'s state at the control's start.
    pub start: (f64, State),
    /// Time (s) and the reference state at the window's end (for station keeping, the run's
    /// end).
    pub target: (f64, State),
    /// Every held normal, in order.
    pub segments: Vec<FlownSegment>,
    /// Every design, in order.
    pub replans: Vec<Replan>,
    /// The coupled spacecraft against the target (`None` if the run ended early).
    pub coupled: Option<CoupledOutcome>,
}

/// Samples, coordinate ranges, statistics and the stop of a flight flown in pieces.
struct Pieces<const NQ: usize, const NU: usize> {
    samples: Vec<Sample<NQ, NU>>,
    ranges: Ranges<NQ>,
    stats: Stats,
    last: Option<Sample<NQ, NU>>,
    stop: StopReason,
}

impl<const NQ: usize, const NU: usize> Pieces<NQ, NU> {
    fn new() -> Self {
        Self {
            samples: Vec::new(),
            ranges: Ranges::default(),
            stats: Stats::default(),
            last: None,
            stop: StopReason::Finished,
        }
    }

    fn finished(&self) -> bool {
        !self.stop.is_partial()
    }

    fn into_run(self, fallback: Sample<NQ, NU>) -> RunResult<NQ, NU> {
        let last = self.last.unwrap_or(fallback);
        RunResult {
            ranges: self.ranges.with_samples(&self.samples, &last),
            samples: self.samples,
            last,
            stop: self.stop,
            stats: self.stats,
            rectifications: Vec::new(),
        }
    }
}

/// The shared machinery of both flights.
struct Flyer<
    'a,
    'b,
    M: KaneModel<NQ, NU, NB, NA>,
    const NQ: usize,
    const NU: usize,
    const NB: usize,
    const NA: usize,
    const NX: usize,
> {
    segments: &'a CoupledSegments<'b, M, NQ, NU, NB, NA, NX>,
    reference: &'a ReferenceTrajectory,
    opts: &'a RunOptions<NX>,
    progress: &'a mut dyn FnMut(f64),
}

impl<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize, const NX: usize>
    Flyer<'_, '_, M, NQ, NU, NB, NA, NX>
where
    M: KaneModel<NQ, NU, NB, NA> + Sync,
{
    fn system(&self) -> &CoupledSystem<M, NQ, NU, NB, NA> {
        self.segments.system
    }

    /// Fly uncorrected from `y0` at the run's start to `t_start` (s); returns the state there
    /// and the controlled run so far, its target the reference state at `t_target` (s).
    fn begin(
        &mut self,
        pieces: &mut Pieces<NQ, NU>,
        y0: SVector<f64, NX>,
        t_start: f64,
        t_target: f64,
    ) -> Result<(SVector<f64, NX>, ControlledRun<NQ, NU>), ControlError> {
        let y = self.fly(pieces, y0, self.opts.t0, t_start)?;
        let here = pieces.last.expect("a piece was flown");
        let start = self.gstar(here.t, &y)?;
        let target = (t_target, self.reference.state(t_target / t_star_s())?);
        let run = ControlledRun {
            run: RunResult {
                samples: Vec::new(),
                ranges: Ranges::default().with_samples(&[], &here),
                last: here,
                stop: StopReason::Finished,
                stats: Stats::default(),
                rectifications: Vec::new(),
            },
            start: (here.t, start),
            target,
            segments: Vec::new(),
            replans: Vec::new(),
            coupled: None,
        };
        Ok((y, run))
    }

    /// Where G* (state `y` at the target time) ends against the target, and the largest
    /// |delta| of the samples since the control's start and of `max_delta_km` (km).
    fn outcome(
        &self,
        pieces: &Pieces<NQ, NU>,
        out: &ControlledRun<NQ, NU>,
        y: &SVector<f64, NX>,
        half_widths: &BoxHalfWidths,
        max_delta_km: f64,
    ) -> Result<CoupledOutcome, ControlError> {
        let (t_target, target) = out.target;
        let (km, m_s, inside) = miss(&self.gstar(t_target, y)?, &target, half_widths);
        let position = self.system().root.position;
        let samples_max = pieces
            .samples
            .iter()
            .filter(|s| s.t >= out.start.0 && s.t <= t_target)
            .map(|s| Vector3::from_fn(|i, _| s.q[position[i]]).norm() / 1e3)
            .fold(0.0, f64::max);
        Ok(CoupledOutcome {
            final_position_error_km: km,
            final_velocity_error_m_s: m_s,
            inside_box: inside,
            max_delta_km: max_delta_km.max(samples_max),
        })
    }

    /// Fly from `y` at `t_a` to `t_b` (s), recording the output times in (t_a, t_b] (and t_a
    /// itself for the first piece). Returns the state at the end of the piece.
    fn fly(
        &mut self,
        pieces: &mut Pieces<NQ, NU>,
        y: SVector<f64, NX>,
        t_a: f64,
        t_b: f64,
    ) -> Result<SVector<f64, NX>, ControlError> {
        let first = pieces.samples.is_empty() && pieces.last.is_none();
        let output_times = self
            .opts
            .output_times
            .iter()
            .copied()
            .filter(|&t| (t > t_a || (first && t >= t_a)) && t <= t_b)
            .collect();
        let used = pieces.stats.accepted + pieces.stats.rejected;
        let opts = RunOptions {
            t0: t_a,
            t_end: t_b,
            output_times,
            max_steps: self.opts.max_steps.saturating_sub(used),
            ..self.opts.clone()
        };
        let result = if t_b > t_a {
            run(self.segments.system, y, &opts, &mut *self.progress)?
        } else {
            let (reference, q, u) = self.system().split(t_a, &y)?;
            let s = Sample {
                t: t_a,
                reference,
                q,
                u,
            };
            RunResult {
                samples: Vec::new(),
                ranges: Ranges::default().with_samples(&[], &s),
                last: s,
                stop: StopReason::Finished,
                stats: Stats::default(),
                rectifications: Vec::new(),
            }
        };
        pieces.ranges.merge(&result.ranges);
        pieces.samples.extend(result.samples);
        pieces.stats.accepted += result.stats.accepted;
        pieces.stats.rejected += result.stats.rejected;
        pieces.stats.evaluations += result.stats.evaluations;
        pieces.stop = result.stop;
        let l = result.last;
        pieces.last = Some(l);
        Ok(self.system().join(&l.reference, &l.q, &l.u)?)
    }

    fn gstar(&self, t: f64, y: &SVector<f64, NX>) -> Result<State, ControlError> {
        let (reference, q, u) = self.system().split(t, y)?;
        Ok(gstar_state(self.system(), &reference, &q, &u))
    }

    fn delta_km(&self, t: f64, y: &SVector<f64, NX>) -> Result<f64, ControlError> {
        let (_, q, _) = self.system().split(t, y)?;
        let p = self.system().root.position;
        Ok(Vector3::from_fn(|i, _| q[p[i]]).norm() / 1e3)
    }

    /// A design from G*'s state `start` at `t_s` to `t_e` (s) with `n` intermediate points.
    #[allow(clippy::too_many_arguments)]
    fn design(
        &self,
        model: DesignModel,
        start: State,
        t_s: f64,
        t_e: f64,
        n: usize,
        half_widths: BoxHalfWidths,
        solver: &SolverOptions,
        guess: Option<Guess>,
    ) -> Result<Replan, ControlError> {
        let ts = t_star_s();
        let clock = std::time::Instant::now();
        let problem =
            Problem::on_reference(self.reference, start, t_s / ts, t_e / ts, n, half_widths)?;
        let guess = match guess {
            Some(g) => g,
            None => problem.reference_guess(self.reference)?,
        };
        let design = match model {
            DesignModel::Decoupled => problem.solve(&guess, solver)?,
            DesignModel::Coupled => {
                // The point-mass design, when it exists, is the coupled design's first guess:
                // it differs from the coupled one by the normal's drift in `l` over a
                // segment, and starting there saves Newton iterations of 19 coupled runs per
                // segment each.
                let point_mass = problem.solve(&guess, solver)?;
                let guess = if point_mass.newton_converged {
                    Guess {
                        patch_states: point_mass.patch_states[1..].to_vec(),
                        normals_l: point_mass.normals_l.clone(),
                    }
                } else {
                    guess
                };
                problem.with_dynamics(self.segments).solve(&guess, solver)?
            }
        };
        Ok(Replan {
            t_s,
            start,
            design,
            wall_s: clock.elapsed().as_secs_f64(),
        })
    }
}

/// Offset of `state` from the target in km and m/s per component, and whether it is inside
/// the box.
fn miss(state: &State, target: &State, half_widths: &BoxHalfWidths) -> (f64, f64, bool) {
    let d = state - target;
    let w = half_widths.nondimensional();
    let inside = (0..6).all(|i| d[i].abs() <= w[i]);
    (
        d.fixed_rows::<3>(0).norm() * L_STAR_KM,
        d.fixed_rows::<3>(3).norm() * velocity_unit_m_s(),
        inside,
    )
}

/// The largest fraction s in [0, 1] of the start's offset from the reference, `start = ref +
/// s (start - ref)`, from which the decoupled design over the window converges (bisection to
/// 1/1024 of the offset), with that start's offset in km and m/s. `None` if no fraction
/// converges (not even 1/1024 of the offset).
pub fn recoverable_offset(
    reference: &ReferenceTrajectory,
    start: State,
    tau_start: f64,
    tau_end: f64,
    patch_points: usize,
    half_widths: BoxHalfWidths,
    solver: &SolverOptions,
) -> Result<Option<(f64, f64, f64)>, ControlError> {
    let on = reference.state(tau_start)?;
    let converges = |s: f64| -> Result<bool, ControlError> {
        let x = on + (start - on) * s;
        let p = Problem::on_reference(reference, x, tau_start, tau_end, patch_points, half_widths)?;
        Ok(p.solve(&p.reference_guess(reference)?, solver)?.converged)
    };
    let (mut lo, mut hi) = (0.0, 1.0);
    if converges(1.0)? {
        lo = 1.0;
    } else {
        for _ in 0..10 {
            let mid = 0.5 * (lo + hi);
            if converges(mid)? {
                lo = mid;
            } else {
                hi = mid;
            }
        }
    }
    if lo == 0.0 {
        return Ok(None);
    }
    let d = (start - on) * lo;
    Ok(Some((
        lo,
        d.fixed_rows::<3>(0).norm() * L_STAR_KM,
        d.fixed_rows::<3>(3).norm() * velocity_unit_m_s(),
    )))
}

/// The error for a first design that finds no solution: its best miss and limits, and how much of
/// the drift the window could recover.
fn infeasible(
    reference: &ReferenceTrajectory,
    replan: &Replan,
    plan: &TurnAndHoldPlan,
) -> Result<ControlError, ControlError> {
    let ts = t_star_s();
    let d = &replan.design;
    let on = reference.state(plan.t_start_s / ts)?;
    let off = replan.start - on;
    let recoverable = recoverable_offset(
        reference,
        replan.start,
        plan.t_start_s / ts,
        plan.t_end_s / ts,
        plan.patch_points,
        plan.half_widths,
        &plan.solver,
    )?;
    let faces: Vec<&str> = ["x", "y", "z", "x'", "y'", "z'"]
        .iter()
        .zip(d.box_faces)
        .filter(|(_, f)| *f != 0)
        .map(|(n, _)| *n)
        .collect();
    Ok(ControlError::Infeasible(Box::new(Infeasibility {
        stop: d.stop,
        iterations: d.iterations,
        residual: d.residual,
        worst: d.worst_constraint.clone(),
        miss_km: d.final_position_error_km,
        miss_m_s: d.final_velocity_error_m_s,
        box_faces: if faces.is_empty() {
            "none".into()
        } else {
            faces.join(", ")
        },
        edge_on: d.edge_on_segments.clone(),
        offset_km: off.fixed_rows::<3>(0).norm() * L_STAR_KM,
        offset_m_s: off.fixed_rows::<3>(3).norm() * velocity_unit_m_s(),
        recoverable_km: recoverable.map_or(0.0, |r| r.1),
        recoverable_m_s: recoverable.map_or(0.0, |r| r.2),
    })))
}

/// Flies the run of `opts` (from `y0` at `opts.t0`) with the paper's turn-and-hold
/// corrections: uncorrected to the window's start, a design from G*'s state there, a turn at
/// every patch time to the segment's normal, a re-design from the coupled state at each of the
/// next `iterations - 1` patch points (while at least one intermediate point remains; a
/// re-design that does not converge is recorded and the previous design kept, and re-designing
/// stops), and after the window's end the run goes on uncorrected (holding the last turn).
///
/// A first design that finds no solution is [`ControlError::Infeasible`], with the best miss,
/// the constraints at their limits, and the largest recoverable part of the drift.
pub fn fly_turn_and_hold<
    M,
    const NQ: usize,
    const NU: usize,
    const NB: usize,
    const NA: usize,
    const NX: usize,
>(
    segments: &CoupledSegments<'_, M, NQ, NU, NB, NA, NX>,
    y0: SVector<f64, NX>,
    opts: &RunOptions<NX>,
    plan: &TurnAndHoldPlan,
    progress: &mut dyn FnMut(f64),
) -> Result<ControlledRun<NQ, NU>, ControlError>
where
    M: KaneModel<NQ, NU, NB, NA> + Sync,
{
    check_window(opts, plan.t_start_s, plan.t_end_s)?;
    if plan.iterations == 0 {
        return Err(ControlError::Iterations);
    }
    let reference = segments.reference;
    let mut flyer = Flyer {
        segments,
        reference,
        opts,
        progress,
    };
    let ts = t_star_s();
    let mut pieces = Pieces::new();
    let (mut y, mut out) = flyer.begin(&mut pieces, y0, plan.t_start_s, plan.t_end_s)?;
    let (fallback, start) = (out.run.last, out.start.1);
    if !pieces.finished() {
        out.run = pieces.into_run(fallback);
        return Ok(out);
    }
    let first = flyer.design(
        plan.design_model,
        start,
        plan.t_start_s,
        plan.t_end_s,
        plan.patch_points,
        plan.half_widths,
        &plan.solver,
        None,
    )?;
    if !first.design.converged {
        return Err(infeasible(reference, &first, plan)?);
    }
    let times: Vec<f64> = first.design.times.iter().map(|t| t * ts).collect();
    let mut normals = first.design.normals_l.clone();
    let mut patch_states = first.design.patch_states.clone();
    out.replans.push(first);
    let mut replanning = true;
    let mut max_delta: f64 = flyer.delta_km(plan.t_start_s, &y)?;
    let n = plan.patch_points;
    for k in 0..=n {
        let t_k = times[k];
        if k > 0 && replanning && out.replans.len() < plan.iterations && n - k >= 1 {
            let here = flyer.gstar(t_k, &y)?;
            let guess = Guess {
                patch_states: patch_states[k + 1..].to_vec(),
                normals_l: normals[k..].to_vec(),
            };
            let r = flyer.design(
                plan.design_model,
                here,
                t_k,
                plan.t_end_s,
                n - k,
                plan.half_widths,
                &plan.solver,
                Some(guess),
            )?;
            if r.design.converged {
                normals.splice(k.., r.design.normals_l.iter().copied());
                patch_states.splice(k.., r.design.patch_states.iter().copied());
            } else {
                replanning = false;
            }
            out.replans.push(r);
        }
        y = turn(flyer.system(), &segments.hold, t_k, &y, &normals[k])?;
        out.segments.push(FlownSegment {
            t_start_s: t_k,
            t_end_s: times[k + 1],
            normal_l: normals[k],
        });
        y = flyer.fly(&mut pieces, y, t_k, times[k + 1])?;
        max_delta = max_delta.max(flyer.delta_km(times[k + 1], &y)?);
        if !pieces.finished() {
            break;
        }
    }
    if pieces.finished() {
        out.coupled = Some(flyer.outcome(&pieces, &out, &y, &plan.half_widths, max_delta)?);
        flyer.fly(&mut pieces, y, plan.t_end_s, opts.t_end)?;
    }
    out.run = pieces.into_run(fallback);
    Ok(out)
}

/// The window must lie in the run and not be empty.
fn check_window<const NX: usize>(
    opts: &RunOptions<NX>,
    t_start: f64,
    t_end: f64,
) -> Result<(), ControlError> {
    if !(t_start.is_finite() && t_end.is_finite()) || t_start >= t_end {
        return Err(ControlError::Window {
            t_start: t_start / t_star_s(),
            t_end: t_end / t_star_s(),
        });
    }
    if t_start < opts.t0 || t_end > opts.t_end * (1.0 + 1e-12) {
        return Err(ControlError::OutsideRun {
            t_start_s: t_start,
            t_end_s: t_end,
            run_end_s: opts.t_end,
        });
    }
    Ok(())
}

/// Flies the run of `opts` with receding-horizon station keeping: uncorrected until the first
/// re-plan, then every spacing a design over the horizon from G*'s coupled state, of which the
/// first segment is flown, until the run's end. A re-plan that does not converge still flies its
/// best iterate's first normal (the next re-plan starts afresh) and is recorded as such.
pub fn fly_station_keeping<
    M,
    const NQ: usize,
    const NU: usize,
    const NB: usize,
    const NA: usize,
    const NX: usize,
>(
    segments: &CoupledSegments<'_, M, NQ, NU, NB, NA, NX>,
    y0: SVector<f64, NX>,
    opts: &RunOptions<NX>,
    plan: &StationKeepingPlan,
    progress: &mut dyn FnMut(f64),
) -> Result<ControlledRun<NQ, NU>, ControlError>
where
    M: KaneModel<NQ, NU, NB, NA> + Sync,
{
    let ok = |x: f64| x.is_finite() && x > 0.0;
    if !(ok(plan.spacing_s) && ok(plan.horizon_s))
        || plan.horizon_s < 2.0 * plan.spacing_s * (1.0 - 1e-9)
    {
        return Err(ControlError::Horizon {
            horizon_s: plan.horizon_s,
            spacing_s: plan.spacing_s,
        });
    }
    check_window(opts, plan.t_start_s, opts.t_end)?;
    let reference = segments.reference;
    let mut flyer = Flyer {
        segments,
        reference,
        opts,
        progress,
    };
    let per_horizon = (plan.horizon_s / plan.spacing_s).round() as usize;
    let mut pieces = Pieces::new();
    let (mut y, mut out) = flyer.begin(&mut pieces, y0, plan.t_start_s, opts.t_end)?;
    let fallback = out.run.last;
    let mut t = plan.t_start_s;
    let mut max_delta: f64 = flyer.delta_km(t, &y)?;
    while pieces.finished() && t < opts.t_end * (1.0 - 1e-12) {
        let here = flyer.gstar(t, &y)?;
        let r = flyer.design(
            plan.design_model,
            here,
            t,
            t + plan.spacing_s * per_horizon as f64,
            per_horizon - 1,
            plan.half_widths,
            &plan.solver,
            None,
        )?;
        let normal = r.design.normals_l[0];
        out.replans.push(r);
        let t_next = (t + plan.spacing_s).min(opts.t_end);
        y = turn(flyer.system(), &segments.hold, t, &y, &normal)?;
        out.segments.push(FlownSegment {
            t_start_s: t,
            t_end_s: t_next,
            normal_l: normal,
        });
        y = flyer.fly(&mut pieces, y, t, t_next)?;
        max_delta = max_delta.max(flyer.delta_km(t_next, &y)?);
        t = t_next;
    }
    if pieces.finished() {
        out.coupled = Some(flyer.outcome(&pieces, &out, &y, &plan.half_widths, max_delta)?);
    }
    out.run = pieces.into_run(fallback);
    Ok(out)
}
