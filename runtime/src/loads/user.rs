//! Loads of the user's own next to gravity, gravity gradient and the sail: controllers,
//! thrusters, motors, anything that computes body forces and torques and joint actuator inputs
//! from the time, the state, the body kinematics and the reference.
//!
//! A [`LoadSource`] sees the model through size-erased slices, so one source (a PD attitude
//! controller, say) serves every model; it finds the bodies, speeds and actuator inputs it acts
//! on by name when it is built, from a [`ModelInfo`]. Its forces, torques and inputs are added
//! to the environment's at every right-hand-side evaluation of a coupled run
//! ([`crate::coupled::CoupledSystem::rhs`]). A motor between two bodies is best a joint's
//! `actuator` input (the generated equations apply it to the child and its reaction to the
//! parent); on a joint without one, it is a pair of opposite body torques.

use nalgebra::Vector3;

use crate::cr3bp::State;
use crate::model::{BodyKinematics, FloatingRoot, JointInfo, KaneModel, Loads, MassProperties};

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
    /// The joint actuator inputs, in [`crate::model::Loads::joint`] order.
    pub actuators: &'static [&'static str],
}

impl ModelInfo {
    /// The description of model `M`.
    pub fn of<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>() -> ModelInfo
    where
        M: KaneModel<NQ, NU, NB, NA>,
    {
        // Constants of the trait, promoted to 'static.
        struct Names<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(M);
        impl<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize> Names<M, NQ, NU, NB, NA>
        where
            M: KaneModel<NQ, NU, NB, NA>,
        {
            const BODIES: &'static [&'static str; NB] = &M::BODY_NAMES;
            const Q: &'static [&'static str; NQ] = &M::Q_NAMES;
            const U: &'static [&'static str; NU] = &M::U_NAMES;
            const ACTUATORS: &'static [&'static str; NA] = &M::ACTUATORS;
        }
        ModelInfo {
            name: M::NAME,
            body_names: Names::<M, NQ, NU, NB, NA>::BODIES,
            q_names: Names::<M, NQ, NU, NB, NA>::Q,
            u_names: Names::<M, NQ, NU, NB, NA>::U,
            joints: M::JOINTS,
            root: M::FLOATING_ROOT,
            actuators: Names::<M, NQ, NU, NB, NA>::ACTUATORS,
        }
    }

    /// Index of actuator input `name` in [`LoadsMut::joint`], or an error naming the model's
    /// inputs.
    pub fn actuator(&self, name: &str) -> Result<usize, String> {
        self.find("actuator input", "inputs", self.actuators, name)
    }

    /// Index of body `name`, or an error naming the model's bodies.
    pub fn body(&self, name: &str) -> Result<usize, String> {
        self.find("body", "bodies", self.body_names, name)
    }

    /// Index of `name` in `names`, or an error naming them (`what` and `plural` for the
    /// message).
    fn find(&self, what: &str, plural: &str, names: &[&str], name: &str) -> Result<usize, String> {
        names.iter().position(|n| *n == name).ok_or_else(|| {
            format!(
                "model `{}` has no {what} `{name}` ({plural}: {})",
                self.name,
                names.join(", ")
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

/// What a load source adds to at one evaluation: size-erased views of the model's
/// [`Loads`].
#[derive(Debug)]
pub struct LoadsMut<'a> {
    /// The force on every body, at its center of mass, body-frame components (N), load order.
    /// The applied force itself: the runtime's variational form (less m a^O) is the
    /// environment's business.
    pub force: &'a mut [Vector3<f64>],
    /// The torque on every body about its center of mass, body-frame components (N m).
    pub torque: &'a mut [Vector3<f64>],
    /// The joint actuator inputs in [`ModelInfo::actuators`] order: the torque (N m) a
    /// revolute joint's motor applies to the child about the joint axis (its reaction acts on
    /// the parent), the force (N) a prismatic joint's applies along its axis.
    pub joint: &'a mut [f64],
}

impl<'a> LoadsMut<'a> {
    /// The view of a model's `loads`.
    pub fn of<const NB: usize, const NA: usize>(loads: &'a mut Loads<NB, NA>) -> Self {
        LoadsMut {
            force: &mut loads.force,
            torque: &mut loads.torque,
            joint: &mut loads.joint,
        }
    }
}

/// A source of body loads and joint actuator inputs of the user's own.
pub trait LoadSource: Send + Sync {
    /// A short name, for messages and output columns.
    fn name(&self) -> &str;

    /// Adds this source's forces, torques and actuator inputs at the state of `ctx` to `loads`.
    fn add(&self, ctx: &LoadContext, loads: &mut LoadsMut);

    /// Quantities to write as extra columns of the trajectory table (name with its unit, value)
    /// at a state; none by default.
    fn outputs(&self, _ctx: &LoadContext) -> Vec<(String, f64)> {
        Vec::new()
    }
}
