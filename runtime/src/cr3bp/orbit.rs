//! A periodic orbit and what is measured on it: monodromy matrix, eigenvalues, stability index,
//! closure error, Jacobi-constant drift and extents.

use super::dynamics::State;
use super::error::OrbitError;
use super::libration::LibrationPoint;
use super::shooting::{OrbitKind, SymmetricProblem, SHOOTING_TOL};
use super::variational::{stm_initial, stm_of, Dynamics, Stm};
use crate::integrate::{integrate, Crossing, Direction, Dop853, Options, Plain, Stepper};
use nalgebra::{Complex, DVector, Matrix6};

/// What one propagation of a state over `[0, t_end]` shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sweep {
    /// State at t_end.
    pub end: State,
    /// Largest |C(t) - C(0)| at the step ends (meaningful for natural motion only).
    pub jacobi_drift: f64,
    /// Largest |x - x_ref|, |y|, |z| (extrema located on the dense output); x_ref = 0.
    pub max_abs: [f64; 3],
    /// Smallest and largest x.
    pub x_range: (f64, f64),
}

/// Propagate `s0` from t = 0 to `t_end` under `dynamics` at tight tolerance and record
/// [`Sweep`] quantities. Extrema of each coordinate are found as zeros of its velocity.
pub fn sweep(dynamics: &Dynamics, s0: &State, t_end: f64) -> Result<Sweep, OrbitError> {
    let opts = Options::new(SHOOTING_TOL, SHOOTING_TOL);
    let rhs = Plain::new(|t, s: &State| dynamics.rhs(t, s));
    let mut stepper = Stepper::new(Dop853::default(), rhs, 0.0, *s0, t_end, &opts)?;
    let c0 = dynamics.model.jacobi(s0);
    let mut out = Sweep {
        end: *s0,
        jacobi_drift: 0.0,
        max_abs: [s0[0].abs(), s0[1].abs(), s0[2].abs()],
        x_range: (s0[0], s0[0]),
    };
    let mut crossings =
        [3, 4, 5].map(|k| Crossing::new(move |_t, s: &State| s[k], Direction::Either));
    while stepper.step()? {
        let y = *stepper.y();
        out.jacobi_drift = out.jacobi_drift.max((dynamics.model.jacobi(&y) - c0).abs());
        let dense = stepper.dense()?;
        let mut note = |s: &State| {
            for k in 0..3 {
                out.max_abs[k] = out.max_abs[k].max(s[k].abs());
            }
            out.x_range = (out.x_range.0.min(s[0]), out.x_range.1.max(s[0]));
        };
        note(&y);
        for c in crossings.iter_mut() {
            if let Some(e) = c.check(dense) {
                note(&e.y);
            }
        }
    }
    out.end = *stepper.y();
    Ok(out)
}

/// A corrected periodic orbit (nondimensional, rotating frame) with its measured properties.
#[derive(Debug, Clone)]
pub struct PeriodicOrbit {
    /// Family.
    pub kind: OrbitKind,
    /// Libration point of the family.
    pub point: LibrationPoint,
    /// The equations of motion (including the sail, if any).
    pub dynamics: Dynamics,
    /// State at t = 0: on y = 0 with x' = z' = 0 (the crossing with the smaller x for
    /// autonomous orbits).
    pub state0: State,
    /// Period.
    pub period: f64,
    /// Sail characteristic acceleration (0 for natural orbits).
    pub ac: f64,
    /// Jacobi constant of `state0`.
    pub jacobi: f64,
    /// Monodromy matrix Phi(T, 0).
    pub monodromy: Matrix6<f64>,
    /// Its eigenvalues, sorted by decreasing modulus.
    pub eigenvalues: Vec<Complex<f64>>,
    /// nu = (|lambda_max| + 1/|lambda_max|) / 2.
    pub stability_index: f64,
    /// |s(T) - s(0)| over one period.
    pub closure_error: f64,
    /// Largest Jacobi-constant change along the period (natural orbits).
    pub jacobi_drift: f64,
    /// Largest |y| (A_y), nondimensional.
    pub max_abs_y: f64,
    /// Largest |z| (A_z), nondimensional.
    pub max_abs_z: f64,
    /// Smallest and largest x.
    pub x_range: (f64, f64),
}

impl PeriodicOrbit {
    /// Measure the orbit of the converged free variables `x` of `problem`.
    ///
    /// `end` is the state at half period; autonomous orbits are re-based to the perpendicular
    /// crossing with the smaller x.
    pub fn analyze(
        problem: &SymmetricProblem,
        x: &DVector<f64>,
        end: &State,
        point: LibrationPoint,
    ) -> Result<Self, OrbitError> {
        let dynamics = problem.dynamics(x);
        let tau = problem.half_period(x);
        let mut s0 = problem.initial_state(x);
        if problem.kind != OrbitKind::Sail && end[0] < s0[0] {
            s0 = State::new(end[0], 0.0, end[2], 0.0, end[4], 0.0);
        }
        let period = 2.0 * tau;
        let opts = Options::new(SHOOTING_TOL, SHOOTING_TOL);
        let stm_end = integrate(
            Dop853::default(),
            |t, y: &Stm| dynamics.stm_rhs(t, y),
            0.0,
            stm_initial::<42>(&s0),
            period,
            &opts,
        )?;
        let monodromy = stm_of(&stm_end.y);
        let mut eigenvalues: Vec<Complex<f64>> =
            monodromy.complex_eigenvalues().iter().copied().collect();
        eigenvalues.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
        let lmax = eigenvalues.first().map_or(1.0, |e| e.norm());
        let sw = sweep(&dynamics, &s0, period)?;
        Ok(Self {
            kind: problem.kind,
            point,
            dynamics,
            state0: s0,
            period,
            ac: problem.ac(x),
            jacobi: dynamics.model.jacobi(&s0),
            monodromy,
            eigenvalues,
            stability_index: 0.5 * (lmax + 1.0 / lmax),
            closure_error: (sw.end - s0).norm(),
            jacobi_drift: sw.jacobi_drift,
            max_abs_y: sw.max_abs[1],
            max_abs_z: sw.max_abs[2],
            x_range: sw.x_range,
        })
    }

    /// The mirror image through the plane z = 0 (southern from northern halos; exact, since the
    /// natural CR3BP is symmetric in z). The monodromy becomes S M S with S = diag(1,1,-1,1,1,-1).
    pub fn mirrored(&self) -> Self {
        let s = Matrix6::from_diagonal(&State::new(1.0, 1.0, -1.0, 1.0, 1.0, -1.0));
        let mut out = self.clone();
        out.state0[2] = -self.state0[2];
        out.state0[5] = -self.state0[5] + 0.0; // + 0.0: no negative zero
        out.monodromy = s * self.monodromy * s;
        out
    }

    /// Period in days.
    pub fn period_days(&self) -> f64 {
        self.period * crate::constants::t_star_s() / 86_400.0
    }
}
