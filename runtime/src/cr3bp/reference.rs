//! Reference trajectories: the reference state and acceleration at any time, interpolated from
//! the DOP853 dense output of one propagation (extended periodically for periodic orbits), so a
//! coupled simulation samples the reference instead of re-integrating it.
//!
//! Everything is nondimensional (L*, t*) in the rotating frame `a`; time t = 0 is the
//! reference epoch (for sail orbits also the sunlight phase of docs/MODEL.md §5).

use super::dynamics::State;
use super::error::OrbitError;
use super::orbit::PeriodicOrbit;
use super::shooting::SHOOTING_TOL;
use super::variational::Dynamics;
use crate::integrate::{DenseOutput, Dop853, Dop853Dense, Options, Plain, Stepper};
use nalgebra::Vector3;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The reference at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceSample {
    /// State (x, y, z, x', y', z') relative to the rotating frame.
    pub state: State,
    /// Acceleration relative to the rotating frame (x'', y'', z'').
    pub rotating_acceleration: Vector3<f64>,
    /// Inertial acceleration a^O in a components: gravity of Earth and Moon plus the applied
    /// (sail) acceleration.
    pub inertial_acceleration: Vector3<f64>,
}

/// A time outside a non-periodic reference's span.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("time {t} is outside the reference span [{start}, {end}]")]
pub struct OutsideSpan {
    /// Requested time.
    pub t: f64,
    /// Start of the span.
    pub start: f64,
    /// End of the span.
    pub end: f64,
}

/// A reference trajectory built from dense output.
#[derive(Debug, Clone)]
pub struct ReferenceTrajectory {
    dynamics: Dynamics,
    segments: Vec<Dop853Dense<6>>,
    start: f64,
    end: f64,
    periodic: bool,
    hint: SegmentHint,
}

/// The segment the last lookup found. A coupled run evaluates the reference thousands of times
/// within one stored step before moving to the next, so checking this segment and the next
/// replaces the binary search. Relaxed atomics keep the trajectory `Sync`; a stale hint (another
/// thread's lookup) only costs the search.
#[derive(Debug, Default)]
struct SegmentHint(AtomicUsize);

impl Clone for SegmentHint {
    fn clone(&self) -> Self {
        SegmentHint(AtomicUsize::new(self.0.load(Ordering::Relaxed)))
    }
}

impl ReferenceTrajectory {
    /// Propagate `s0` from `t0` to `t1` (t1 > t0) under `dynamics` and keep every step's dense
    /// output. Not periodic: sampling outside [t0, t1] is an error.
    pub fn propagate(dynamics: Dynamics, s0: State, t0: f64, t1: f64) -> Result<Self, OrbitError> {
        let opts = Options::new(SHOOTING_TOL, SHOOTING_TOL);
        let rhs = Plain::new(|t, s: &State| dynamics.rhs(t, s));
        let mut stepper = Stepper::new(Dop853::default(), rhs, t0, s0, t1, &opts)?;
        let mut segments = Vec::new();
        while stepper.step()? {
            segments.push(stepper.dense()?.clone());
        }
        Ok(Self {
            dynamics,
            segments,
            start: t0.min(t1),
            end: t0.max(t1),
            periodic: false,
            hint: SegmentHint::default(),
        })
    }

    /// One period of `orbit`, extended periodically to all times.
    pub fn periodic(orbit: &PeriodicOrbit) -> Result<Self, OrbitError> {
        let mut r = Self::propagate(orbit.dynamics, orbit.state0, 0.0, orbit.period)?;
        r.periodic = true;
        Ok(r)
    }

    /// The period, for periodic references.
    pub fn period(&self) -> Option<f64> {
        self.periodic.then_some(self.end - self.start)
    }

    /// The equations of motion of the reference.
    pub fn dynamics(&self) -> &Dynamics {
        &self.dynamics
    }

    /// Number of stored steps.
    pub fn segments(&self) -> usize {
        self.segments.len()
    }

    /// The interpolated state at time `t`.
    pub fn state(&self, t: f64) -> Result<State, OutsideSpan> {
        let tm = self.wrap(t)?;
        Ok(self.segments[self.segment(tm)].eval(tm))
    }

    /// The stored step that holds `tm` (inside the span): the first whose end is not before
    /// `tm`, or the last. The hinted segment and the one after it are tried before a search.
    fn segment(&self, tm: f64) -> usize {
        let last = self.segments.len() - 1;
        let holds = |i: usize| {
            (i == 0 || self.segments[i - 1].t_end() < tm)
                && (i == last || self.segments[i].t_end() >= tm)
        };
        let hint = self.hint.0.load(Ordering::Relaxed).min(last);
        if holds(hint) {
            return hint;
        }
        let i = if hint < last && holds(hint + 1) {
            hint + 1
        } else {
            self.segments.partition_point(|s| s.t_end() < tm).min(last)
        };
        self.hint.0.store(i, Ordering::Relaxed);
        i
    }

    /// State and accelerations at time `t` (the accelerations are the equations of motion
    /// evaluated at the interpolated state, at the true time `t` for the sail phase).
    pub fn sample(&self, t: f64) -> Result<ReferenceSample, OutsideSpan> {
        let state = self.state(t)?;
        let applied = self.dynamics.forcing.at(t);
        let r = state.fixed_rows::<3>(0).into_owned();
        Ok(ReferenceSample {
            state,
            rotating_acceleration: self.dynamics.model.acceleration(&state, &applied),
            inertial_acceleration: self.dynamics.model.gravity(&r) + applied,
        })
    }

    /// Map `t` into the stored span (periodically, or checking the bounds).
    fn wrap(&self, t: f64) -> Result<f64, OutsideSpan> {
        let span = self.end - self.start;
        if self.periodic && span > 0.0 && t.is_finite() {
            // Within the first period the remainder is the offset itself: no fmod.
            let offset = t - self.start;
            let offset = if (0.0..span).contains(&offset) {
                offset
            } else {
                offset.rem_euclid(span)
            };
            return Ok(self.start + offset);
        }
        if t >= self.start && t <= self.end && !self.segments.is_empty() {
            Ok(t)
        } else {
            Err(OutsideSpan {
                t,
                start: self.start,
                end: self.end,
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cr3bp::{halo_orbit, sail_orbit, Branch, Cr3bp, LibrationPoint};
    use crate::integrate::integrate;

    #[test]
    fn periodic_reference_interpolates_and_repeats() {
        let m = Cr3bp::default();
        let o = halo_orbit(&m, LibrationPoint::L1, Branch::Northern, 10_000.0).unwrap();
        let r = ReferenceTrajectory::periodic(&o).unwrap();
        let opts = Options::new(1e-13, 1e-13);
        for t in [0.3, 1.7, 2.5] {
            let direct = integrate(
                Dop853::default(),
                |t, s| o.dynamics.rhs(t, s),
                0.0,
                o.state0,
                t,
                &opts,
            )
            .unwrap()
            .y;
            let here = r.state(t).unwrap();
            assert!((here - direct).norm() < 1e-10, "t = {t}");
            let later = r.state(t + 3.0 * o.period).unwrap();
            assert!((later - here).norm() < 1e-12);
        }
        assert!((r.state(0.0).unwrap() - o.state0).norm() < 1e-14);
    }

    #[test]
    fn sail_reference_acceleration_is_consistent() {
        let m = Cr3bp::default();
        let o = sail_orbit(&m, LibrationPoint::L2, 0.02).unwrap();
        let r = ReferenceTrajectory::periodic(&o).unwrap();
        let t = 1.234;
        let s = r.sample(t).unwrap();
        // Rotating acceleration = inertial one + Coriolis and centrifugal terms.
        let w = Vector3::z();
        let pos = s.state.fixed_rows::<3>(0).into_owned();
        let vel = s.state.fixed_rows::<3>(3).into_owned();
        let expect = s.inertial_acceleration - 2.0 * w.cross(&vel) - w.cross(&w.cross(&pos));
        assert!((s.rotating_acceleration - expect).norm() < 1e-14);
        // Finite difference of the interpolated velocity.
        let h = 1e-5;
        let dv = (r.state(t + h).unwrap() - r.state(t - h).unwrap()) / (2.0 * h);
        assert!((dv.fixed_rows::<3>(3) - s.rotating_acceleration).norm() < 1e-8);
    }

    #[test]
    fn non_periodic_reference_rejects_times_outside_its_span() {
        let m = Cr3bp::default();
        let s0 = State::new(0.8, 0.0, 0.0, 0.0, 0.2, 0.0);
        let r = ReferenceTrajectory::propagate(Dynamics::natural(m), s0, 0.0, 1.0).unwrap();
        assert!(r.state(0.5).is_ok());
        assert!(r.state(1.5).is_err());
        assert!(r.period().is_none());
    }
}
