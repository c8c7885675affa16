//! Turn-and-hold on the coupled orbit-attitude model (paper Section VI.IV, and the paper's open
//! problem of designing the corrections in the coupled model itself).
//!
//! **The turn.** At a patch time the spacecraft is slewed instantaneously so that its root's
//! first axis b1 (the sail normal of every body, docs/MODEL.md §4) points along the segment's
//! commanded normal U (`l` components), and it is then left to the coupled dynamics until the
//! next patch time. The turned attitude is defined by U alone: the root frame is the sunlight
//! frame `l` rotated by the smallest rotation that takes l1 onto U ([`hold_dcm`]; at t = 0 and
//! the reference normal this is the scenarios' initial attitude, Euler 3-2-1 (0, -35.264, 0)).
//! The angular velocity after the turn is that of `l` plus [`Hold::rates_relative_to_l`]
//! (the scenario's spin about b1): the attitude state a slew controller would hand over, the
//! same rule as the run's own start (`initial.angular_velocity` with `track_sunlight`). The
//! rates before the turn (gravity-gradient nutation, the spin's own small change) are not
//! carried over: carrying body-frame rates into a new orientation has no physical meaning, and
//! resetting them makes each segment a function of G*'s state and U only, which is what
//! multiple shooting needs. G*'s position and velocity are unchanged by the turn (the turn is
//! about G*: delta and d^a/dt delta are kept, the root's linear speeds re-solved), and the
//! joints keep their state.
//!
//! **Coupled segments.** [`CoupledSegments`] is a [`SegmentModel`]: the state is G*'s
//! barycentric state (nondimensional, `a` frame), a segment is the turn followed by the coupled
//! run, and the sensitivities are central finite differences of whole coupled propagations
//! (18 runs per segment, in parallel).

use std::sync::atomic::AtomicBool;
use std::sync::Arc as Shared;

use nalgebra::{Matrix3, Matrix6, Matrix6x3, SVector, Vector3};
use rayon::prelude::*;

use super::segments::SegmentModel;
use super::shooting::ControlError;
use super::turn_and_hold::{sunlight_frame, Arc};
use crate::attitude::euler_parameters_from_dcm;
use crate::constants::{t_star_s, L_STAR_M};
use crate::coupled::{
    run, CoupledError, CoupledSystem, InitialConditions, RunOptions, StopReason, Translation,
};
use crate::cr3bp::{sunlight_frame_rate_rad_s, ReferenceTrajectory, State};
use crate::integrate::Tolerances;
use crate::model::KaneModel;

/// The attitude state the spacecraft is given at each turn, besides its orientation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hold {
    /// omega^{l b}: the root's angular velocity relative to the sunlight frame `l` after a
    /// turn, root-frame components (rad/s), e.g. (0.1, 0, 0) for the paper's spin about b1.
    pub rates_relative_to_l: Vector3<f64>,
}

/// The smallest rotation taking e1 onto the unit vector `n`: C with C e1 = n (Rodrigues'
/// formula about e1 x n; a half turn about e3 for n = -e1).
fn rotation_from_e1(n: &Vector3<f64>) -> Matrix3<f64> {
    let c = n.x;
    if c <= -1.0 + 1e-12 {
        return Matrix3::from_diagonal(&Vector3::new(-1.0, -1.0, 1.0));
    }
    let k = Vector3::x().cross(n).cross_matrix();
    Matrix3::identity() + k + k * k / (1.0 + c)
}

/// The root's orientation after a turn at nondimensional time `tau` to the normal `u_l`
/// (`l` components, normalised here): C_ab, columns the root axes in `a` components, with
/// b1 = C_al U.
pub fn hold_dcm(tau: f64, u_l: &Vector3<f64>) -> Matrix3<f64> {
    sunlight_frame(tau) * rotation_from_e1(&u_l.normalize())
}

impl Hold {
    /// omega^{a b} after a turn to the orientation `c_ab`, root-frame components (rad/s): the
    /// sunlight frame's rate relative to `a` (-W_l about a3) plus the hold rates.
    pub fn angular_velocity(&self, c_ab: &Matrix3<f64>) -> Vector3<f64> {
        c_ab.transpose() * sunlight_frame_rate_rad_s() + self.rates_relative_to_l
    }
}

/// delta (m) and d^a/dt delta (m/s), a-frame components, of a coupled state's q and u.
fn delta_and_rate<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
    system: &CoupledSystem<M, NQ, NU, NB, NA>,
    q: &SVector<f64, NQ>,
    u: &SVector<f64, NU>,
) -> (Vector3<f64>, Vector3<f64>)
where
    M: KaneModel<NQ, NU, NB, NA>,
{
    let p = system.root.position;
    let qd = system.model().qdot(q, u);
    (
        Vector3::from_fn(|i, _| q[p[i]]),
        Vector3::from_fn(|i, _| qd[p[i]]),
    )
}

/// G*'s barycentric state (nondimensional, `a` frame) from the reference state and q, u:
/// O's state plus delta and d^a/dt delta.
pub fn gstar_state<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
    system: &CoupledSystem<M, NQ, NU, NB, NA>,
    reference: &State,
    q: &SVector<f64, NQ>,
    u: &SVector<f64, NU>,
) -> State
where
    M: KaneModel<NQ, NU, NB, NA>,
{
    let (d, rate) = delta_and_rate(system, q, u);
    let velocity_unit = L_STAR_M / t_star_s();
    let mut s = *reference;
    for i in 0..3 {
        s[i] += d[i] / L_STAR_M;
        s[3 + i] += rate[i] / velocity_unit;
    }
    s
}

/// q and u with the root turned to the normal `u_l` at `t_s` (s) with the hold rates, delta
/// and d^a/dt delta as given, every joint slot from `q`, `u`.
#[allow(clippy::too_many_arguments)]
fn turned_state<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
    system: &CoupledSystem<M, NQ, NU, NB, NA>,
    hold: &Hold,
    t_s: f64,
    delta: Vector3<f64>,
    rate: Vector3<f64>,
    q: SVector<f64, NQ>,
    u: SVector<f64, NU>,
    u_l: &Vector3<f64>,
) -> (SVector<f64, NQ>, SVector<f64, NU>)
where
    M: KaneModel<NQ, NU, NB, NA>,
{
    let c = hold_dcm(t_s / t_star_s(), u_l);
    InitialConditions {
        orientation: euler_parameters_from_dcm(&c),
        angular_velocity: hold.angular_velocity(&c),
        delta,
        translation: Translation::RelativeVelocity(rate),
    }
    .state(system.model(), &system.root, q, u)
}

/// The coupled state `y` (at `t_s`, s) after the turn to the normal `u_l`: G*'s position and
/// velocity and the joints unchanged, the root's attitude and rates those of the hold.
pub fn turn<
    M,
    const NQ: usize,
    const NU: usize,
    const NB: usize,
    const NA: usize,
    const NX: usize,
>(
    system: &CoupledSystem<M, NQ, NU, NB, NA>,
    hold: &Hold,
    t_s: f64,
    y: &SVector<f64, NX>,
    u_l: &Vector3<f64>,
) -> Result<SVector<f64, NX>, CoupledError>
where
    M: KaneModel<NQ, NU, NB, NA>,
{
    let (reference, q, u) = system.split(t_s, y)?;
    let (d, rate) = delta_and_rate(system, &q, &u);
    let (q2, u2) = turned_state(system, hold, t_s, d, rate, q, u, u_l);
    system.join(&reference, &q2, &u2)
}

/// Steps of the central differences of [`CoupledSegments`] (nondimensional).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FiniteDifferenceSteps {
    /// Step of each component of G*'s start state (L* and L*/t*).
    pub state: f64,
    /// Step of each component of the normal U.
    pub normal: f64,
}

impl Default for FiniteDifferenceSteps {
    /// 1e-6 for the state (384 m, 1.0 mm/s) and 1e-4 for U. The end state's integration error
    /// at rtol 1e-10 over a 1000 km offset is about 0.1 mm; the displacements these steps make
    /// over a segment of a few days are 100 m and more (U: a_c 1e-4 for 1e5 s, about 10 m),
    /// so the noise stays near 1e-5 relative while the truncation error is h^2 ~ 1e-8.
    fn default() -> Self {
        Self {
            state: 1e-6,
            normal: 1e-4,
        }
    }
}

/// The coupled model as the segment dynamics of the turn-and-hold shooting: from G*'s state at
/// a patch time, turn to U, run the coupled system to the next patch time, return G*'s state.
pub struct CoupledSegments<
    'a,
    M: KaneModel<NQ, NU, NB, NA>,
    const NQ: usize,
    const NU: usize,
    const NB: usize,
    const NA: usize,
    const NX: usize,
> {
    /// The coupled system (model, loads, reference source).
    pub system: &'a CoupledSystem<M, NQ, NU, NB, NA>,
    /// The reference orbit, for O's state at a segment's start.
    pub reference: &'a ReferenceTrajectory,
    /// The attitude rates given at each turn.
    pub hold: Hold,
    /// q and u whose joint slots every segment starts from (the root's slots are set by the
    /// turn).
    pub joints: (SVector<f64, NQ>, SVector<f64, NU>),
    /// Tolerances of the coupled runs.
    pub tolerances: Tolerances<NX>,
    /// Step budget of one coupled segment.
    pub max_steps: usize,
    /// Central-difference steps of the sensitivities.
    pub steps: FiniteDifferenceSteps,
    /// Checked by every coupled run: once set, a segment ends with
    /// [`ControlError::Interrupted`] (a signal handler sets it).
    pub interrupt: Option<Shared<AtomicBool>>,
}

impl<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize, const NX: usize>
    CoupledSegments<'_, M, NQ, NU, NB, NA, NX>
where
    M: KaneModel<NQ, NU, NB, NA> + Sync,
{
    /// The coupled state at `tau0` (nondimensional) for G* at `s0` turned to `u_l`.
    pub fn start_state(
        &self,
        s0: &State,
        tau0: f64,
        u_l: &Vector3<f64>,
    ) -> Result<SVector<f64, NX>, ControlError> {
        let reference = self.reference.state(tau0)?;
        let off = s0 - reference;
        let velocity_unit = L_STAR_M / t_star_s();
        let d = Vector3::new(off[0], off[1], off[2]) * L_STAR_M;
        let rate = Vector3::new(off[3], off[4], off[5]) * velocity_unit;
        let (q, u) = self.joints;
        let (q2, u2) = turned_state(
            self.system,
            &self.hold,
            tau0 * t_star_s(),
            d,
            rate,
            q,
            u,
            u_l,
        );
        Ok(self.system.join(&reference, &q2, &u2)?)
    }
}

impl<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize, const NX: usize>
    SegmentModel for CoupledSegments<'_, M, NQ, NU, NB, NA, NX>
where
    M: KaneModel<NQ, NU, NB, NA> + Sync,
{
    fn propagate(
        &self,
        s0: &State,
        t0: f64,
        t1: f64,
        u_l: &Vector3<f64>,
        _tol: f64,
    ) -> Result<State, ControlError> {
        let y0 = self.start_state(s0, t0, u_l)?;
        let ts = t_star_s();
        let opts = RunOptions {
            t0: t0 * ts,
            t_end: t1 * ts,
            tolerances: self.tolerances,
            output_times: Vec::new(),
            max_delta_m: None,
            rectify_above_m: None,
            max_steps: self.max_steps,
            interrupt: self.interrupt.clone(),
        };
        let result = run(self.system, y0, &opts, &mut |_| {})?;
        if matches!(result.stop, StopReason::Interrupted { .. }) {
            return Err(ControlError::Interrupted);
        }
        if result.stop != StopReason::Finished {
            return Err(ControlError::Segment(format!(
                "a coupled segment from t = {:.1} s ended early: {:?}",
                t0 * ts,
                result.stop
            )));
        }
        let last = result.last;
        Ok(gstar_state(self.system, &last.reference, &last.q, &last.u))
    }

    fn propagate_variational(
        &self,
        s0: &State,
        t0: f64,
        t1: f64,
        u_l: &Vector3<f64>,
        tol: f64,
    ) -> Result<Arc, ControlError> {
        let h = self.steps;
        // Nominal, then +h and -h along each of the 6 state and 3 normal components.
        let cases: Vec<Option<(usize, f64)>> = std::iter::once(None)
            .chain((0..9).flat_map(|j| [Some((j, 1.0)), Some((j, -1.0))]))
            .collect();
        let ends = cases
            .par_iter()
            .map(|case| {
                let (mut s, mut u) = (*s0, *u_l);
                if let Some((j, sign)) = *case {
                    if j < 6 {
                        s[j] += sign * h.state;
                    } else {
                        u[j - 6] += sign * h.normal;
                    }
                }
                self.propagate(&s, t0, t1, &u, tol)
            })
            .collect::<Result<Vec<State>, ControlError>>()?;
        let column = |j: usize| {
            let step = if j < 6 { h.state } else { h.normal };
            (ends[1 + 2 * j] - ends[2 + 2 * j]) / (2.0 * step)
        };
        Ok(Arc {
            state: ends[0],
            stm: Matrix6::from_columns(&std::array::from_fn::<_, 6, _>(column)),
            du: Matrix6x3::from_columns(&std::array::from_fn::<_, 3, _>(|j| column(6 + j))),
        })
    }
}
