//! The ideal two-sided solar sail on the spacecraft's bodies (docs/MODEL.md §4).
//!
//! The sunlight direction and the reference orbit's own sail are those of the CR3BP side
//! ([`crate::cr3bp::sunlight_direction`], [`crate::cr3bp::Sail`]); this module turns them into
//! SI accelerations for the bodies.

use nalgebra::Vector3;

use crate::constants::accel_unit_m_s2;
use crate::cr3bp::{sunlight_direction, Sail};

/// Sail on the spacecraft: every body's first axis is a sail normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SailEnvironment {
    /// Characteristic acceleration, nondimensional (times L*/t*^2 for m/s^2).
    pub ac: f64,
    /// The reference orbit's own sail, if the reference is a solar-sail orbit; `None` flies a
    /// natural CR3BP reference.
    pub reference: Option<Sail>,
}

/// a_c (l1 . n)^2 sign(l1 . n) n in m/s^2 for a unit normal `n` (a-frame) at nondimensional
/// time `tau`: the two-sided ideal sail.
#[inline]
pub fn acceleration_m_s2(ac: f64, tau: f64, n: &Vector3<f64>) -> Vector3<f64> {
    two_sided(ac * accel_unit_m_s2(), &sunlight_direction(tau), n)
}

/// `scale` (l . n) |l . n| n for the sunlight direction `l` and the unit normal `n`.
#[inline]
fn two_sided(scale: f64, l: &Vector3<f64>, n: &Vector3<f64>) -> Vector3<f64> {
    let c = l.dot(n);
    scale * c * c.abs() * n
}

/// The reference sail's acceleration (m/s^2, a frame) at nondimensional time `tau`.
pub fn reference_acceleration_m_s2(sail: &Sail, tau: f64) -> Vector3<f64> {
    sail.unit_acceleration(tau) * (sail.ac * accel_unit_m_s2())
}

/// The sail at one instant, formed once for every body: the sunlight direction and the
/// reference's own sail acceleration.
#[derive(Clone, Copy, Debug)]
pub struct SailAt {
    /// a_c L*/t*^2 (m/s^2).
    scale: f64,
    /// l1, a frame.
    sunlight: Vector3<f64>,
    /// The reference sail's acceleration (m/s^2, a frame; zero about a natural reference).
    reference: Vector3<f64>,
}

impl SailAt {
    /// `sail` at nondimensional time `tau`.
    pub fn new(sail: &SailEnvironment, tau: f64) -> SailAt {
        SailAt {
            scale: sail.ac * accel_unit_m_s2(),
            sunlight: sunlight_direction(tau),
            reference: sail
                .reference
                .map_or(Vector3::zeros(), |r| reference_acceleration_m_s2(&r, tau)),
        }
    }

    /// l1, a frame.
    pub fn sunlight(&self) -> &Vector3<f64> {
        &self.sunlight
    }

    /// a_c L*/t*^2 (m/s^2).
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// The sail's acceleration on a body of unit normal `n` (a frame) less the reference's own
    /// (m/s^2, a frame): [`acceleration_m_s2`] - [`reference_acceleration_m_s2`].
    #[inline]
    pub fn relative_acceleration(&self, n: &Vector3<f64>) -> Vector3<f64> {
        two_sided(self.scale, &self.sunlight, n) - self.reference
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn body_sail_along_the_reference_normal_feels_the_reference_acceleration() {
        // A body whose first axis is the reference normal cancels the reference sail exactly.
        let sail = Sail::reference(0.01);
        let tau = 0.7;
        let n = sail.normal(tau);
        let diff = acceleration_m_s2(0.01, tau, &n) - reference_acceleration_m_s2(&sail, tau);
        assert!(diff.norm() <= 1e-15 * reference_acceleration_m_s2(&sail, tau).norm());
        // theta_s = 0: l1 . u_s = cos(alpha_s) (paper eqs. 29-31).
        assert!((sunlight_direction(tau).dot(&n) - sail.alpha_s.cos()).abs() < 1e-15);
    }

    #[test]
    fn two_sided_sail_pushes_along_the_lit_side() {
        let l1 = sunlight_direction(0.0);
        let a = acceleration_m_s2(0.02, 0.0, &-l1);
        // Normal facing away from the Sun: the force still pushes away from the Sun (along l1).
        assert!(a.dot(&l1) > 0.0);
        assert!((a.norm() - 0.02 * accel_unit_m_s2()).abs() < 1e-18);
    }
}
