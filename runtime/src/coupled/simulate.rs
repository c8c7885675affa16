//! Running the coupled system: DOP853 with the user's tolerances, outputs sampled from the dense
//! output, a stop event on |delta|, optional rectification (paper Section IV), and the guards
//! that end a run early with what it computed: a collision with the Earth or the Moon, the step
//! budget, rectifications that make no progress, an integration failure, an interrupt.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use nalgebra::{SVector, Vector3};

use super::system::{CoupledError, CoupledSystem, ReferenceSource};
use crate::constants::{t_star_s, EARTH_RADIUS_KM, L_STAR_M, MOON_RADIUS_KM};
use crate::cr3bp::State;
use crate::integrate::{
    Crossing, DenseOutput, Direction, Dop853, InPlace, IntegrateError, Options, Stats, Stepper,
    Tolerances,
};
use crate::loads::primaries;
use crate::model::KaneModel;

/// Rectifications fewer than this many accepted steps apart count as making no progress.
pub const MIN_STEPS_BETWEEN_RECTIFICATIONS: usize = 10;
/// A run stops after this many consecutive rectifications that made no progress.
pub const MAX_STALLED_RECTIFICATIONS: usize = 100;
/// Accepted steps between two checks of the crawl guard.
pub const CRAWL_WINDOW: usize = 10_000;
/// The crawl guard stops a run whose remaining steps, at the mean step of the last
/// [`CRAWL_WINDOW`] steps, would exceed this many times the step budget.
pub const CRAWL_FACTOR: f64 = 4.0;

/// How to run.
#[derive(Clone, Debug)]
pub struct RunOptions<const NX: usize> {
    /// Start time (s from the reference epoch).
    pub t0: f64,
    /// End time (s from the reference epoch).
    pub t_end: f64,
    /// Relative and per-component absolute tolerances of the state (see
    /// [`super::CoupledTolerances::per_component`]).
    pub tolerances: Tolerances<NX>,
    /// Times (s) at which to record the state, ascending, within [t0, t_end].
    pub output_times: Vec<f64>,
    /// Stop when |delta| exceeds this (m).
    pub max_delta_m: Option<f64>,
    /// Re-base the reference on the point-mass trajectory through G* when |delta| exceeds this
    /// (m); needs an integrated reference.
    pub rectify_above_m: Option<f64>,
    /// Budget of integrator steps (accepted and rejected) for the whole run; reaching it ends
    /// the run with [`StopReason::MaxSteps`].
    pub max_steps: usize,
    /// Checked after every accepted step: once it is set, the run ends with
    /// [`StopReason::Interrupted`] (a signal handler sets it).
    pub interrupt: Option<Arc<AtomicBool>>,
}

/// The state at one output time.
#[derive(Clone, Copy, Debug)]
pub struct Sample<const NQ: usize, const NU: usize> {
    /// s
    pub t: f64,
    /// Reference state, nondimensional.
    pub reference: State,
    /// Generalized coordinates (SI: Euler parameters, joint coordinates, delta in m).
    pub q: SVector<f64, NQ>,
    /// Generalized speeds (SI: rad/s for angular and revolute speeds, m/s for linear ones).
    pub u: SVector<f64, NU>,
}

/// A primary of the Earth-Moon system.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Primary {
    /// The Earth (collision radius [`EARTH_RADIUS_KM`]).
    Earth,
    /// The Moon (collision radius [`MOON_RADIUS_KM`]).
    Moon,
}

impl std::fmt::Display for Primary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Primary::Earth => "the Earth",
            Primary::Moon => "the Moon",
        })
    }
}

/// Why a run ended. Every reason but [`StopReason::Finished`] ends it before its end time,
/// with the samples computed until then.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StopReason {
    /// The run reached its end time.
    Finished,
    /// |delta| reached the bound at `t` (s) (at the start if it was already beyond it).
    DeltaExceeded {
        /// Time of the crossing (s from the reference epoch).
        t: f64,
        /// |delta| at the crossing (m).
        delta_m: f64,
    },
    /// The spacecraft's center of mass G* or the reference point O reached the surface of a
    /// primary (its mean radius) at `t` (s).
    Collision {
        /// Time of the impact (s from the reference epoch).
        t: f64,
        /// Which primary.
        primary: Primary,
        /// `true` if the reference point O hit it, `false` if G* did.
        reference: bool,
    },
    /// The step budget ran out at `t` (s).
    MaxSteps {
        /// Time of the last accepted step (s).
        t: f64,
        /// The budget.
        max_steps: usize,
    },
    /// The steps became so short that the run would need more than [`CRAWL_FACTOR`] times its
    /// step budget: at `t` (s) the last [`CRAWL_WINDOW`] steps averaged `step_s`.
    Crawling {
        /// Time of the check (s).
        t: f64,
        /// Mean step of the last window (s).
        step_s: f64,
        /// Steps the rest of the run would take at that step.
        projected: f64,
    },
    /// [`MAX_STALLED_RECTIFICATIONS`] rectifications in a row came less than
    /// [`MIN_STEPS_BETWEEN_RECTIFICATIONS`] steps apart; the last at `t` (s).
    RectificationStalled {
        /// Time of the last rectification (s).
        t: f64,
    },
    /// The integrator could not go on at `t` (s), after at least one accepted step.
    IntegrationFailed {
        /// Time of the last accepted step (s).
        t: f64,
        /// What the integrator reported.
        cause: &'static str,
    },
    /// The interrupt flag was set; the last accepted step ended at `t` (s).
    Interrupted {
        /// Time of the last accepted step (s).
        t: f64,
    },
}

impl StopReason {
    /// Whether the run ended before its end time.
    pub fn is_partial(&self) -> bool {
        !matches!(self, StopReason::Finished)
    }
}

/// What a run produced.
#[derive(Clone, Debug)]
pub struct RunResult<const NQ: usize, const NU: usize> {
    /// The state at each output time reached, in order.
    pub samples: Vec<Sample<NQ, NU>>,
    /// The range of every coordinate over every accepted step's end and every sample: denser
    /// than the samples, so a joint's extremes are not those of a coarse output.
    pub ranges: Ranges<NQ>,
    /// The state where the run ended.
    pub last: Sample<NQ, NU>,
    /// Why the run ended.
    pub stop: StopReason,
    /// Integrator steps and right-hand-side evaluations over the whole run.
    pub stats: Stats,
    /// Times (s) at which the reference was re-based on G*.
    pub rectifications: Vec<f64>,
}

/// The smallest and largest value of each coordinate seen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ranges<const NQ: usize> {
    /// Smallest values (SI); +infinity before any is seen.
    pub min: SVector<f64, NQ>,
    /// Largest values (SI); -infinity before any is seen.
    pub max: SVector<f64, NQ>,
}

impl<const NQ: usize> Default for Ranges<NQ> {
    fn default() -> Self {
        Ranges {
            min: SVector::repeat(f64::INFINITY),
            max: SVector::repeat(f64::NEG_INFINITY),
        }
    }
}

impl<const NQ: usize> Ranges<NQ> {
    /// Widens the ranges to hold `q`.
    pub fn include(&mut self, q: &SVector<f64, NQ>) {
        self.min = self.min.inf(q);
        self.max = self.max.sup(q);
    }

    /// Widens the ranges to hold `other`'s.
    pub fn merge(&mut self, other: &Ranges<NQ>) {
        self.min = self.min.inf(&other.min);
        self.max = self.max.sup(&other.max);
    }

    /// These ranges widened to hold every sample's and `last`'s coordinates.
    pub fn with_samples<const NU: usize>(
        mut self,
        samples: &[Sample<NQ, NU>],
        last: &Sample<NQ, NU>,
    ) -> Ranges<NQ> {
        for s in samples.iter().chain([last]) {
            self.include(&s.q);
        }
        self
    }
}

fn delta<const NQ: usize>(root: &crate::model::FloatingRoot, q: &SVector<f64, NQ>) -> Vector3<f64> {
    Vector3::from_fn(|i, _| q[root.position[i]])
}

/// The smallest distance (m) of O and of G* above the surface of either primary, with which
/// primary and point that is; negative inside.
fn clearance(reference: &State, delta: &Vector3<f64>) -> (f64, Primary, bool) {
    let o = Vector3::new(reference[0], reference[1], reference[2]) * L_STAR_M;
    let g = o + delta;
    let radii = [
        (Primary::Earth, EARTH_RADIUS_KM * 1e3),
        (Primary::Moon, MOON_RADIUS_KM * 1e3),
    ];
    let mut best = (f64::INFINITY, Primary::Earth, false);
    for ((r_p, _), (primary, radius)) in primaries().into_iter().zip(radii) {
        for (point, is_reference) in [(o, true), (g, false)] {
            let c = (point - r_p).norm() - radius;
            // A NaN distance counts as no clearance at all.
            if c < best.0 || c.is_nan() {
                best = (
                    if c.is_nan() { f64::NEG_INFINITY } else { c },
                    primary,
                    is_reference,
                );
            }
        }
    }
    best
}

fn failure_cause(e: &IntegrateError) -> &'static str {
    match e {
        IntegrateError::StepSizeUnderflow { .. } => "step size underflow",
        IntegrateError::NonFinite { .. } => "non-finite state or derivative",
        IntegrateError::Rhs { .. } => "the right-hand side failed",
        _ => "integrator failure",
    }
}

impl<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>
    CoupledSystem<M, NQ, NU, NB, NA>
where
    M: KaneModel<NQ, NU, NB, NA>,
{
    /// Moves the reference point O onto G*: the new reference is the point-mass trajectory
    /// through G* (position and velocity), delta becomes zero, and the root's velocity relative
    /// to O is adjusted by the velocity of the old O relative to G* (docs/MODEL.md §4).
    pub fn rectify(
        &self,
        reference: &State,
        q: &SVector<f64, NQ>,
        u: &SVector<f64, NU>,
    ) -> (State, SVector<f64, NQ>, SVector<f64, NU>) {
        let root = &self.root;
        let d = delta(root, q);
        let qdot = self.model.qdot(q, u);
        // d^a/dt delta (m/s, a components).
        let d_rate = Vector3::from_fn(|i, _| qdot[root.position[i]]);
        let velocity_unit = L_STAR_M / t_star_s();
        let mut new_reference = *reference;
        for i in 0..3 {
            new_reference[i] += d[i] / L_STAR_M;
            new_reference[3 + i] += d_rate[i] / velocity_unit;
        }
        // d^n/dt delta = d^a/dt delta + omega^{n a} x delta, then into the root's frame.
        let inertial_rate = d_rate + self.model.frame_angular_velocity().cross(&d);
        let dcm = self.model.kinematics(q, u)[root.body].dcm;
        let in_root = dcm.transpose() * inertial_rate;
        let (mut q2, mut u2) = (*q, *u);
        for i in 0..3 {
            q2[root.position[i]] = 0.0;
            u2[root.linear[i]] -= in_root[i];
        }
        (new_reference, q2, u2)
    }
}

/// Runs the coupled system from `y0` (layout: reference if integrated, then q, u). `progress`
/// is called after every accepted step with the current time (s).
pub fn run<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize, const NX: usize>(
    system: &CoupledSystem<M, NQ, NU, NB, NA>,
    y0: SVector<f64, NX>,
    opts: &RunOptions<NX>,
    progress: &mut dyn FnMut(f64),
) -> Result<RunResult<NQ, NU>, CoupledError>
where
    M: KaneModel<NQ, NU, NB, NA>,
{
    let r0 = system.reference_slots::<NX>()?;
    let mut ranges = Ranges::default();
    if opts.rectify_above_m.is_some() && matches!(system.reference, ReferenceSource::Stored(_)) {
        return Err(CoupledError::RectifyStored);
    }
    if let Some(level) = opts.rectify_above_m {
        if level.is_nan() || level <= 0.0 {
            return Err(CoupledError::Option(format!(
                "the rectification threshold must be positive, found {} m",
                crate::display::rounded(level)
            )));
        }
    }
    let sample = |t: f64, y: &SVector<f64, NX>| -> Result<Sample<NQ, NU>, CoupledError> {
        let (reference, q, u) = system.split(t, y)?;
        Ok(Sample { t, reference, q, u })
    };
    let integrate_error = |t: f64| move |source| CoupledError::Integrate { t, source };
    let offset = NX - NQ - NU;
    // Clearance above the primaries' surfaces (m); NaN-free.
    let clear = |tt: f64, yy: &SVector<f64, NX>| -> (f64, Primary, bool) {
        let q = yy.fixed_rows::<NQ>(offset).into_owned();
        let reference = match &system.reference {
            ReferenceSource::Integrated(_) => yy.fixed_rows::<6>(0).into_owned(),
            ReferenceSource::Stored(traj) => match traj.state(tt / t_star_s()) {
                Ok(s) => s,
                Err(_) => return (f64::INFINITY, Primary::Earth, true),
            },
        };
        clearance(&reference, &delta(&system.root, &q))
    };
    let mut samples = Vec::with_capacity(opts.output_times.len().min(1 << 20));
    let mut next_out = 0;
    while next_out < opts.output_times.len() && opts.output_times[next_out] <= opts.t0 {
        samples.push(sample(opts.output_times[next_out], &y0)?);
        next_out += 1;
    }
    let mut stats = Stats::default();
    let mut rectifications = Vec::new();
    let (mut t, mut y) = (opts.t0, y0);
    let mut steps_at_rectification = 0;
    let mut window = (0, opts.t0);
    let mut stalled = 0;
    let interrupted = || {
        opts.interrupt
            .as_ref()
            .is_some_and(|f| f.load(Ordering::Relaxed))
    };
    macro_rules! end {
        ($t:expr, $y:expr, $stop:expr) => {{
            let last = sample($t, &$y)?;
            return Ok(RunResult {
                ranges: ranges.with_samples(&samples, &last),
                samples,
                last,
                stop: $stop,
                stats,
                rectifications,
            });
        }};
    }
    // A start inside a primary is a collision at the start.
    let (c0, primary, reference) = clear(t, &y);
    if c0 <= 0.0 {
        end!(
            t,
            y,
            StopReason::Collision {
                t,
                primary,
                reference
            }
        );
    }
    'segments: loop {
        // Bounds already exceeded at the start of a segment act there: the crossing events
        // below only see |delta| going up through a level.
        let d_now = delta(&system.root, &y.fixed_rows::<NQ>(offset).into_owned()).norm();
        if let Some(max) = opts.max_delta_m {
            if d_now >= max || d_now.is_nan() {
                end!(t, y, StopReason::DeltaExceeded { t, delta_m: d_now });
            }
        }
        if let Some(level) = opts.rectify_above_m {
            if d_now >= level {
                let (reference, q, u) = system.split(t, &y)?;
                let (r2, q2, u2) = system.rectify(&reference, &q, &u);
                y = system.join(&r2, &q2, &u2)?;
                rectifications.push(t);
                steps_at_rectification = stats.accepted;
            }
        }
        let options = Options {
            tol: opts.tolerances,
            h_initial: None,
            h_max: None,
            max_steps: opts
                .max_steps
                .saturating_sub(stats.accepted + stats.rejected),
        };
        if options.max_steps == 0 {
            end!(
                t,
                y,
                StopReason::MaxSteps {
                    t,
                    max_steps: opts.max_steps
                }
            );
        }
        let rhs = InPlace::new(
            |tt: f64, yy: &SVector<f64, NX>, out: &mut SVector<f64, NX>| {
                system.rhs_into(tt, yy, out)
            },
        );
        let mut stepper = Stepper::new(Dop853::default(), rhs, t, y, opts.t_end, &options)
            .map_err(integrate_error(t))?;
        // |delta| crossing a level, located on the dense output: the stop bound and the
        // rectification threshold.
        let level_crossing = |level: Option<f64>| {
            Crossing::new(
                move |_: f64, yy: &SVector<f64, NX>| {
                    let q = yy.fixed_rows::<NQ>(offset).into_owned();
                    delta(&system.root, &q).norm() - level.unwrap_or(f64::INFINITY)
                },
                Direction::Increasing,
            )
        };
        let mut stop_crossing = level_crossing(opts.max_delta_m);
        let mut rectify_crossing = level_crossing(opts.rectify_above_m);
        let watching = opts.max_delta_m.is_some() || opts.rectify_above_m.is_some();
        let base = stats;
        loop {
            let stepped = stepper.step();
            let s = stepper.stats();
            stats = Stats {
                accepted: base.accepted + s.accepted,
                rejected: base.rejected + s.rejected,
                evaluations: base.evaluations + s.evaluations,
            };
            let more = match stepped {
                Ok(more) => more,
                Err(IntegrateError::TooManySteps { .. }) => {
                    end!(
                        t,
                        y,
                        StopReason::MaxSteps {
                            t,
                            max_steps: opts.max_steps
                        }
                    )
                }
                Err(e) if stats.accepted > 0 => {
                    let cause = failure_cause(&e);
                    end!(t, y, StopReason::IntegrationFailed { t, cause })
                }
                Err(e) => return Err(integrate_error(stepper.t())(e)),
            };
            t = stepper.t();
            y = *stepper.y();
            // The crawl guard: a run whose steps have become too short to finish within its
            // budget stops now rather than after the budget.
            if stats.accepted >= window.0 + CRAWL_WINDOW {
                let step_s = (t - window.1) / (stats.accepted - window.0) as f64;
                let projected = (opts.t_end - t) / step_s;
                if projected > CRAWL_FACTOR * opts.max_steps as f64 || step_s.is_nan() {
                    end!(
                        t,
                        y,
                        StopReason::Crawling {
                            t,
                            step_s,
                            projected
                        }
                    );
                }
                window = (stats.accepted, t);
            }
            // The collision guard: checked at every step end, located on the dense output.
            let impact = if clear(t, &y).0 <= 0.0 {
                let dense = stepper.dense().map_err(integrate_error(t))?;
                let mut c = Crossing::new(
                    |tt: f64, yy: &SVector<f64, NX>| clear(tt, yy).0,
                    Direction::Decreasing,
                );
                let e = c.check(dense).unwrap_or(crate::integrate::Event { t, y });
                Some(e)
            } else {
                None
            };
            let needs_dense = watching
                || impact.is_some()
                || (next_out < opts.output_times.len() && opts.output_times[next_out] <= t);
            if needs_dense {
                let dense = stepper.dense().map_err(integrate_error(t))?.clone();
                let stop = opts.max_delta_m.and_then(|_| stop_crossing.check(&dense));
                let rebase = opts
                    .rectify_above_m
                    .and_then(|_| rectify_crossing.check(&dense));
                // The earliest event ends this step.
                let stop = stop.filter(|s| impact.as_ref().is_none_or(|i| s.t <= i.t));
                let rebase = rebase.filter(|r| stop.as_ref().is_none_or(|s| r.t < s.t));
                let rebase = rebase.filter(|r| impact.as_ref().is_none_or(|i| r.t < i.t));
                let t_cut = stop
                    .as_ref()
                    .or(rebase.as_ref())
                    .or(impact.as_ref())
                    .map_or(t, |e| e.t);
                while next_out < opts.output_times.len() && opts.output_times[next_out] <= t_cut {
                    let to = opts.output_times[next_out];
                    samples.push(sample(to, &dense.eval(to))?);
                    next_out += 1;
                }
                if let Some(e) = rebase {
                    let (reference, q, u) = system.split(e.t, &e.y)?;
                    ranges.include(&q);
                    let (r2, q2, u2) = system.rectify(&reference, &q, &u);
                    t = e.t;
                    y = system.join(&r2, &q2, &u2)?;
                    rectifications.push(e.t);
                    if stats.accepted - steps_at_rectification < MIN_STEPS_BETWEEN_RECTIFICATIONS {
                        stalled += 1;
                    } else {
                        stalled = 0;
                    }
                    steps_at_rectification = stats.accepted;
                    if stalled >= MAX_STALLED_RECTIFICATIONS {
                        end!(t, y, StopReason::RectificationStalled { t });
                    }
                    progress(t);
                    continue 'segments;
                }
                if let Some(e) = stop {
                    let last = sample(e.t, &e.y)?;
                    let delta_m = delta(&system.root, &last.q).norm();
                    return Ok(RunResult {
                        ranges: ranges.with_samples(&samples, &last),
                        samples,
                        last,
                        stop: StopReason::DeltaExceeded { t: e.t, delta_m },
                        stats,
                        rectifications,
                    });
                }
                if let Some(e) = impact {
                    let (_, primary, reference) = clear(e.t, &e.y);
                    end!(
                        e.t,
                        e.y,
                        StopReason::Collision {
                            t: e.t,
                            primary,
                            reference
                        }
                    );
                }
            }
            // The step's end, once no event cut it short (an event's own state is the run's
            // last sample, which the ranges take in at the end).
            ranges.include(&y.fixed_rows::<NQ>(r0).into_owned());
            progress(t);
            if interrupted() {
                end!(t, y, StopReason::Interrupted { t });
            }
            if !more {
                break 'segments;
            }
        }
    }
    let last = sample(t, &y)?;
    Ok(RunResult {
        ranges: ranges.with_samples(&samples, &last),
        samples,
        last,
        stop: StopReason::Finished,
        stats,
        rectifications,
    })
}
