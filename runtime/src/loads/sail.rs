//! The ideal two-sided solar sail and the sunlight direction (MODEL.md §4-5, paper eqs. 27-31).

use nalgebra::Vector3;

use crate::constants::{accel_unit_m_s2, SUNLIGHT_RATE};

/// Sail on the spacecraft: every body's first axis is a sail normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SailEnvironment {
    /// Characteristic acceleration, nondimensional (times L*/t*^2 for m/s^2).
    pub ac: f64,
    /// The reference orbit's own sail, if the reference is a solar-sail orbit; `None` flies a
    /// natural CR3BP reference.
    pub reference: Option<SailReference>,
}

/// The reference sail: normal fixed in the sunlight frame by two angles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SailReference {
    /// Characteristic acceleration, nondimensional.
    pub ac: f64,
    /// Cone angle alpha_s (rad).
    pub alpha_s: f64,
    /// Clock angle theta_s (rad).
    pub theta_s: f64,
}

/// The sunlight direction l1 = cos(W_l t) a1 - sin(W_l t) a2 at nondimensional time `tau`.
pub fn sunlight_direction(tau: f64) -> Vector3<f64> {
    let (s, c) = (SUNLIGHT_RATE * tau).sin_cos();
    Vector3::new(c, -s, 0.0)
}

/// a_c (l1 . n)^2 sign(l1 . n) n in m/s^2 for a unit normal `n` (a-frame) at nondimensional
/// time `tau`: the two-sided ideal sail.
pub fn acceleration_m_s2(ac: f64, tau: f64, n: &Vector3<f64>) -> Vector3<f64> {
    let c = sunlight_direction(tau).dot(n);
    ac * accel_unit_m_s2() * c * c.abs() * n
}

impl SailReference {
    /// The reference normal u_s = cos(alpha_s) cos(theta_s) l1 + cos(alpha_s) sin(theta_s) l2
    /// - sin(alpha_s) l3, a-frame components.
    pub fn normal(&self, tau: f64) -> Vector3<f64> {
        let (s, c) = (SUNLIGHT_RATE * tau).sin_cos();
        let l1 = Vector3::new(c, -s, 0.0);
        let l2 = Vector3::new(s, c, 0.0);
        let l3 = Vector3::z();
        let ca = self.alpha_s.cos();
        ca * self.theta_s.cos() * l1 + ca * self.theta_s.sin() * l2 - self.alpha_s.sin() * l3
    }

    /// The reference's sail acceleration (m/s^2, a frame).
    pub fn acceleration_m_s2(&self, tau: f64) -> Vector3<f64> {
        acceleration_m_s2(self.ac, tau, &self.normal(tau))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_normal_matches_paper_eqs_29_to_31() {
        // theta_s = 0: u_s = cos(alpha) l1 - sin(alpha) l3, and l1 . u_s = cos(alpha).
        let r = SailReference {
            ac: 0.01,
            alpha_s: (-35.264f64).to_radians(),
            theta_s: 0.0,
        };
        let tau = 0.7;
        let n = r.normal(tau);
        let l1 = sunlight_direction(tau);
        assert!((n.norm() - 1.0).abs() < 1e-15);
        assert!((l1.dot(&n) - r.alpha_s.cos()).abs() < 1e-15);
        assert!((n.z + r.alpha_s.sin()).abs() < 1e-15);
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
