//! Periodic orbit-attitude solutions: attitude motions that repeat with a periodic reference
//! orbit, found by shooting in the coupled model, their Floquet multipliers, and their
//! continuation along a halo family.
//!
//! The reference is integrated alongside (the first six slots). The translation starts at the
//! reference (delta and the root's linear speeds as given, normally zero) and is not shot: for
//! one rigid body point-mass gravity acts at the center of mass, so G* stays at O exactly and
//! the attitude is a closed subsystem. The unknowns are the attitude slots (the root's Euler
//! parameters, the joint coordinates, omega^{ab} and the joint speeds); the conditions are that
//! they repeat after `periods` reference periods, the Euler parameters up to sign (eps and -eps
//! are one attitude). The Euler-parameter norm is handled with a local chart: Newton steps in
//! the small rotation theta about the body axes, eps <- eps (x) (theta/2, 1) renormalised, so
//! the unknowns and the conditions are both NA - 1 (NA attitude slots). The Jacobian is the
//! attitude block of the coupled state-transition matrix mapped to the chart, minus the
//! identity; its eigenvalues plus one at convergence are the Floquet multipliers (the trivial
//! one along |eps| is excluded by the chart: |eps| is conserved exactly, so (eps, 0) is a left
//! eigenvector of the attitude monodromy with eigenvalue 1).

use nalgebra::{Complex, DMatrix, DVector, SVector};

use super::chart::{check_unit, turned, Chart};
use super::error::StabilityError;
use super::stm::{eigenvalues_by_modulus, propagate};
use crate::constants::t_star_s;
use crate::coupled::{CoupledSystem, CoupledTolerances, ReferenceSource};
use crate::cr3bp::PeriodicOrbit;
use crate::model::{FloatingRoot, KaneModel};

/// How the shooting runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShootingOptions {
    /// Reference periods after which the attitude repeats (at least 1).
    pub periods: usize,
    /// Integration tolerances of the state and its state-transition matrix.
    pub tolerances: CoupledTolerances,
    /// Newton iterations before giving up.
    pub max_iterations: usize,
    /// Convergence bound on the residual: attitude error in rad, speeds in rad per t* (units of
    /// the frame rate Omega), joint displacements in m.
    pub tolerance: f64,
}

impl Default for ShootingOptions {
    /// One period, rtol 1e-12 (1e-14 reference, 1e-13 attitude), 12 iterations, residual 1e-9:
    /// the propagation's own error over a period is ~1e-11 in these units.
    fn default() -> Self {
        ShootingOptions {
            periods: 1,
            tolerances: CoupledTolerances {
                rtol: 1e-12,
                reference: 1e-14,
                attitude: 1e-13,
                translation: 1e-6,
            },
            max_iterations: 12,
            tolerance: 1e-9,
        }
    }
}

/// A converged periodic attitude motion.
#[derive(Clone, Debug, PartialEq)]
pub struct PeriodicAttitude<const NQ: usize, const NU: usize> {
    /// q at t = 0 (SI).
    pub q: SVector<f64, NQ>,
    /// u at t = 0 (SI).
    pub u: SVector<f64, NU>,
    /// The repeat time (s): `periods` reference periods.
    pub period_s: f64,
    /// Newton iterations taken.
    pub iterations: usize,
    /// Scaled residual at the solution (see [`ShootingOptions::tolerance`]).
    pub residual: f64,
    /// The attitude monodromy in the chart (NA - 1 square): theta (rad) and the other attitude
    /// slots (SI).
    pub monodromy: DMatrix<f64>,
    /// Its eigenvalues, the Floquet multipliers, by decreasing modulus.
    pub multipliers: Vec<Complex<f64>>,
    /// Accepted integration steps of the last propagation.
    pub steps: usize,
}

/// A multiplier counts as off the unit circle when | |lambda| - 1 | exceeds this: the computed
/// moduli of multipliers on the circle are within ~1e-11 of 1 at the default tolerances.
pub const UNIT_CIRCLE_TOLERANCE: f64 = 1e-6;

impl<const NQ: usize, const NU: usize> PeriodicAttitude<NQ, NU> {
    /// Number of multipliers outside the unit circle (|lambda| > 1): the unstable directions.
    pub fn unstable_multipliers(&self) -> usize {
        self.multipliers
            .iter()
            .filter(|m| m.norm() > 1.0 + UNIT_CIRCLE_TOLERANCE)
            .count()
    }

    /// nu = (|lambda_max| + 1/|lambda_max|)/2: 1 when every multiplier is on the unit circle
    /// (linearly stable: the motion near the solution stays bounded), above 1 when not.
    pub fn stability_index(&self) -> f64 {
        let m = self.multipliers.first().map_or(1.0, |e| e.norm());
        0.5 * (m + 1.0 / m)
    }
}

/// The attitude slots of x = (q, u): the root's Euler parameters first (e1..e4), then every
/// other slot that is not the root's translation, in order.
fn attitude_slots(root: &FloatingRoot, nq: usize, nu: usize) -> Vec<usize> {
    let mut out: Vec<usize> = root.orientation.to_vec();
    for i in 0..nq + nu {
        let skip = (i < nq && (root.orientation.contains(&i) || root.position.contains(&i)))
            || (i >= nq && root.linear.contains(&(i - nq)));
        if !skip {
            out.push(i);
        }
    }
    out
}

/// Scale of each chart slot in the residual: 1 for theta and coordinates, t* for speeds (so
/// rad/s become rad per t*).
fn chart_scales(slots: &[usize], nq: usize) -> Vec<f64> {
    let ts = t_star_s();
    let mut s = vec![1.0; 3];
    s.extend(slots[4..].iter().map(|&i| if i >= nq { ts } else { 1.0 }));
    s
}

/// Finds by Newton's method an attitude motion that repeats after `opts.periods` periods of
/// `orbit`, from the guess (q, u) at t = 0 (the orbit's `state0`). The system's reference must
/// be `orbit`'s dynamics integrated alongside; NX = 6 + NQ + NU and NP = NX (NX + 1).
pub fn periodic_attitude<
    M: KaneModel<NQ, NU, NB>,
    const NQ: usize,
    const NU: usize,
    const NB: usize,
    const NX: usize,
    const NP: usize,
>(
    system: &CoupledSystem<M, NQ, NU, NB>,
    orbit: &PeriodicOrbit,
    guess: (&SVector<f64, NQ>, &SVector<f64, NU>),
    opts: &ShootingOptions,
) -> Result<PeriodicAttitude<NQ, NU>, StabilityError> {
    match &system.reference {
        ReferenceSource::Integrated(d) if *d == orbit.dynamics => {}
        _ => {
            return Err(StabilityError::Argument(
                "the periodic attitude needs the orbit's own dynamics integrated alongside (ReferenceSource::Integrated(orbit.dynamics))".into(),
            ))
        }
    }
    if opts.periods == 0 {
        return Err(StabilityError::Argument(
            "the attitude must repeat after at least one period".into(),
        ));
    }
    let root = system.root;
    let (mut q, mut u) = (*guess.0, *guess.1);
    check_unit(&root.orientation.map(|i| q[i]))?;
    let period_s = orbit.period * t_star_s() * opts.periods as f64;
    let slots = attitude_slots(&root, NQ, NU);
    let na = slots.len();
    let scales = chart_scales(&slots, NQ);
    let r0 = NX - NQ - NU;
    let mut best = f64::INFINITY;
    for iteration in 0..=opts.max_iterations {
        let y0 = system.join::<NX>(&orbit.state0, &q, &u)?;
        let end = propagate::<M, NQ, NU, NB, NX, NP>(system, 0.0, &y0, period_s, &opts.tolerances)?;
        let x0: Vec<f64> = slots.iter().map(|&i| y0[r0 + i]).collect();
        let mut x1: Vec<f64> = slots.iter().map(|&i| end.y[r0 + i]).collect();
        let mut phi = DMatrix::from_fn(na, na, |i, j| end.stm[(r0 + slots[i], r0 + slots[j])]);
        // eps and -eps are one attitude: compare with the nearer sign.
        let dot: f64 = (0..4).map(|k| x0[k] * x1[k]).sum();
        if dot < 0.0 {
            for (k, x) in x1.iter_mut().enumerate().take(4) {
                *x = -*x;
                phi.row_mut(k).neg_mut();
            }
        }
        let eps0 = [x0[0], x0[1], x0[2], x0[3]];
        let Chart { t, s, .. } = Chart::new(&[[0, 1, 2, 3]], &[eps0], na);
        let dx = DVector::from_iterator(na, x1.iter().zip(&x0).map(|(a, b)| a - b));
        let residual = &s * dx;
        let scaled = residual
            .iter()
            .zip(&scales)
            .map(|(r, s)| (r * s).abs())
            .fold(0.0, f64::max);
        if !scaled.is_finite() {
            return Err(StabilityError::NoConvergence {
                iterations: iteration,
                residual: scaled,
            });
        }
        let monodromy = &s * &phi * &t;
        if scaled <= opts.tolerance {
            // The eigenvalues of the similar matrix in the scaled chart (entries of order one).
            let balanced = DMatrix::from_fn(na - 1, na - 1, |i, j| {
                monodromy[(i, j)] * scales[i] / scales[j]
            });
            return Ok(PeriodicAttitude {
                q,
                u,
                period_s,
                iterations: iteration,
                residual: scaled,
                multipliers: eigenvalues_by_modulus(balanced)?,
                monodromy,
                steps: end.steps,
            });
        }
        best = best.min(scaled);
        if iteration == opts.max_iterations {
            break;
        }
        let jac = &monodromy - DMatrix::identity(na - 1, na - 1);
        let dz = jac
            .lu()
            .solve(&(-residual))
            .ok_or(StabilityError::Singular)?;
        let eps = turned(&eps0, &dz.as_slice()[..3]);
        for k in 0..4 {
            q[root.orientation[k]] = eps[k];
        }
        for (j, &slot) in slots.iter().enumerate().skip(4) {
            if slot < NQ {
                q[slot] += dz[j - 1];
            } else {
                u[slot - NQ] += dz[j - 1];
            }
        }
    }
    Err(StabilityError::NoConvergence {
        iterations: opts.max_iterations,
        residual: best,
    })
}
