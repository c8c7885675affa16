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

/// What the loads of every body share at one instant: the reference point seen from Earth and
/// Moon and the sail's sunlight terms, each formed once per evaluation rather than per body.
#[derive(Clone, Copy, Debug)]
pub struct LoadInstant {
    /// The reference point O seen from the Earth and from the Moon (SI).
    pub primaries: [gravity::FromPrimary; 2],
    /// The sail at this instant; `None` without a sail.
    pub sail: Option<sail::SailAt>,
}

impl LoadInstant {
    /// At time `t` (s) with the reference point at `reference` (nondimensional CR3BP state;
    /// only the position is used).
    #[inline]
    pub fn new(t: f64, reference: &[f64; 6], environment: &Environment) -> LoadInstant {
        let r_o = Vector3::new(reference[0], reference[1], reference[2]) * L_STAR_M;
        let [earth, moon] = primaries();
        let seen_from = |(r_p, gm): (Vector3<f64>, f64)| gravity::FromPrimary::new(gm, r_o - r_p);
        LoadInstant {
            primaries: [seen_from(earth), seen_from(moon)],
            sail: environment
                .sail
                .map(|s| sail::SailAt::new(&s, t / t_star_s())),
        }
    }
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
    let instant = LoadInstant::new(t, reference, environment);
    let mut loads = Loads::zero();
    // Two bodies at a time, their four (body, primary) offsets in one set of lanes; an odd last
    // body fills the other two lanes with itself.
    let [earth, moon] = &instant.primaries;
    for i in (0..NB).step_by(2) {
        let j = (i + 1).min(NB - 1);
        let (ri, rj) = (&kinematics[i].position, &kinematics[j].position);
        let [ie, im, je, jm] =
            gravity::FromPrimary::at_four([earth, moon, earth, moon], [ri, ri, rj, rj]);
        let (fi, ti) = body_load(&[ie, im], &kinematics[i], &mass[i], &instant, environment);
        (loads.force[i], loads.torque[i]) = (fi, ti);
        if j != i {
            let (fj, tj) = body_load(&[je, jm], &kinematics[j], &mass[j], &instant, environment);
            (loads.force[j], loads.torque[j]) = (fj, tj);
        }
    }
    loads
}

/// The force and torque on one body (body-frame components, N and N m) from its offsets from
/// Earth and Moon.
#[inline(always)]
fn body_load(
    offsets: &[gravity::Offset; 2],
    k: &BodyKinematics,
    mp: &MassProperties,
    instant: &LoadInstant,
    environment: &Environment,
) -> (Vector3<f64>, Vector3<f64>) {
    let c_ia = k.dcm.transpose();
    let mut force_a = Vector3::zeros();
    let mut torque_b = Vector3::zeros();
    for o in offsets {
        force_a += mp.mass * o.gravity_difference;
        if environment.gravity_gradient {
            let r_b = c_ia * o.r;
            torque_b += gravity_gradient::torque_with_factor(o.gradient_factor, &r_b, &mp.inertia);
        }
    }
    if let Some(sail) = &instant.sail {
        force_a += mp.mass * sail.relative_acceleration(&k.dcm.column(0).into_owned());
    }
    (c_ia * force_a, torque_b)
}
