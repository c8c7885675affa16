//! The coupled right-hand side: a generated model, its loads, and the reference it flies about.

use std::sync::Arc;

use nalgebra::{SMatrix, SVector, Vector3};

use crate::constants::{omega_rad_s, t_star_s};
use crate::cr3bp::{Dynamics, Forcing, ReferenceTrajectory, State};
use crate::loads::jacobian::{body_loads_with_jacobian, chain, BodyLoadJacobian};
use crate::loads::user::{LoadContext, LoadSource, LoadsMut};
use crate::loads::{body_loads, Environment, SailEnvironment};
use crate::model::{
    BodyKinematics, FloatingRoot, Jacobian, KaneModel, Loads, LoadsJacobian, MassProperties,
};

/// Largest accepted relative difference between the model's frame rate and Omega: a literal
/// rate written to 15 digits passes, a different frame does not.
const FRAME_RATE_TOLERANCE: f64 = 1e-12;

/// The frame check of the coupled simulation (and of every load in [`crate::loads`], which are
/// written in the rotating Earth-Moon frame): `model`'s frame, its rate parameters set, must
/// turn at Omega about its 3-axis, within 1e-12 of Omega.
pub fn check_frame<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
    model: &M,
) -> Result<(), CoupledError>
where
    M: KaneModel<NQ, NU, NB, NA>,
{
    let w = model.frame_angular_velocity();
    let omega = omega_rad_s();
    if (w - Vector3::new(0.0, 0.0, omega)).norm() > FRAME_RATE_TOLERANCE * omega {
        return Err(CoupledError::Frame {
            model: M::NAME,
            found: [w.x, w.y, w.z],
            omega,
        });
    }
    Ok(())
}

/// Where the reference state comes from.
#[derive(Clone)]
pub enum ReferenceSource {
    /// Integrated alongside the spacecraft in the first six slots of the state (the paper's way).
    Integrated(Dynamics),
    /// Interpolated from a stored (periodic) reference trajectory.
    Stored(ReferenceTrajectory),
}

impl ReferenceSource {
    /// The CR3BP equations of motion of the reference (nondimensional), with its forcing.
    pub fn dynamics(&self) -> &Dynamics {
        match self {
            ReferenceSource::Integrated(d) => d,
            ReferenceSource::Stored(r) => r.dynamics(),
        }
    }
}

/// Why a coupled system cannot be built or a coupled state cannot be evaluated.
#[derive(Debug, thiserror::Error)]
pub enum CoupledError {
    /// The model (named by its struct name) has a root fixed in `a`, not a floating one.
    #[error("model `{0}` has no floating root: the coupled simulation needs one")]
    FixedRoot(&'static str),
    /// The model's reference frame is not the rotating Earth-Moon frame turning at Omega about
    /// its 3-axis.
    #[error("model `{model}` must be declared in the rotating Earth-Moon frame, `reference = rotating(axis = 3, rate = <parameter>)` with the rate Omega = {omega:e} rad/s; its frame turns at {found:?} rad/s (a components)")]
    Frame {
        /// The model's struct name.
        model: &'static str,
        /// The model's frame angular velocity, a-frame components (rad/s).
        found: [f64; 3],
        /// The Earth-Moon rate Omega = 1/t* (rad/s).
        omega: f64,
    },
    /// The state's length fits neither layout: NQ + NU (stored reference) or 6 + NQ + NU
    /// (integrated reference).
    #[error("the state has {found} slots; expected {q}+{u} (stored reference) or 6+{q}+{u} (integrated)")]
    Layout {
        /// Number of components in the state.
        found: usize,
        /// Number of generalized coordinates NQ.
        q: usize,
        /// Number of generalized speeds NU.
        u: usize,
    },
    /// The integrator failed.
    #[error("integration failed at t = {t} s: {source}")]
    Integrate {
        /// Time of the failure (s from the reference epoch).
        t: f64,
        /// The integrator's error.
        #[source]
        source: crate::integrate::IntegrateError,
    },
    /// Rectification was asked for about a stored reference; it needs an integrated one.
    #[error("rectification needs an integrated reference (reference mode `integrated`)")]
    RectifyStored,
    /// A run option that cannot be used.
    #[error("{0}")]
    Option(String),
    /// The stored reference trajectory does not cover this time (s from the reference epoch).
    #[error("stored reference does not cover t = {0} s")]
    OutsideReference(f64),
}

/// One model in one environment about one reference; `NA` is the model's number of joint
/// actuator inputs (0 for most), set by the user loads ([`LoadSource`]).
pub struct CoupledSystem<
    M: KaneModel<NQ, NU, NB, NA>,
    const NQ: usize,
    const NU: usize,
    const NB: usize,
    const NA: usize = 0,
> {
    /// The generated model, in the rotating Earth-Moon frame `a` (fixed once the system is
    /// built: its parameter-only quantities are prepared from it).
    pub(crate) model: M,
    /// The model's parameter-only quantities ([`KaneModel::constants`]), computed once.
    constants: M::Constants,
    /// Mass and inertia of each body (kg, kg m^2 about the center of mass, body axes), taken
    /// from the model once.
    pub mass: [MassProperties; NB],
    /// Which loads act; its sail's reference is the reference orbit's own sail.
    pub environment: Environment,
    /// The reference orbit the reference point O flies.
    pub reference: ReferenceSource,
    /// Where the floating root's coordinates and speeds sit in q and u.
    pub root: FloatingRoot,
    /// Loads of the user's own (controllers, motors, thrusters), added to the environment's.
    pub user_loads: Vec<Arc<dyn LoadSource>>,
}

/// Central-difference step of the user loads' Jacobian, relative to max(|x|, 1) of each
/// coordinate and speed: the loads' truncation error h^2 ~ 1e-12 against rounding eps / h ~
/// 1e-10 of their size.
const USER_LOAD_STEP: f64 = 1e-6;

impl<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>
    CoupledSystem<M, NQ, NU, NB, NA>
where
    M: KaneModel<NQ, NU, NB, NA>,
{
    /// The environment's reference sail is taken from the reference's own forcing, so the two
    /// cannot disagree; a spacecraft without a sail about a sail reference feels minus the
    /// reference's sail acceleration.
    pub fn new(
        model: M,
        environment: Environment,
        reference: ReferenceSource,
    ) -> Result<Self, CoupledError> {
        let root = M::FLOATING_ROOT.ok_or(CoupledError::FixedRoot(M::NAME))?;
        check_frame(&model)?;
        let mut environment = environment;
        let reference_sail = match reference.dynamics().forcing {
            Forcing::Sail(s) => Some(s),
            _ => None,
        };
        environment.sail = match (environment.sail, reference_sail) {
            (Some(s), r) => Some(SailEnvironment { reference: r, ..s }),
            (None, Some(r)) => Some(SailEnvironment {
                ac: 0.0,
                reference: Some(r),
            }),
            (None, None) => None,
        };
        let mass = model.mass_properties();
        Ok(CoupledSystem {
            constants: model.constants(),
            model,
            mass,
            environment,
            reference,
            root,
            user_loads: Vec::new(),
        })
    }

    /// The generated model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The same system with `sources` acting besides the environment's loads.
    pub fn with_user_loads(mut self, sources: Vec<Arc<dyn LoadSource>>) -> Self {
        self.user_loads = sources;
        self
    }

    /// The environment's loads and the user's at a state, on the kinematics `k` of (q, u).
    fn loads_at(
        &self,
        t: f64,
        reference: &State,
        q: &SVector<f64, NQ>,
        u: &SVector<f64, NU>,
        k: &[BodyKinematics; NB],
    ) -> Loads<NB, NA> {
        let r: [f64; 6] = (*reference).into();
        let mut loads = body_loads(t, &r, k, &self.mass, &self.environment);
        self.add_user_loads(t, reference, q, u, k, &mut loads);
        loads
    }

    /// Adds the user's loads at a state to `loads`.
    fn add_user_loads(
        &self,
        t: f64,
        reference: &State,
        q: &SVector<f64, NQ>,
        u: &SVector<f64, NU>,
        k: &[BodyKinematics; NB],
        loads: &mut Loads<NB, NA>,
    ) {
        if self.user_loads.is_empty() {
            return;
        }
        let ctx = LoadContext {
            t,
            reference,
            q: q.as_slice(),
            u: u.as_slice(),
            kinematics: k,
            mass: &self.mass,
        };
        let mut view = LoadsMut::of(loads);
        for source in &self.user_loads {
            source.add(&ctx, &mut view);
        }
    }

    /// The user loads' Jacobian with respect to q and u by central differences (through the
    /// model's kinematics): body-frame components, and the joint actuator inputs.
    fn user_loads_jacobian(
        &self,
        t: f64,
        reference: &State,
        q: &SVector<f64, NQ>,
        u: &SVector<f64, NU>,
    ) -> LoadsJacobian<NQ, NU, NB, NA> {
        let mut jac = LoadsJacobian::<NQ, NU, NB, NA>::zero();
        let user = |q: &SVector<f64, NQ>, u: &SVector<f64, NU>| {
            let mut l = Loads::zero();
            self.add_user_loads(t, reference, q, u, &self.model.kinematics(q, u), &mut l);
            l
        };
        for j in 0..NQ + NU {
            let x = if j < NQ { q[j] } else { u[j - NQ] };
            let h = USER_LOAD_STEP * x.abs().max(1.0);
            let shifted = |sign: f64| {
                let (mut q2, mut u2) = (*q, *u);
                if j < NQ {
                    q2[j] += sign * h;
                } else {
                    u2[j - NQ] += sign * h;
                }
                user(&q2, &u2)
            };
            let (plus, minus) = (shifted(1.0), shifted(-1.0));
            let dj =
                SVector::<f64, NA>::from_fn(|a, _| (plus.joint[a] - minus.joint[a]) / (2.0 * h));
            if j < NQ {
                jac.joint_q.set_column(j, &dj);
            } else {
                jac.joint_u.set_column(j - NQ, &dj);
            }
            for b in 0..NB {
                let df = (plus.force[b] - minus.force[b]) / (2.0 * h);
                let dt = (plus.torque[b] - minus.torque[b]) / (2.0 * h);
                if j < NQ {
                    jac.force_q[b].set_column(j, &df);
                    jac.torque_q[b].set_column(j, &dt);
                } else {
                    jac.force_u[b].set_column(j - NQ, &df);
                    jac.torque_u[b].set_column(j - NQ, &dt);
                }
            }
        }
        jac
    }

    /// Number of reference slots in a state of `NX` components (6 or 0).
    pub fn reference_slots<const NX: usize>(&self) -> Result<usize, CoupledError> {
        let slots = NX.checked_sub(NQ + NU);
        match (slots, &self.reference) {
            (Some(6), ReferenceSource::Integrated(_)) | (Some(0), ReferenceSource::Stored(_)) => {
                Ok(slots.unwrap_or(0))
            }
            _ => Err(CoupledError::Layout {
                found: NX,
                q: NQ,
                u: NU,
            }),
        }
    }

    /// Splits a state into (reference, q, u) at time `t` (s).
    pub fn split<const NX: usize>(
        &self,
        t: f64,
        y: &SVector<f64, NX>,
    ) -> Result<(State, SVector<f64, NQ>, SVector<f64, NU>), CoupledError> {
        let r = self.reference_slots::<NX>()?;
        let reference = match &self.reference {
            ReferenceSource::Integrated(_) => y.fixed_rows::<6>(0).into_owned(),
            ReferenceSource::Stored(traj) => traj
                .state(t / t_star_s())
                .map_err(|_| CoupledError::OutsideReference(t))?,
        };
        Ok((
            reference,
            y.fixed_rows::<NQ>(r).into_owned(),
            y.fixed_rows::<NU>(r + NQ).into_owned(),
        ))
    }

    /// Joins (reference, q, u) into a state of `NX` components.
    pub fn join<const NX: usize>(
        &self,
        reference: &State,
        q: &SVector<f64, NQ>,
        u: &SVector<f64, NU>,
    ) -> Result<SVector<f64, NX>, CoupledError> {
        let r = self.reference_slots::<NX>()?;
        let mut y = SVector::<f64, NX>::zeros();
        if r == 6 {
            y.fixed_rows_mut::<6>(0).copy_from(reference);
        }
        y.fixed_rows_mut::<NQ>(r).copy_from(q);
        y.fixed_rows_mut::<NU>(r + NQ).copy_from(u);
        Ok(y)
    }

    /// The state derivative at `t` (s). The layout must have been checked with
    /// [`Self::reference_slots`].
    pub fn rhs<const NX: usize>(&self, t: f64, y: &SVector<f64, NX>) -> SVector<f64, NX> {
        let mut out = SVector::<f64, NX>::zeros();
        self.rhs_into(t, y, &mut out);
        out
    }

    /// [`Self::rhs`] written into `out` (an integrator's stage buffer).
    pub fn rhs_into<const NX: usize>(
        &self,
        t: f64,
        y: &SVector<f64, NX>,
        out: &mut SVector<f64, NX>,
    ) {
        let r = NX - NQ - NU;
        let reference = match &self.reference {
            ReferenceSource::Integrated(dynamics) => {
                let s = y.fixed_rows::<6>(0).into_owned();
                // d/dt (s) = f(tau, s) / t* = Omega f(tau, s), tau = t / t* (a product, not
                // six divisions, on every evaluation).
                out.fixed_rows_mut::<6>(0)
                    .copy_from(&(dynamics.rhs(t / t_star_s(), &s) * omega_rad_s()));
                s
            }
            ReferenceSource::Stored(traj) => match traj.state(t / t_star_s()) {
                Ok(s) => s,
                // A stored arc that ends early: a non-finite derivative makes the integrator
                // report the failure instead of flying on a wrong reference.
                Err(_) => {
                    out.fill(f64::NAN);
                    return;
                }
            },
        };
        let q = y.fixed_rows::<NQ>(r).into_owned();
        let u = y.fixed_rows::<NU>(r + NQ).into_owned();
        self.model.derivatives_into(
            &self.constants,
            &q,
            &u,
            |k| self.loads_at(t, &reference, &q, &u, k),
            &mut out.as_mut_slice()[r..],
        );
    }

    /// q', u' (SI) and their Jacobian at time `t` (s) with the reference point at `reference`
    /// (nondimensional CR3BP state), the environment's loads included: the [`Jacobian`]'s
    /// `udot_q` and `udot_u` are total derivatives with the reference state held fixed (the
    /// full d(q', u')/d(q, u) is `[[qdot_q, qdot_u], [udot_q, udot_u]]`), and the last value
    /// is du'/d(reference state) (SI per nondimensional unit; q' does not depend on it).
    /// Allocation-free; the values are those of [`Self::rhs`] (to rounding: the compiler may
    /// fuse multiply-adds differently in the two). The user loads' share of the Jacobian is
    /// taken by central differences (2 (NQ + NU) evaluations of those loads); their dependence
    /// on the reference state is not included.
    pub fn derivatives_with_jacobian(
        &self,
        t: f64,
        reference: &State,
        q: &SVector<f64, NQ>,
        u: &SVector<f64, NU>,
    ) -> (
        SVector<f64, NQ>,
        SVector<f64, NU>,
        Jacobian<NQ, NU, NB, NA>,
        SMatrix<f64, NU, 6>,
    ) {
        let state = *reference;
        let reference: [f64; 6] = (*reference).into();
        let mut per_body = [BodyLoadJacobian::zero(); NB];
        let (qd, ud, jac) = self.model.derivatives_with_jacobian(q, u, |k, kj| {
            let (mut loads, body) =
                body_loads_with_jacobian(t, &reference, k, &self.mass, &self.environment);
            per_body = body;
            let mut dl = chain(&body, kj);
            if !self.user_loads.is_empty() {
                self.add_user_loads(t, &state, q, u, k, &mut loads);
                let du = self.user_loads_jacobian(t, &state, q, u);
                for b in 0..NB {
                    dl.force_q[b] += du.force_q[b];
                    dl.force_u[b] += du.force_u[b];
                    dl.torque_q[b] += du.torque_q[b];
                    dl.torque_u[b] += du.torque_u[b];
                }
                dl.joint_q += du.joint_q;
                dl.joint_u += du.joint_u;
            }
            (loads, Some(dl))
        });
        let mut udot_reference = SMatrix::<f64, NU, 6>::zeros();
        for (b, body) in per_body.iter().enumerate() {
            udot_reference += jac.udot_force[b] * body.force_reference
                + jac.udot_torque[b] * body.torque_reference;
        }
        (qd, ud, jac, udot_reference)
    }
}
