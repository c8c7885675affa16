//! Attitude control of a solar sail's orbit by turn-and-hold (paper Section VI.III, eqs. 32-39,
//! after Wawrzyniak): the sail's normal is held fixed in the sunlight frame `l` over each
//! segment, and multiple shooting finds the normals that bring a drifted sail back into a box
//! around its reference state at a final time.
//!
//! - [`turn_and_hold`]: the model (CR3BP of docs/MODEL.md §5 with an ideal two-sided sail,
//!   paper eqs. 34-36 with the sign fix of docs/MODEL.md §7) and its variational equations
//!   (state-transition matrix and sensitivity to the normal);
//! - [`shooting`]: the multiple-shooting problem (eqs. 37-39), minimum-norm Newton, and the
//!   independent re-flight of the designed normals, over any [`segments::SegmentModel`];
//! - [`pd`]: PD attitude control of the floating root, as a torque or by reaction wheels (user
//!   load sources of [`crate::loads::user`]);
//! - [`coupled`]: the turn of the coupled model's spacecraft at a patch time (paper VI.IV),
//!   and the coupled model as a segment model, so the same shooting designs corrections in it.
//!
//! Nondimensional (L*, t*) in the rotating frame `a`, normals in `l` components, unless a name
//! ends in `_km` or `_m_s`. With [`TurnAndHold`] as the segment model this is the decoupled
//! design (the spacecraft is a point with a sail normal it can turn instantaneously); with
//! [`CoupledSegments`] every segment is the coupled orbit-attitude model flown from the turn.

pub mod coupled;
pub mod flight;
pub mod pd;
pub mod segments;
pub mod shooting;
pub mod turn_and_hold;

pub use coupled::{CoupledSegments, FiniteDifferenceSteps, Hold};
pub use flight::{
    fly_station_keeping, fly_turn_and_hold, recoverable_offset, ControlledRun, CoupledOutcome,
    DesignModel, FlownSegment, Replan, StationKeepingPlan, TurnAndHoldPlan,
};
pub use segments::SegmentModel;
pub use shooting::{
    design_on_reference, BoxHalfWidths, ControlError, Design, Guess, Infeasibility, Problem,
    SolverOptions, MAX_PATCH_POINTS,
};
pub use turn_and_hold::{normal_in_sunlight_frame, sunlight_frame, Arc, TurnAndHold, Variational};

#[cfg(test)]
mod tests;
