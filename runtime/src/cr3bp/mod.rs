//! The circular restricted three-body problem (docs/MODEL.md §5): dynamics, libration points,
//! periodic reference orbits and their families, and reference trajectories.
//!
//! Units are nondimensional (L*, t*; see [`crate::constants`]) and the frame is the rotating
//! frame `a` unless a name says otherwise (`_km`, `_days`).

pub mod dynamics;
pub mod forcing;
pub mod libration;
pub mod linear;
pub mod variational;

pub use dynamics::{Cr3bp, State};
pub use forcing::{sunlight_direction, sunlight_frame_rate_rad_s, Forcing, Sail};
pub use libration::{LibrationPoint, UnknownPoint};
pub use linear::LinearModes;
pub use variational::{Dynamics, Stm, StmAc};
pub mod continuation;
pub mod correct;
pub mod error;
pub mod families;
pub mod orbit;
pub mod shooting;

pub use error::OrbitError;
pub use families::{
    halo_curve, halo_member, halo_orbit, lyapunov_curve, lyapunov_orbit, member_of_size,
    sail_curve, sail_orbit, Branch, UnknownBranch,
};
pub use orbit::PeriodicOrbit;
pub use shooting::OrbitKind;
pub mod reference;
pub use reference::{OutsideSpan, ReferenceSample, ReferenceTrajectory};
