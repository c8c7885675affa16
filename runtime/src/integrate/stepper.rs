//! The adaptive step-size driver shared by every [`Method`]: Hairer's step-size control with
//! Lund stabilisation and his initial step guess (HINIT), as in `dop853.f` / `dopri5.f`.

use super::error::IntegrateError;
use super::method::{Method, Rhs, Trial};
use super::tolerance::{Tolerance, Tolerances};
use nalgebra::SVector;

/// Safety factor of the step-size update (Hairer's SAFE).
const SAFETY: f64 = 0.9;
/// Factor a step shrinks by after a non-finite trial.
const NON_FINITE_SHRINK: f64 = 0.1;

/// Integration options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options<const N: usize> {
    /// Relative and absolute tolerances.
    pub tol: Tolerances<N>,
    /// First step size; `None` lets Hairer's HINIT guess it.
    pub h_initial: Option<f64>,
    /// Largest step size; `None` means |t_end - t0|.
    pub h_max: Option<f64>,
    /// Budget of trial steps (accepted plus rejected).
    pub max_steps: usize,
}

impl<const N: usize> Options<N> {
    /// Options with the given tolerances (each a scalar or per component), a guessed first step,
    /// no step limit beyond the interval and a budget of 100 000 steps.
    pub fn new(rtol: impl Into<Tolerance<N>>, atol: impl Into<Tolerance<N>>) -> Self {
        Self {
            tol: Tolerances {
                rtol: rtol.into(),
                atol: atol.into(),
            },
            h_initial: None,
            h_max: None,
            max_steps: 100_000,
        }
    }

    /// Set the step budget.
    pub fn max_steps(mut self, n: usize) -> Self {
        self.max_steps = n;
        self
    }

    /// Set the largest step size.
    pub fn h_max(mut self, h: f64) -> Self {
        self.h_max = Some(h);
        self
    }

    /// Set the first step size.
    pub fn h_initial(mut self, h: f64) -> Self {
        self.h_initial = Some(h);
        self
    }
}

/// Step statistics.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected trial steps (error too large or non-finite).
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub evaluations: usize,
}

/// The last accepted step, kept to build its continuous extension on request.
#[derive(Clone, Copy)]
struct LastStep<const N: usize> {
    t: f64,
    y: SVector<f64, N>,
    f: SVector<f64, N>,
    h: f64,
}

/// Steps an ODE from `t0` towards `t_end` one accepted step at a time.
///
/// After each accepted step [`Stepper::dense`] gives that step's continuous extension, so a driver
/// can sample output times or locate events itself. The step loop allocates nothing.
pub struct Stepper<const N: usize, M: Method<N>, R: Rhs<N>> {
    method: M,
    rhs: R,
    opts: Options<N>,
    t_end: f64,
    dir: f64,
    h_max: f64,
    t: f64,
    y: SVector<f64, N>,
    f: SVector<f64, N>,
    h: f64,
    facold: f64,
    reject: bool,
    finished: bool,
    last: Option<LastStep<N>>,
    dense: Option<M::Dense>,
    stats: Stats,
}

fn all_finite<const N: usize>(v: &SVector<f64, N>) -> bool {
    v.iter().all(|x| x.is_finite())
}

impl<const N: usize, M: Method<N>, R: Rhs<N>> Stepper<N, M, R> {
    /// Set up an integration of `rhs` from `(t0, y0)` to `t_end` (forwards or backwards).
    pub fn new(
        method: M,
        mut rhs: R,
        t0: f64,
        y0: SVector<f64, N>,
        t_end: f64,
        opts: &Options<N>,
    ) -> Result<Self, IntegrateError> {
        if !t0.is_finite() || !t_end.is_finite() {
            return Err(IntegrateError::InvalidInput(format!(
                "times must be finite (t0 = {t0}, t_end = {t_end})"
            )));
        }
        if !all_finite(&y0) {
            return Err(IntegrateError::InvalidInput(
                "initial state is not finite".into(),
            ));
        }
        if !opts.tol.is_valid() {
            return Err(IntegrateError::InvalidInput(
                "tolerances must be finite, non-negative and not both zero".into(),
            ));
        }
        let span = (t_end - t0).abs();
        let h_max = opts.h_max.map_or(span, |h| h.abs().min(span));
        if opts.h_max.is_some_and(|h| !(h.is_finite() && h > 0.0)) {
            return Err(IntegrateError::InvalidInput(
                "h_max must be positive".into(),
            ));
        }
        let mut f0 = SVector::zeros();
        rhs.eval(t0, &y0, &mut f0)
            .map_err(|source| IntegrateError::Rhs { t: t0, source })?;
        if !all_finite(&f0) {
            return Err(IntegrateError::NonFinite { t: t0 });
        }
        let dir = if t_end >= t0 { 1.0 } else { -1.0 };
        let mut stepper = Self {
            method,
            rhs,
            opts: *opts,
            t_end,
            dir,
            h_max,
            t: t0,
            y: y0,
            f: f0,
            h: 0.0,
            facold: 1.0e-4,
            reject: false,
            finished: span == 0.0,
            last: None,
            dense: None,
            stats: Stats::default(),
        };
        if !stepper.finished {
            stepper.h = match opts.h_initial {
                Some(h) if h.is_finite() && h != 0.0 => dir * h.abs().min(h_max),
                Some(_) => {
                    return Err(IntegrateError::InvalidInput(
                        "h_initial must be finite and non-zero".into(),
                    ))
                }
                None => stepper.initial_step()?,
            };
        }
        Ok(stepper)
    }

    /// Hairer's HINIT: h such that h^ORDER max(|f0|, |f'|) = 0.01 in the weighted norm.
    fn initial_step(&mut self) -> Result<f64, IntegrateError> {
        let tol = self.opts.tol;
        let sk = |i: usize, y: &SVector<f64, N>| tol.weight(i, y[i], y[i]);
        let (mut dnf, mut dny) = (0.0, 0.0);
        for i in 0..N {
            dnf += (self.f[i] / sk(i, &self.y)).powi(2);
            dny += (self.y[i] / sk(i, &self.y)).powi(2);
        }
        let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
            1.0e-6
        } else {
            (dny / dnf).sqrt() * 0.01
        };
        h = h.min(self.h_max) * self.dir;
        let y1 = self.y + self.f * h;
        let mut f1 = SVector::zeros();
        self.rhs
            .eval(self.t + h, &y1, &mut f1)
            .map_err(|source| IntegrateError::Rhs { t: self.t, source })?;
        let mut der2 = 0.0;
        for i in 0..N {
            der2 += ((f1[i] - self.f[i]) / sk(i, &self.y)).powi(2);
        }
        let der2 = der2.sqrt() / h.abs();
        let der12 = der2.max(dnf.sqrt());
        let h1 = if !der12.is_finite() {
            h.abs() * 1.0e-3
        } else if der12 <= 1e-15 {
            1.0e-6_f64.max(h.abs() * 1.0e-3)
        } else {
            (0.01 / der12).powf(1.0 / M::ORDER as f64)
        };
        Ok(self.dir * (100.0 * h.abs()).min(h1).min(self.h_max))
    }

    /// Take one accepted step. Returns `Ok(false)` once `t_end` has been reached.
    pub fn step(&mut self) -> Result<bool, IntegrateError> {
        if self.finished {
            return Ok(false);
        }
        self.dense = None;
        let mut non_finite = false;
        let expo = M::ERROR_EXPONENT;
        loop {
            if self.stats.accepted + self.stats.rejected >= self.opts.max_steps {
                return Err(IntegrateError::TooManySteps {
                    max_steps: self.opts.max_steps,
                    t: self.t,
                    t_end: self.t_end,
                });
            }
            if 0.1 * self.h.abs() <= self.t.abs() * f64::EPSILON || self.h.abs() < f64::MIN_POSITIVE
            {
                return Err(if non_finite {
                    IntegrateError::NonFinite { t: self.t }
                } else {
                    IntegrateError::StepSizeUnderflow {
                        t: self.t,
                        h: self.h,
                    }
                });
            }
            let mut h = self.h;
            let last = (self.t + 1.01 * h - self.t_end) * self.dir > 0.0;
            if last {
                h = self.t_end - self.t;
            }
            let Trial { y_new, f_new, err } = self
                .method
                .trial(&mut self.rhs, self.t, &self.y, &self.f, h, &self.opts.tol)
                .map_err(|source| IntegrateError::Rhs { t: self.t, source })?;
            self.stats.evaluations = self.rhs.evaluations();
            if !err.is_finite() || !all_finite(&y_new) || !all_finite(&f_new) {
                non_finite = true;
                self.stats.rejected += 1;
                self.reject = true;
                self.h = h * NON_FINITE_SHRINK;
                continue;
            }
            non_finite = false;
            let fac11 = err.powf(expo);
            let fac = fac11 / self.facold.powf(M::BETA);
            let fac = (1.0 / M::FAC_MAX).max((1.0 / M::FAC_MIN).min(fac / SAFETY));
            let mut h_new = h / fac;
            if err <= 1.0 {
                self.facold = err.max(1.0e-4);
                self.stats.accepted += 1;
                self.last = Some(LastStep {
                    t: self.t,
                    y: self.y,
                    f: self.f,
                    h,
                });
                self.t = if last { self.t_end } else { self.t + h };
                self.y = y_new;
                self.f = f_new;
                if h_new.abs() > self.h_max {
                    h_new = self.dir * self.h_max;
                }
                if self.reject {
                    h_new = self.dir * h_new.abs().min(h.abs());
                }
                self.reject = false;
                self.h = h_new;
                self.finished = last;
                return Ok(true);
            }
            self.h = h / (1.0 / M::FAC_MIN).min(fac11 / SAFETY);
            self.reject = true;
            self.stats.rejected += 1;
        }
    }

    /// The continuous extension of the last accepted step (computed on first request; for
    /// DOP853 that costs three right-hand-side evaluations).
    pub fn dense(&mut self) -> Result<&M::Dense, IntegrateError> {
        let Some(last) = self.last else {
            return Err(IntegrateError::InvalidInput(
                "no step has been accepted yet".into(),
            ));
        };
        let d = match self.dense.take() {
            Some(d) => d,
            None => {
                let d = self
                    .method
                    .dense(
                        &mut self.rhs,
                        last.t,
                        &last.y,
                        &last.f,
                        last.h,
                        &self.y,
                        &self.f,
                    )
                    .map_err(|source| IntegrateError::Rhs { t: last.t, source })?;
                self.stats.evaluations = self.rhs.evaluations();
                d
            }
        };
        Ok(self.dense.insert(d))
    }

    /// Current time.
    pub fn t(&self) -> f64 {
        self.t
    }
    /// Current state.
    pub fn y(&self) -> &SVector<f64, N> {
        &self.y
    }
    /// Derivative at the current state.
    pub fn f(&self) -> &SVector<f64, N> {
        &self.f
    }
    /// Start time of the last accepted step (the current time before any step).
    pub fn t_prev(&self) -> f64 {
        self.last.map_or(self.t, |l| l.t)
    }
    /// The end time.
    pub fn t_end(&self) -> f64 {
        self.t_end
    }
    /// True once `t_end` has been reached.
    pub fn finished(&self) -> bool {
        self.finished
    }
    /// Step statistics so far.
    pub fn stats(&self) -> Stats {
        self.stats
    }
}
