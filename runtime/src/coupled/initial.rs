//! A coupled run's initial state from physical quantities: the root's attitude and angular
//! velocity relative to `a`, delta, and either G*'s velocity relative to O or the root's
//! linear speeds.

use nalgebra::{SVector, Vector3};

use crate::attitude::dcm_from_euler_parameters;
use crate::model::{FloatingRoot, KaneModel};

/// How the translational motion starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Translation {
    /// d^a/dt delta, a-frame components (m/s): G* relative to O, seen in `a`. Zero means G*
    /// moves with O.
    RelativeVelocity(Vector3<f64>),
    /// The root's linear speeds directly: d^n/dt r^{B*/O}, root-frame components (m/s). Zero
    /// means B* moves with O, as the paper's state definition reads.
    LinearSpeeds(Vector3<f64>),
}

/// The root's part of an initial state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InitialConditions {
    /// Euler parameters (e1, e2, e3, e4) of the root frame relative to `a`.
    pub orientation: [f64; 4],
    /// omega^{a b}: the root's angular velocity relative to `a`, root-frame components (rad/s).
    pub angular_velocity: Vector3<f64>,
    /// delta = r^{G*/O}, a-frame components (m).
    pub delta: Vector3<f64>,
    /// G*'s or B*'s initial velocity.
    pub translation: Translation,
}

impl Default for InitialConditions {
    /// Aligned with `a`, at rest in `a`, G* at O moving with it.
    fn default() -> Self {
        InitialConditions {
            orientation: [0.0, 0.0, 0.0, 1.0],
            angular_velocity: Vector3::zeros(),
            delta: Vector3::zeros(),
            translation: Translation::RelativeVelocity(Vector3::zeros()),
        }
    }
}

impl InitialConditions {
    /// q and u at t = 0: the root's slots from these conditions, every other slot (the joints)
    /// as given in `q` and `u`.
    pub fn state<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
        &self,
        model: &M,
        root: &FloatingRoot,
        mut q: SVector<f64, NQ>,
        mut u: SVector<f64, NU>,
    ) -> (SVector<f64, NQ>, SVector<f64, NU>)
    where
        M: KaneModel<NQ, NU, NB, NA>,
    {
        for k in 0..4 {
            q[root.orientation[k]] = self.orientation[k];
        }
        for k in 0..3 {
            u[root.angular[k]] = self.angular_velocity[k];
            q[root.position[k]] = self.delta[k];
        }
        let v = match self.translation {
            Translation::LinearSpeeds(v) => v,
            Translation::RelativeVelocity(target) => {
                // d^a/dt delta = C_ab u_linear + (terms without u_linear): solve for u_linear.
                for k in 0..3 {
                    u[root.linear[k]] = 0.0;
                }
                let qd = model.qdot(&q, &u);
                let free = Vector3::from_fn(|i, _| qd[root.position[i]]);
                dcm_from_euler_parameters(&self.orientation).transpose() * (target - free)
            }
        };
        for k in 0..3 {
            u[root.linear[k]] = v[k];
        }
        (q, u)
    }
}
