//! Loads of docs/MODEL.md §4 on the bodies of a model: Encke gravity, gravity-gradient torque and
//! the ideal two-sided sail, assembled into the body-frame [`Loads`] the generated code takes.

pub mod gravity;
pub mod gravity_gradient;
pub mod jacobian;
pub mod sail;
pub mod user;

use nalgebra::Vector3;

use crate::constants::{gm_earth_m3_s2, gm_moon_m3_s2, t_star_s, L_STAR_M, MU};
use crate::model::{BodyKinematics, Loads, MassProperties};
pub use sail::SailEnvironment;

/// Which loads act besides point-mass gravity (which always does).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Environment {
    /// Gravity-gradient torque from Earth and Moon.
    pub gravity_gradient: bool,
    /// The spacecraft's sail (every body's first axis a sail normal); `None` for no sail.
    pub sail: Option<SailEnvironment>,
}

impl Default for Environment {
    fn default() -> Self {
        Environment {
            gravity_gradient: true,
            sail: None,
        }
    }
}

/// Positions of Earth and Moon in the a-frame (m) with their GM (m^3/s^2).
pub fn primaries() -> [(Vector3<f64>, f64); 2] {
    [
        (Vector3::new(-MU * L_STAR_M, 0.0, 0.0), gm_earth_m3_s2()),
        (
            Vector3::new((1.0 - MU) * L_STAR_M, 0.0, 0.0),
            gm_moon_m3_s2(),
        ),
    ]
}

/// The loads on every body at time `t` (s) with the reference point at `reference`
/// (nondimensional CR3BP state; only the position is used).
///
/// Forces are `F_i - m_i a^O` (gravity difference in Encke form, plus the sail force less the
/// reference's own sail acceleration), torques are gravity-gradient torques; both in body-frame
/// components, as [`crate::KaneModel`] expects. The model's `NA` joint actuator inputs are zero.
pub fn body_loads<const NB: usize, const NA: usize>(
    t: f64,
    reference: &[f64; 6],
    kinematics: &[BodyKinematics; NB],
    mass: &[MassProperties; NB],
    environment: &Environment,
) -> Loads<NB, NA> {
    let r_o = Vector3::new(reference[0], reference[1], reference[2]) * L_STAR_M;
    let tau = t / t_star_s();
    let reference_sail = environment
        .sail
        .and_then(|s| s.reference)
        .map_or(Vector3::zeros(), |r| {
            sail::reference_acceleration_m_s2(&r, tau)
        });
    let from_primaries = primaries().map(|(r_p, gm)| gravity::FromPrimary::new(gm, r_o - r_p));
    let mut loads = Loads::zero();
    for i in 0..NB {
        let (k, mp) = (&kinematics[i], &mass[i]);
        let c_ia = k.dcm.transpose();
        let mut force_a = Vector3::zeros();
        let mut torque_b = Vector3::zeros();
        for p in &from_primaries {
            let offset = p.at(k.position);
            force_a += mp.mass * offset.gravity_difference;
            if environment.gravity_gradient {
                let r_b = c_ia * offset.r;
                torque_b +=
                    gravity_gradient::torque_with_factor(offset.gradient_factor, &r_b, &mp.inertia);
            }
        }
        if let Some(sail) = environment.sail {
            let normal = k.dcm.column(0).into_owned();
            force_a += mp.mass * (sail::acceleration_m_s2(sail.ac, tau, &normal) - reference_sail);
        }
        loads.force[i] = c_ia * force_a;
        loads.torque[i] = torque_b;
    }
    loads
}
