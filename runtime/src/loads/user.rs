//! Loads of the user's own next to gravity, gravity gradient and the sail: controllers,
//! thrusters, motors, anything that computes body forces and torques from the time, the state,
//! the body kinematics and the reference.
//!
//! A [`LoadSource`] sees the model through size-erased slices, so one source (a PD attitude
//! controller, say) serves every model; it finds the bodies and speeds it acts on by name when
//! it is built, from a [`ModelInfo`]. Its forces and torques are added to the environment's at
//! every right-hand-side evaluation of a coupled run ([`crate::coupled::CoupledSystem::rhs`]);
//! an internal torque (a motor between two bodies) is a pair of opposite torques on the two.

use nalgebra::Vector3;

use crate::cr3bp::State;
use crate::model::{BodyKinematics, FloatingRoot, JointInfo, KaneModel, MassProperties};

/// A model's names and structure, for a load source to find what it acts on.
#[derive(Clone, Copy, Debug)]
pub struct ModelInfo {
    /// The model's struct name.
    pub name: &'static str,
    /// Bodies, in load order.
    pub body_names: &'static [&'static str],
    /// Generalized coordinates, in state order.
    pub q_names: &'static [&'static str],
    /// Generalized speeds, in state order.
    pub u_names: &'static [&'static str],
    /// The joints as declared.
    pub joints: &'static [JointInfo],
    /// The floating root's slots, if the root floats.
    pub root: Option<FloatingRoot>,
}

impl ModelInfo {
    /// The description of model `M`.
    pub fn of<M, const NQ: usize, const NU: usize, const NB: usize>() -> ModelInfo
    where
        M: KaneModel<NQ, NU, NB>,
    {
        // Constants of the trait, promoted to 'static.
        struct Names<M, const NQ: usize, const NU: usize, const NB: usize>(M);
        impl<M: KaneModel<NQ, NU, NB>, const NQ: usize, const NU: usize, const NB: usize>
            Names<M, NQ, NU, NB>
        {
            const BODIES: &'static [&'static str; NB] = &M::BODY_NAMES;
            const Q: &'static [&'static str; NQ] = &M::Q_NAMES;
            const U: &'static [&'static str; NU] = &M::U_NAMES;
        }
        ModelInfo {
            name: M::NAME,
            body_names: Names::<M, NQ, NU, NB>::BODIES,
            q_names: Names::<M, NQ, NU, NB>::Q,
            u_names: Names::<M, NQ, NU, NB>::U,
            joints: M::JOINTS,
            root: M::FLOATING_ROOT,
        }
    }

    /// Index of body `name`, or an error naming the model's bodies.
    pub fn body(&self, name: &str) -> Result<usize, String> {
        self.body_names
            .iter()
            .position(|b| *b == name)
            .ok_or_else(|| {
                format!(
                    "model `{}` has no body `{name}` (bodies: {})",
                    self.name,
                    self.body_names.join(", ")
                )
            })
    }
}

/// What a load source sees at one evaluation.
#[derive(Clone, Copy, Debug)]
pub struct LoadContext<'a> {
    /// Time (s from the reference epoch).
    pub t: f64,
    /// The reference point's CR3BP state (nondimensional, `a` frame).
    pub reference: &'a State,
    /// Generalized coordinates (SI).
    pub q: &'a [f64],
    /// Generalized speeds (SI).
    pub u: &'a [f64],
    /// Every body's kinematics, in load order.
    pub kinematics: &'a [BodyKinematics],
    /// Every body's mass properties, in load order.
    pub mass: &'a [MassProperties],
}

/// A source of body loads of the user's own.
pub trait LoadSource: Send + Sync {
    /// A short name, for messages and output columns.
    fn name(&self) -> &str;

    /// Adds this source's force and torque on every body (at its center of mass, body-frame
    /// components; N and N m) to `force` and `torque` (one entry per body, load order). A force
    /// is the applied force itself: the runtime's variational form (less m a^O) is the
    /// environment's business.
    fn add(&self, ctx: &LoadContext, force: &mut [Vector3<f64>], torque: &mut [Vector3<f64>]);

    /// Quantities to write as extra columns of the trajectory table (name with its unit, value)
    /// at a state; none by default.
    fn outputs(&self, _ctx: &LoadContext) -> Vec<(String, f64)> {
        Vec::new()
    }
}
