//! Turn-and-hold multiple shooting as the paper formulates it (Section VI.III, eqs. 37-39, after
//! Wawrzyniak): a fixed start state at t_i, n intermediate patch points at times evenly spaced
//! to t_f, one sail normal and one slack variable per segment, position and velocity continuity
//! at every patch point, and the final state inside a box around the target through 12 squared
//! slack variables. Minimum-norm Newton with step halving; the converged normals are always
//! re-flown from the start state by an independent propagation before success is reported.
//!
//! Nondimensional (L*, t*), rotating frame `a`, normals in the sunlight frame `l`.
//!
//! Design vector X (10 n + 16 numbers), segment k = 0..n from t_k to t_{k+1}:
//! `[U_0 (3), eta_0, x_1 (6), U_1, eta_1, x_2, ..., x_n, U_n, eta_n, s_low (6), s_upp (6)]`.
//! Constraints F (8 n + 14 numbers), per segment k:
//! `|U_k|^2 - 1` (eq. 33), `-U_k1 + eta_k^2` (sunward, U_s1 >= 0), and for k < n the continuity
//! `x_{k+1}(x_k, U_k) - x_{k+1}` (6; x_0 the fixed start); then the box (eq. 37) with
//! `d = x_f(x_n, U_n) - x_target` and the design half-widths w:
//! `-(d + w) + w s_low^2` (6) and `(d - w) + w s_upp^2` (6), i.e. `-w <= d <= w`
//! componentwise. The slacks are eq. 39's scaled by sqrt(w) (the paper's slack is
//! sqrt(w) s): the same constraints, but the minimum-norm step no longer finds a slack of size
//! sqrt(w) ~ 0.01 the cheapest variable to move. Measured on the paper's case (100-200 km
//! starts): paper-scaled slacks flip sign from one iterate to the next and the iteration
//! wanders for 40-100+ iterations; scaled, Newton converges in 5-11.
//!
//! Step control: a full minimum-norm Newton step is taken when it lowers the best |F| so far,
//! and, up to [`SolverOptions::watchdog`] times in a row, even when it does not (the |U| = 1
//! constraint makes |F| jump by 100x on the first steps of a good path); otherwise the
//! iteration returns to the best iterate and halves its step until |F| drops. A monotone
//! halving line search (watchdog 0) stalls on the paper's case, as the experiment
//! found for Armijo.

use super::segments::SegmentModel;
use super::turn_and_hold::{normal_in_sunlight_frame, TurnAndHold};
use crate::constants::{velocity_unit_m_s, L_STAR_KM};
use crate::cr3bp::{Forcing, OutsideSpan, ReferenceTrajectory, State};
use crate::integrate::IntegrateError;
use nalgebra::{DMatrix, DVector, Vector3, Vector6};

/// The minimum-norm Newton step dX = -DF^T (DF DF^T)^-1 F (Cholesky of the Gram matrix, SVD
/// if that fails); `None` if it is singular or not finite.
fn min_norm_step(j: &DMatrix<f64>, f: &DVector<f64>) -> Option<DVector<f64>> {
    let jt = j.transpose();
    let gram = j * &jt;
    let y = match gram.clone().cholesky() {
        Some(c) => c.solve(f),
        None => gram.svd(true, true).solve(f, 1e-14).ok()?,
    };
    let dx = -(&jt * y);
    dx.iter().all(|v| v.is_finite()).then_some(dx)
}

/// Largest number of intermediate patch points accepted.
pub const MAX_PATCH_POINTS: usize = 200;

/// Half-widths of the box around the target state, per component, `a` frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoxHalfWidths {
    /// Half-width of each position component x, y, z (km).
    pub position_km: f64,
    /// Half-width of each velocity component x', y', z' relative to the rotating frame (m/s).
    pub velocity_m_s: f64,
}

impl Default for BoxHalfWidths {
    /// 20 km and 0.1 m/s per component (0.000052 and 0.0000976 nondimensional): tight enough
    /// that a sail inside it is back on its reference for all practical purposes (the
    /// spinning sail's drift is 1300 km by 0.35 rev), loose enough that the paper's case has
    /// room. One of the two boxes the feasibility study used.
    fn default() -> Self {
        Self {
            position_km: 20.0,
            velocity_m_s: 0.1,
        }
    }
}

impl BoxHalfWidths {
    /// The six half-widths, nondimensional: position over L*, velocity over L*/t*.
    pub fn nondimensional(&self) -> Vector6<f64> {
        let p = self.position_km / L_STAR_KM;
        let v = self.velocity_m_s / velocity_unit_m_s();
        Vector6::new(p, p, p, v, v, v)
    }
}

/// Why a multiple-shooting problem could not be set up or evaluated. Non-convergence is not an
/// error: it is reported in [`Design`].
#[derive(Debug, thiserror::Error)]
pub enum ControlError {
    /// No intermediate patch points, or too many.
    #[error("the number of intermediate patch points must be 1..={MAX_PATCH_POINTS}, got {0}")]
    PatchPoints(usize),
    /// The window is empty or reversed.
    #[error("the start time {t_start} must be before the end time {t_end}")]
    Window {
        /// Start time (nondimensional).
        t_start: f64,
        /// End time (nondimensional).
        t_end: f64,
    },
    /// A box half-width is zero, negative or not finite.
    #[error("box half-widths must be positive and finite (position {position_km} km, velocity {velocity_m_s} m/s)")]
    Box {
        /// Position half-width (km).
        position_km: f64,
        /// Velocity half-width (m/s).
        velocity_m_s: f64,
    },
    /// A number of the problem is not finite, or a_c is not positive.
    #[error("{0} is not finite (or a_c is not positive)")]
    NotFinite(&'static str),
    /// The guess has the wrong number of patch states or normals.
    #[error("the guess has {states} patch states and {normals} normals; expected {n} and {}", n + 1)]
    GuessSize {
        /// Patch states given.
        states: usize,
        /// Normals given.
        normals: usize,
        /// Intermediate patch points of the problem.
        n: usize,
    },
    /// The reference is not a sail orbit.
    #[error("turn-and-hold control needs a solar-sail reference orbit")]
    NotASail,
    /// A time is outside the reference's span.
    #[error(transparent)]
    Reference(#[from] OutsideSpan),
    /// The design did not converge, or its re-flown normals miss the box.
    #[error("turn-and-hold design not converged ({stop} after {iterations} iterations, residual {residual:.2e}, largest: {worst}); re-flown miss {miss_km:.3} km, {miss_m_s:.4} m/s, inside the box: {inside_box}")]
    NotConverged {
        /// Why the iteration stopped.
        stop: &'static str,
        /// Newton iterations taken.
        iterations: usize,
        /// |F| reached (nondimensional).
        residual: f64,
        /// The constraint group with the largest residual.
        worst: String,
        /// Re-flown final position error (km).
        miss_km: f64,
        /// Re-flown final velocity error (m/s).
        miss_m_s: f64,
        /// Whether the re-flown final state is inside the box.
        inside_box: bool,
    },
    /// A propagation failed (of the initial guess, or of the re-flown normals).
    #[error("propagation failed: {0}")]
    Integrate(#[from] IntegrateError),
    /// A coupled-model segment could not be set up or flown.
    #[error("coupled segment: {0}")]
    Coupled(#[from] crate::coupled::CoupledError),
    /// The first design of a window did not converge.
    #[error("{0}")]
    Infeasible(Box<Infeasibility>),
    /// Zero designs asked for.
    #[error("iterations must be at least 1 (the first design)")]
    Iterations,
    /// The control window is not inside the run.
    #[error("the control window {t_start_s:.0} s .. {t_end_s:.0} s must lie inside the run (0 .. {run_end_s:.0} s)")]
    OutsideRun {
        /// Window start (s).
        t_start_s: f64,
        /// Window end (s).
        t_end_s: f64,
        /// The run's end (s).
        run_end_s: f64,
    },
    /// A station-keeping horizon shorter than two patch spacings, or a non-positive one.
    #[error("the station-keeping horizon ({horizon_s:.0} s) must be positive and at least two patch spacings ({spacing_s:.0} s)")]
    Horizon {
        /// Horizon (s).
        horizon_s: f64,
        /// Patch spacing (s).
        spacing_s: f64,
    },
    /// The interrupt flag was set during a design in the coupled model.
    #[error("interrupted during the turn-and-hold design")]
    Interrupted,
    /// A coupled-model segment ended before its end time (collision, step budget, ...).
    #[error("{0}")]
    Segment(String),
}

/// Why the turn-and-hold design found no solution for a window (a local Newton iteration from
/// the reference guess; other solutions may exist): the best iterate's miss and limits, and how much
/// of the drift the window can recover.
#[derive(Debug, Clone, PartialEq)]
pub struct Infeasibility {
    /// Why the iteration stopped.
    pub stop: &'static str,
    /// Newton iterations taken.
    pub iterations: usize,
    /// |F| reached (nondimensional).
    pub residual: f64,
    /// The constraint group with the largest residual.
    pub worst: String,
    /// Best re-flown final position error (km).
    pub miss_km: f64,
    /// Best re-flown final velocity error (m/s).
    pub miss_m_s: f64,
    /// Box components at or beyond a face, e.g. "x, z'".
    pub box_faces: String,
    /// Segments whose normal is within 3 deg of edge-on.
    pub edge_on: Vec<usize>,
    /// The start's offset from the reference (km).
    pub offset_km: f64,
    /// The start's velocity offset from the reference (m/s).
    pub offset_m_s: f64,
    /// The largest recoverable offset along the same direction (km); 0 if none.
    pub recoverable_km: f64,
    /// Its velocity part (m/s).
    pub recoverable_m_s: f64,
}

impl std::fmt::Display for Infeasibility {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let Infeasibility {
            stop,
            iterations,
            residual,
            worst,
            miss_km,
            miss_m_s,
            box_faces,
            edge_on,
            offset_km,
            offset_m_s,
            recoverable_km,
            recoverable_m_s,
        } = self;
        write!(f, "the turn-and-hold design found no solution over the window ({stop} after {iterations} iterations, residual {residual:.2e}, largest: {worst}); best re-flown miss {miss_km:.1} km, {miss_m_s:.3} m/s; box faces at their limits: {box_faces}; segments edge-on to the Sun: {edge_on:?}. The start is {offset_km:.1} km, {offset_m_s:.3} m/s off the reference; along the same offset the window recovers at most {recoverable_km:.1} km, {recoverable_m_s:.3} m/s")
    }
}

/// Settings of the Newton iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverOptions {
    /// Iteration budget (Jacobian evaluations).
    pub max_iterations: usize,
    /// Convergence: |F| (2-norm, nondimensional) below this.
    pub tolerance: f64,
    /// Halvings of a Newton step tried before the iteration is declared stalled.
    pub max_halvings: usize,
    /// Watchdog: how many consecutive full Newton steps may leave |F| above the best value
    /// reached before the iteration returns to the best iterate and halves its step. 0 is a
    /// monotone line search (every step must reduce |F|).
    pub watchdog: usize,
    /// rtol = atol of every DOP853 propagation (design and re-flight).
    pub integration_tol: f64,
    /// The design box is the verification box shrunk by this fraction, so the re-flown path,
    /// which differs from the design by the residual amplified along the path, lands inside
    /// the verification box even when the design sits on a face.
    pub design_margin: f64,
}

impl Default for SolverOptions {
    /// 100 iterations, |F| < 1e-10, 12 halvings, watchdog 10, integration tolerance 1e-12,
    /// 1 % margin.
    fn default() -> Self {
        Self {
            max_iterations: 100,
            tolerance: 1e-10,
            max_halvings: 12,
            watchdog: 10,
            integration_tol: 1e-12,
            design_margin: 0.01,
        }
    }
}

/// An initial guess: the n intermediate patch states and the n + 1 normals (`l` components).
#[derive(Debug, Clone, PartialEq)]
pub struct Guess {
    /// States at t_1 .. t_n (nondimensional, `a` frame).
    pub patch_states: Vec<State>,
    /// Normal of each segment, `l` components.
    pub normals_l: Vec<Vector3<f64>>,
}

/// A turn-and-hold multiple-shooting problem. `D` propagates one segment: the paper's
/// point-mass [`TurnAndHold`] model by default, or the coupled model
/// ([`super::coupled::CoupledSegments`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Problem<D = TurnAndHold> {
    /// The segment dynamics (for [`TurnAndHold`], a_c fixed by the reference).
    pub dynamics: D,
    /// Start time t_i (nondimensional, 0 at the reference epoch).
    pub t_start: f64,
    /// The fixed start state (nondimensional, `a` frame).
    pub start: State,
    /// Final time t_f (nondimensional).
    pub t_end: f64,
    /// The target: the reference state at t_f (nondimensional, `a` frame).
    pub target: State,
    /// Number n of intermediate patch points (the paper uses 7).
    pub patch_points: usize,
    /// The box around the target the final state must reach.
    pub half_widths: BoxHalfWidths,
}

/// The result of a design: the Newton iteration's outcome and the re-flown path's miss.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    /// True only if Newton reached the tolerance AND the re-flown normals end inside the box.
    pub converged: bool,
    /// Newton reached |F| < tolerance (whatever the re-flight shows).
    pub newton_converged: bool,
    /// Newton iterations taken (Jacobian evaluations that produced a step).
    pub iterations: usize,
    /// |F| at the last iterate (nondimensional).
    pub residual: f64,
    /// Why the iteration stopped: "converged", "iteration budget", "stalled" or "singular".
    pub stop: &'static str,
    /// |F| at the initial guess and after every iteration (nondimensional).
    pub history: Vec<f64>,
    /// Patch times t_i = t_0 < t_1 < ... < t_n < t_{n+1} = t_f (nondimensional).
    pub times: Vec<f64>,
    /// The normal of each of the n + 1 segments, `l` components, normalised.
    pub normals_l: Vec<Vector3<f64>>,
    /// The start state and the n designed patch states (nondimensional, `a` frame).
    pub patch_states: Vec<State>,
    /// Largest continuity error |x_{k+1}(x_k, U_k) - x_{k+1}| of the design (nondimensional).
    pub max_continuity_error: f64,
    /// Final state of the re-flown path (nondimensional, `a` frame).
    pub final_state: State,
    /// The target state (nondimensional, `a` frame).
    pub target: State,
    /// Re-flown final position minus target, km per component (`a` frame).
    pub final_delta_km: Vector3<f64>,
    /// Re-flown final velocity minus target, m/s per component (`a` frame).
    pub final_delta_m_s: Vector3<f64>,
    /// |final position - target position| of the re-flown path (km).
    pub final_position_error_km: f64,
    /// |final velocity - target velocity| of the re-flown path (m/s).
    pub final_velocity_error_m_s: f64,
    /// Largest distance between a re-flown patch-time position and the designed patch state
    /// (km): large values mean the design's arcs do not join.
    pub max_patch_gap_km: f64,
    /// The re-flown final state is inside the (verification) box, every component.
    pub inside_box: bool,
    /// Per component (x, y, z, x', y', z'): +1 or -1 where the re-flown final offset is at or
    /// beyond the upper or lower face (|d| >= w (1 - 2 margin)), 0 inside.
    pub box_faces: [i8; 6],
    /// The constraint group with the largest residual at the reported iterate, e.g.
    /// "continuity at patch point 3 (6.1e-4)", "box (2.0e-5)", "unit normal of segment 0 (...)".
    pub worst_constraint: String,
    /// Segments whose normal is within about 3 deg of edge-on (U_s1 < 0.05): the sunward
    /// constraint is at its limit and the Jacobian column of that normal is nearly singular.
    pub edge_on_segments: Vec<usize>,
}

impl Problem {
    /// A problem about a sail reference: the sail's a_c, the target the reference state at
    /// `t_end`. Errors if the reference has no sail or `t_end` is outside its span.
    pub fn on_reference(
        reference: &ReferenceTrajectory,
        start: State,
        t_start: f64,
        t_end: f64,
        patch_points: usize,
        half_widths: BoxHalfWidths,
    ) -> Result<Self, ControlError> {
        let dynamics = reference.dynamics();
        let Forcing::Sail(sail) = dynamics.forcing else {
            return Err(ControlError::NotASail);
        };
        let p = Self {
            dynamics: TurnAndHold::new(dynamics.model, sail.ac),
            t_start,
            start,
            t_end,
            target: reference.state(t_end)?,
            patch_points,
            half_widths,
        };
        if !(sail.ac.is_finite() && sail.ac > 0.0) {
            return Err(ControlError::NotFinite("a_c"));
        }
        p.validate()?;
        Ok(p)
    }
}

impl<D> Problem<D> {
    /// The same problem with its segments propagated by `dynamics` (e.g. the coupled model).
    pub fn with_dynamics<E>(self, dynamics: E) -> Problem<E> {
        Problem {
            dynamics,
            t_start: self.t_start,
            start: self.start,
            t_end: self.t_end,
            target: self.target,
            patch_points: self.patch_points,
            half_widths: self.half_widths,
        }
    }

    /// The default guess: patch states on the reference at the patch times, every normal the
    /// reference's own (fixed in `l`).
    pub fn reference_guess(&self, reference: &ReferenceTrajectory) -> Result<Guess, ControlError> {
        let Forcing::Sail(sail) = reference.dynamics().forcing else {
            return Err(ControlError::NotASail);
        };
        let times = self.times();
        let patch_states = times[1..=self.patch_points]
            .iter()
            .map(|&t| reference.state(t))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Guess {
            patch_states,
            normals_l: vec![normal_in_sunlight_frame(&sail); self.patch_points + 1],
        })
    }

    /// Check sizes, times and box.
    pub fn validate(&self) -> Result<(), ControlError> {
        let n = self.patch_points;
        if n == 0 || n > MAX_PATCH_POINTS {
            return Err(ControlError::PatchPoints(n));
        }
        if !(self.t_start.is_finite() && self.t_end.is_finite()) {
            return Err(ControlError::NotFinite("a patch time"));
        }
        if self.t_start >= self.t_end {
            return Err(ControlError::Window {
                t_start: self.t_start,
                t_end: self.t_end,
            });
        }
        let b = self.half_widths;
        let ok = |w: f64| w.is_finite() && w > 0.0;
        if !(ok(b.position_km) && ok(b.velocity_m_s)) {
            return Err(ControlError::Box {
                position_km: b.position_km,
                velocity_m_s: b.velocity_m_s,
            });
        }
        if !self.start.iter().all(|v| v.is_finite()) {
            return Err(ControlError::NotFinite("the start state"));
        }
        if !self.target.iter().all(|v| v.is_finite()) {
            return Err(ControlError::NotFinite("the target state"));
        }
        Ok(())
    }

    /// The n + 2 patch times, evenly spaced from t_start to t_end.
    pub fn times(&self) -> Vec<f64> {
        let m = self.patch_points + 1;
        (0..=m)
            .map(|k| {
                if k == m {
                    self.t_end
                } else {
                    self.t_start + (self.t_end - self.t_start) * k as f64 / m as f64
                }
            })
            .collect()
    }

    /// Length of the design vector, 10 n + 16.
    pub fn variables(&self) -> usize {
        10 * self.patch_points + 16
    }

    /// Number of constraints, 8 n + 14.
    pub fn constraints(&self) -> usize {
        8 * self.patch_points + 14
    }

    fn design_widths(&self, opts: &SolverOptions) -> Vector6<f64> {
        self.half_widths.nondimensional() * (1.0 - opts.design_margin)
    }
}

impl<D: SegmentModel> Problem<D> {
    /// Pack a guess into a design vector; eta = sqrt(max(U_s1, 0)), and the box slacks from
    /// the guess's own final state (clamped to a small positive value outside the box).
    pub fn design_vector(
        &self,
        guess: &Guess,
        opts: &SolverOptions,
    ) -> Result<DVector<f64>, ControlError> {
        let n = self.patch_points;
        if guess.patch_states.len() != n || guess.normals_l.len() != n + 1 {
            return Err(ControlError::GuessSize {
                states: guess.patch_states.len(),
                normals: guess.normals_l.len(),
                n,
            });
        }
        let mut x = DVector::zeros(self.variables());
        for k in 0..=n {
            let u = guess.normals_l[k];
            x.rows_mut(10 * k, 3).copy_from(&u);
            x[10 * k + 3] = u[0].max(0.0).sqrt();
            if k < n {
                x.rows_mut(10 * k + 4, 6).copy_from(&guess.patch_states[k]);
            }
        }
        let times = self.times();
        let last = if n == 0 {
            self.start
        } else {
            guess.patch_states[n - 1]
        };
        let xf = self.dynamics.propagate(
            &last,
            times[n],
            times[n + 1],
            &guess.normals_l[n],
            opts.integration_tol,
        )?;
        let d = xf - self.target;
        let w = self.design_widths(opts);
        for i in 0..6 {
            let floor = 1e-2 * w[i];
            let c = w[i];
            x[10 * n + 4 + i] = ((d[i] + w[i]).max(floor) / c).sqrt();
            x[10 * n + 10 + i] = ((w[i] - d[i]).max(floor) / c).sqrt();
        }
        Ok(x)
    }

    fn state_of(&self, x: &DVector<f64>, k: usize) -> State {
        if k == 0 {
            self.start
        } else {
            State::from_column_slice(&x.as_slice()[10 * (k - 1) + 4..10 * (k - 1) + 10])
        }
    }

    fn normal_of(x: &DVector<f64>, k: usize) -> Vector3<f64> {
        Vector3::from_column_slice(&x.as_slice()[10 * k..10 * k + 3])
    }

    /// F(X) (eq. 39), with the design box (`opts.design_margin`).
    pub fn residual(
        &self,
        x: &DVector<f64>,
        opts: &SolverOptions,
    ) -> Result<DVector<f64>, ControlError> {
        self.evaluate(x, opts, false).map(|(f, _)| f)
    }

    /// F(X) and its analytic Jacobian DF (rows constraints, columns variables), the segment
    /// sensitivities from the variational equations.
    pub fn residual_and_jacobian(
        &self,
        x: &DVector<f64>,
        opts: &SolverOptions,
    ) -> Result<(DVector<f64>, DMatrix<f64>), ControlError> {
        self.evaluate(x, opts, true)
            .map(|(f, j)| (f, j.expect("jacobian requested")))
    }

    fn evaluate(
        &self,
        x: &DVector<f64>,
        opts: &SolverOptions,
        with_jacobian: bool,
    ) -> Result<(DVector<f64>, Option<DMatrix<f64>>), ControlError> {
        let n = self.patch_points;
        let times = self.times();
        let w = self.design_widths(opts);
        let mut f = DVector::zeros(self.constraints());
        let mut j = with_jacobian.then(|| DMatrix::zeros(self.constraints(), self.variables()));
        for k in 0..=n {
            let (uo, eo, ro) = (10 * k, 10 * k + 3, 8 * k);
            let u = Self::normal_of(x, k);
            let eta = x[eo];
            f[ro] = u.norm_squared() - 1.0;
            f[ro + 1] = -u[0] + eta * eta;
            let s0 = self.state_of(x, k);
            let (end, stm, du) = if with_jacobian {
                let arc = self.dynamics.propagate_variational(
                    &s0,
                    times[k],
                    times[k + 1],
                    &u,
                    opts.integration_tol,
                )?;
                (arc.state, Some(arc.stm), Some(arc.du))
            } else {
                let s = self.dynamics.propagate(
                    &s0,
                    times[k],
                    times[k + 1],
                    &u,
                    opts.integration_tol,
                )?;
                (s, None, None)
            };
            if let Some(j) = j.as_mut() {
                for c in 0..3 {
                    j[(ro, uo + c)] = 2.0 * u[c];
                }
                j[(ro + 1, uo)] = -1.0;
                j[(ro + 1, eo)] = 2.0 * eta;
            }
            // Rows of this segment's end condition, and the sign each carries: continuity
            // (k < n) once with +1; the box twice, lower with -1 and upper with +1.
            let blocks: Vec<(usize, f64)> = if k < n {
                let next = self.state_of(x, k + 1);
                f.rows_mut(ro + 2, 6).copy_from(&(end - next));
                if let Some(j) = j.as_mut() {
                    for i in 0..6 {
                        j[(ro + 2 + i, 10 * k + 4 + i)] = -1.0;
                    }
                }
                vec![(ro + 2, 1.0)]
            } else {
                let d = end - self.target;
                let (lo, up) = (10 * n + 4, 10 * n + 10);
                for i in 0..6 {
                    let c = w[i];
                    f[ro + 2 + i] = -(d[i] + w[i]) + c * x[lo + i] * x[lo + i];
                    f[ro + 8 + i] = (d[i] - w[i]) + c * x[up + i] * x[up + i];
                    if let Some(j) = j.as_mut() {
                        j[(ro + 2 + i, lo + i)] = 2.0 * c * x[lo + i];
                        j[(ro + 8 + i, up + i)] = 2.0 * c * x[up + i];
                    }
                }
                vec![(ro + 2, -1.0), (ro + 8, 1.0)]
            };
            if let (Some(j), Some(stm), Some(du)) = (j.as_mut(), stm, du) {
                for (row, sign) in blocks {
                    j.view_mut((row, uo), (6, 3)).copy_from(&(du * sign));
                    if k > 0 {
                        j.view_mut((row, 10 * (k - 1) + 4), (6, 6))
                            .copy_from(&(stm * sign));
                    }
                }
            }
        }
        Ok((f, j))
    }

    /// Solve from `guess` by minimum-norm Newton, dX = -DF^T (DF DF^T)^-1 F, halving a step
    /// that does not reduce |F|; then re-fly the normals from the start state with an
    /// independent propagation (no STM) and measure the miss against the box.
    pub fn solve(&self, guess: &Guess, opts: &SolverOptions) -> Result<Design, ControlError> {
        self.validate()?;
        let mut x = self.design_vector(guess, opts)?;
        let (mut f, mut j) = self.residual_and_jacobian(&x, opts)?;
        // The best iterate so far (smallest |F|), with its F and DF.
        let mut best = (x.clone(), f.clone(), j.clone());
        let mut iterations = 0;
        let mut strikes = 0;
        let mut stop = "iteration budget";
        let mut history = vec![f.norm()];
        loop {
            if f.norm() < opts.tolerance {
                stop = "converged";
                break;
            }
            if iterations >= opts.max_iterations {
                break;
            }
            let Some(dx) = min_norm_step(&j, &f) else {
                stop = "singular";
                break;
            };
            iterations += 1;
            let trial = self.residual(&(&x + &dx), opts).ok();
            let best_norm = best.1.norm();
            match trial {
                Some(ft) if ft.norm() < best_norm || strikes < opts.watchdog => {
                    // A full Newton step: it lowers the best |F|, or the watchdog still
                    // allows it to wander.
                    strikes = if ft.norm() < best_norm {
                        0
                    } else {
                        strikes + 1
                    };
                    x += dx;
                }
                _ => {
                    // Back to the best iterate and halve its Newton step until |F| drops.
                    strikes = 0;
                    let Some(dxb) = min_norm_step(&best.2, &best.1) else {
                        stop = "singular";
                        break;
                    };
                    let mut lambda = 1.0;
                    let mut found = None;
                    for _ in 0..=opts.max_halvings {
                        let xt = &best.0 + &dxb * lambda;
                        if let Ok(ft) = self.residual(&xt, opts) {
                            if ft.norm() < best_norm {
                                found = Some(xt);
                                break;
                            }
                        }
                        lambda *= 0.5;
                    }
                    match found {
                        Some(xt) => x = xt,
                        None => {
                            stop = "stalled";
                            break;
                        }
                    }
                }
            }
            (f, j) = match self.residual_and_jacobian(&x, opts) {
                Ok(fj) => fj,
                Err(_) => {
                    // An iterate that cannot be propagated (through a primary): treat as a
                    // failed step and return to the best iterate.
                    strikes = opts.watchdog;
                    x = best.0.clone();
                    (best.1.clone(), best.2.clone())
                }
            };
            history.push(f.norm());
            if f.norm() < best.1.norm() {
                best = (x.clone(), f.clone(), j.clone());
            }
        }
        let (x, f) = if f.norm() <= best.1.norm() {
            (x, f)
        } else {
            (best.0, best.1)
        };
        let mut design = self.report(&x, f.norm(), iterations, stop, opts)?;
        design.history = history;
        Ok(design)
    }

    /// Re-fly the normals (each normalised) from the start state with state-only DOP853
    /// propagations; returns the state at every patch time t_1 .. t_{n+1}.
    pub fn refly(&self, normals_l: &[Vector3<f64>], tol: f64) -> Result<Vec<State>, ControlError> {
        let times = self.times();
        let mut s = self.start;
        let mut out = Vec::with_capacity(normals_l.len());
        for (k, u) in normals_l.iter().enumerate() {
            s = self
                .dynamics
                .propagate(&s, times[k], times[k + 1], &u.normalize(), tol)?;
            out.push(s);
        }
        Ok(out)
    }

    fn report(
        &self,
        x: &DVector<f64>,
        residual: f64,
        iterations: usize,
        stop: &'static str,
        opts: &SolverOptions,
    ) -> Result<Design, ControlError> {
        let n = self.patch_points;
        let normals_l: Vec<Vector3<f64>> =
            (0..=n).map(|k| Self::normal_of(x, k).normalize()).collect();
        let patch_states: Vec<State> = (0..=n).map(|k| self.state_of(x, k)).collect();
        let f = self.residual(x, opts)?;
        let max_continuity_error = (0..n)
            .map(|k| f.rows(8 * k + 2, 6).norm())
            .fold(0.0, f64::max);
        let flown = self.refly(&normals_l, opts.integration_tol)?;
        let max_patch_gap_km = (1..=n)
            .map(|k| (flown[k - 1] - patch_states[k]).fixed_rows::<3>(0).norm() * L_STAR_KM)
            .fold(0.0, f64::max);
        let final_state = flown[n];
        let d = final_state - self.target;
        let w = self.half_widths.nondimensional();
        let inside_box = (0..6).all(|i| d[i].abs() <= w[i]);
        let mut box_faces = [0i8; 6];
        for i in 0..6 {
            if d[i].abs() >= w[i] * (1.0 - 2.0 * opts.design_margin) {
                box_faces[i] = d[i].signum() as i8;
            }
        }
        let vu = velocity_unit_m_s();
        let final_delta_km = d.fixed_rows::<3>(0) * L_STAR_KM;
        let final_delta_m_s = d.fixed_rows::<3>(3) * vu;
        let newton_converged = stop == "converged";
        let mut groups: Vec<(String, f64)> = Vec::new();
        for k in 0..=n {
            groups.push((format!("unit normal of segment {k}"), f[8 * k].abs()));
            groups.push((format!("sunward side of segment {k}"), f[8 * k + 1].abs()));
            if k < n {
                groups.push((
                    format!("continuity at patch point {}", k + 1),
                    f.rows(8 * k + 2, 6).norm(),
                ));
            }
        }
        groups.push(("box".to_string(), f.rows(8 * n + 2, 12).norm()));
        let worst = groups
            .into_iter()
            .fold((String::new(), -1.0), |a, b| if b.1 > a.1 { b } else { a });
        let worst_constraint = format!("{} ({:.1e})", worst.0, worst.1);
        Ok(Design {
            converged: newton_converged && inside_box,
            newton_converged,
            iterations,
            residual,
            stop,
            history: Vec::new(),
            times: self.times(),
            edge_on_segments: (0..=n).filter(|&k| normals_l[k][0] < 0.05).collect(),
            normals_l,
            patch_states,
            max_continuity_error,
            final_state,
            target: self.target,
            final_position_error_km: final_delta_km.norm(),
            final_velocity_error_m_s: final_delta_m_s.norm(),
            final_delta_km,
            final_delta_m_s,
            max_patch_gap_km,
            inside_box,
            box_faces,
            worst_constraint,
        })
    }
}

impl Design {
    /// The design if it converged (Newton and the re-flown box check), otherwise
    /// [`ControlError::NotConverged`] with the residual, iterations and miss.
    pub fn require_converged(self) -> Result<Self, ControlError> {
        if self.converged {
            Ok(self)
        } else {
            Err(ControlError::NotConverged {
                stop: self.stop,
                iterations: self.iterations,
                residual: self.residual,
                worst: self.worst_constraint.clone(),
                miss_km: self.final_position_error_km,
                miss_m_s: self.final_velocity_error_m_s,
                inside_box: self.inside_box,
            })
        }
    }
}

/// Design the paper's decoupled turn-and-hold corrections about a sail reference: the problem
/// of [`Problem::on_reference`] solved from [`Problem::reference_guess`].
pub fn design_on_reference(
    reference: &ReferenceTrajectory,
    start: State,
    t_start: f64,
    t_end: f64,
    patch_points: usize,
    half_widths: BoxHalfWidths,
    opts: &SolverOptions,
) -> Result<Design, ControlError> {
    let problem =
        Problem::on_reference(reference, start, t_start, t_end, patch_points, half_widths)?;
    let guess = problem.reference_guess(reference)?;
    problem.solve(&guess, opts)
}
