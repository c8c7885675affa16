//! What the multiple shooting needs of a segment's dynamics: the state at the segment's end
//! from its start state and its held sail normal, and the sensitivities of that end state.

use super::shooting::ControlError;
use super::turn_and_hold::{Arc, TurnAndHold};
use crate::cr3bp::State;
use nalgebra::Vector3;

/// One turn-and-hold segment's dynamics. States are nondimensional (L*, t*) barycentric states
/// in the rotating frame `a` (for the coupled model, G*'s), times nondimensional from the
/// reference epoch, normals in `l` components.
pub trait SegmentModel {
    /// The state at `t1` from `s0` at `t0` with the normal `u_l` held; `tol` is the
    /// integration tolerance the shooting asks for (a model may use its own).
    fn propagate(
        &self,
        s0: &State,
        t0: f64,
        t1: f64,
        u_l: &Vector3<f64>,
        tol: f64,
    ) -> Result<State, ControlError>;

    /// The end state with d end / d s0 and d end / d u_l.
    fn propagate_variational(
        &self,
        s0: &State,
        t0: f64,
        t1: f64,
        u_l: &Vector3<f64>,
        tol: f64,
    ) -> Result<Arc, ControlError>;
}

impl SegmentModel for TurnAndHold {
    fn propagate(
        &self,
        s0: &State,
        t0: f64,
        t1: f64,
        u_l: &Vector3<f64>,
        tol: f64,
    ) -> Result<State, ControlError> {
        Ok(TurnAndHold::propagate(self, s0, t0, t1, u_l, tol)?)
    }

    fn propagate_variational(
        &self,
        s0: &State,
        t0: f64,
        t1: f64,
        u_l: &Vector3<f64>,
        tol: f64,
    ) -> Result<Arc, ControlError> {
        Ok(TurnAndHold::propagate_variational(
            self, s0, t0, t1, u_l, tol,
        )?)
    }
}

impl<T: SegmentModel + ?Sized> SegmentModel for &T {
    fn propagate(
        &self,
        s0: &State,
        t0: f64,
        t1: f64,
        u_l: &Vector3<f64>,
        tol: f64,
    ) -> Result<State, ControlError> {
        (**self).propagate(s0, t0, t1, u_l, tol)
    }

    fn propagate_variational(
        &self,
        s0: &State,
        t0: f64,
        t1: f64,
        u_l: &Vector3<f64>,
        tol: f64,
    ) -> Result<Arc, ControlError> {
        (**self).propagate_variational(s0, t0, t1, u_l, tol)
    }
}
