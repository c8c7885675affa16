//! What the checks compute over a model's bodies, and the spacecraft several of them fly.

use kane_models::ReactionWheels;
use kane_runtime::model::{BodyKinematics, MassProperties};
use kane_runtime::nalgebra::Vector3;

/// The mass-weighted mean of `f` over the bodies: with the positions, the center of mass.
pub fn mass_mean(
    kinematics: &[BodyKinematics],
    mass: &[MassProperties],
    f: impl Fn(&BodyKinematics) -> Vector3<f64>,
) -> Vector3<f64> {
    let total: f64 = mass.iter().map(|m| m.mass).sum();
    kinematics
        .iter()
        .zip(mass)
        .map(|(k, m)| f(k) * m.mass)
        .sum::<Vector3<f64>>()
        / total
}

/// The reaction-wheel spacecraft of `scenarios/wheels_slew_az5000.json`, its frame inertial
/// (omega = 0).
pub fn wheel_spacecraft() -> ReactionWheels {
    ReactionWheels {
        omega: 0.0,
        m_b: 200.0,
        ib1: 40.0,
        ib2: 55.0,
        ib3: 70.0,
        m_w: 3.0,
        j_axial: 0.05,
        j_transverse: 0.03,
        d: 0.4,
    }
}
