//! Applied accelerations on the reference orbit: none, constant, or an ideal solar sail whose
//! normal is fixed in the sunlight frame (docs/MODEL.md §5, paper eqs. 27-31).

use crate::constants::SUNLIGHT_RATE;
use nalgebra::Vector3;

/// Sunlight direction l1 = cos(W_l t) a1 - sin(W_l t) a2 at nondimensional time `t`
/// (t = 0 at the reference orbit's epoch).
pub fn sunlight_direction(t: f64) -> Vector3<f64> {
    let (s, c) = (SUNLIGHT_RATE * t).sin_cos();
    Vector3::new(c, -s, 0.0)
}

/// omega^{a l}: the sunlight frame's angular velocity relative to the rotating frame `a`,
/// -W_l/t* about a3, `a` components (rad/s).
pub fn sunlight_frame_rate_rad_s() -> Vector3<f64> {
    Vector3::new(0.0, 0.0, -SUNLIGHT_RATE / crate::constants::t_star_s())
}

/// An ideal two-sided sail with its normal fixed in the sunlight frame `l`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sail {
    /// Characteristic acceleration a_c (nondimensional, units L*/t*^2).
    pub ac: f64,
    /// Cone angle alpha_s (rad): u_s = cos(alpha_s)(cos(theta_s) l1 + sin(theta_s) l2) - sin(alpha_s) l3.
    pub alpha_s: f64,
    /// Clock angle theta_s (rad).
    pub theta_s: f64,
}

/// The paper's reference-family cone angle alpha_s = -35.264 deg.
pub const REFERENCE_ALPHA_S_DEG: f64 = -35.264;

impl Sail {
    /// The paper's reference-family sail (alpha_s = -35.264 deg, theta_s = 0) with a_c = `ac`.
    pub fn reference(ac: f64) -> Self {
        Self {
            ac,
            alpha_s: REFERENCE_ALPHA_S_DEG.to_radians(),
            theta_s: 0.0,
        }
    }

    /// Sail normal u_s at time `t`, a components.
    pub fn normal(&self, t: f64) -> Vector3<f64> {
        let (sw, cw) = (SUNLIGHT_RATE * t).sin_cos();
        let l1 = Vector3::new(cw, -sw, 0.0);
        let l2 = Vector3::new(sw, cw, 0.0);
        let (sa, ca) = self.alpha_s.sin_cos();
        let (st, ct) = self.theta_s.sin_cos();
        l1 * (ca * ct) + l2 * (ca * st) - Vector3::z() * sa
    }

    /// Acceleration per unit a_c at time `t`: (l1 . u_s)^2 sign(l1 . u_s) u_s.
    pub fn unit_acceleration(&self, t: f64) -> Vector3<f64> {
        let n = self.normal(t);
        let c = sunlight_direction(t).dot(&n);
        n * (c * c.abs())
    }
}

/// What acts on the reference spacecraft besides Earth and Moon gravity.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Forcing {
    /// Natural CR3BP motion.
    #[default]
    None,
    /// A constant acceleration in a components (nondimensional).
    Constant(Vector3<f64>),
    /// An ideal solar sail.
    Sail(Sail),
}

impl Forcing {
    /// The applied acceleration at time `t` (nondimensional, a components).
    #[inline]
    pub fn at(&self, t: f64) -> Vector3<f64> {
        match self {
            Forcing::None => Vector3::zeros(),
            Forcing::Constant(a) => *a,
            Forcing::Sail(s) => s.unit_acceleration(t) * s.ac,
        }
    }

    /// Derivative of the applied acceleration with respect to the sail's a_c (zero otherwise).
    pub fn d_dac(&self, t: f64) -> Vector3<f64> {
        match self {
            Forcing::Sail(s) => s.unit_acceleration(t),
            _ => Vector3::zeros(),
        }
    }

    /// True if the acceleration depends on time (the orbit then has a fixed period).
    pub fn is_time_dependent(&self) -> bool {
        matches!(self, Forcing::Sail(_))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_sail_matches_paper_equations_29_to_31() {
        let ac = 0.05;
        let sail = Sail::reference(ac);
        let a = REFERENCE_ALPHA_S_DEG.to_radians();
        for t in [0.0, 0.7, 3.0] {
            let w = SUNLIGHT_RATE * t;
            let f = Forcing::Sail(sail).at(t);
            let expect = Vector3::new(
                ac * a.cos().powi(3) * w.cos(),
                -ac * a.cos().powi(3) * w.sin(),
                -ac * a.cos().powi(2) * a.sin(),
            );
            assert!((f - expect).norm() < 1e-15, "t = {t}");
        }
    }

    #[test]
    fn sail_is_two_sided() {
        let sail = Sail {
            ac: 1.0,
            alpha_s: 0.0,
            theta_s: std::f64::consts::PI,
        };
        // Normal along -l1: the force still pushes along +l1 (away from the Sun's side).
        let f = sail.unit_acceleration(0.0);
        assert!((f - Vector3::new(1.0, 0.0, 0.0)).norm() < 1e-15, "{f}");
    }
}
