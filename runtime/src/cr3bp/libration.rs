//! The five libration points. The collinear ones come from Newton's method on the quintic for
//! the distance gamma to the nearer primary (Szebehely, *Theory of Orbits*, 1967, §4.5).

use super::dynamics::Cr3bp;
use nalgebra::Vector3;
use std::fmt;
use std::str::FromStr;

/// A libration point of the CR3BP.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LibrationPoint {
    /// Between Earth and Moon.
    L1,
    /// Beyond the Moon.
    L2,
    /// Beyond the Earth.
    L3,
    /// Leading triangular point (y > 0).
    L4,
    /// Trailing triangular point (y < 0).
    L5,
}

/// A name that is not L1..L5.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("no libration point `{0}`: expected L1, L2, L3, L4 or L5")]
pub struct UnknownPoint(pub String);

impl FromStr for LibrationPoint {
    type Err = UnknownPoint;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_uppercase().as_str() {
            "L1" => Ok(Self::L1),
            "L2" => Ok(Self::L2),
            "L3" => Ok(Self::L3),
            "L4" => Ok(Self::L4),
            "L5" => Ok(Self::L5),
            _ => Err(UnknownPoint(s.to_string())),
        }
    }
}

impl fmt::Display for LibrationPoint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{self:?}")
    }
}

impl LibrationPoint {
    /// True for L1, L2, L3.
    pub fn is_collinear(self) -> bool {
        matches!(self, Self::L1 | Self::L2 | Self::L3)
    }

    /// Coefficients (highest power first) of the quintic in gamma, the distance from the nearer
    /// primary (the Moon for L1/L2, the Earth for L3).
    fn quintic(self, mu: f64) -> Option<[f64; 6]> {
        match self {
            Self::L1 => Some([1.0, -(3.0 - mu), 3.0 - 2.0 * mu, -mu, 2.0 * mu, -mu]),
            Self::L2 => Some([1.0, 3.0 - mu, 3.0 - 2.0 * mu, -mu, -2.0 * mu, -mu]),
            Self::L3 => Some([
                1.0,
                2.0 + mu,
                1.0 + 2.0 * mu,
                -(1.0 - mu),
                -2.0 * (1.0 - mu),
                -(1.0 - mu),
            ]),
            Self::L4 | Self::L5 => None,
        }
    }

    /// Distance gamma of a collinear point from its nearer primary (None for L4, L5).
    pub fn gamma(self, model: &Cr3bp) -> Option<f64> {
        let mu = model.mu;
        let p = self.quintic(mu)?;
        let mut g = match self {
            Self::L3 => 1.0 - 7.0 * mu / 12.0,
            _ => (mu / 3.0).cbrt(),
        };
        for _ in 0..50 {
            let (v, dv) = p
                .iter()
                .fold((0.0, 0.0), |(v, dv), c| (v * g + c, dv * g + v));
            let step = v / dv;
            g -= step;
            if step.abs() <= 4.0 * f64::EPSILON * g {
                break;
            }
        }
        Some(g)
    }

    /// The residual of the quintic at gamma (zero to rounding for a converged root).
    pub fn quintic_residual(self, model: &Cr3bp, gamma: f64) -> Option<f64> {
        let p = self.quintic(model.mu)?;
        Some(p.iter().fold(0.0, |v, c| v * gamma + c))
    }

    /// Position of the point in the rotating frame (nondimensional).
    pub fn position(self, model: &Cr3bp) -> Vector3<f64> {
        let mu = model.mu;
        let half_sqrt3 = 3f64.sqrt() / 2.0;
        match (self, self.gamma(model)) {
            (Self::L1, Some(g)) => Vector3::new(1.0 - mu - g, 0.0, 0.0),
            (Self::L2, Some(g)) => Vector3::new(1.0 - mu + g, 0.0, 0.0),
            (Self::L3, Some(g)) => Vector3::new(-mu - g, 0.0, 0.0),
            (Self::L4, _) => Vector3::new(0.5 - mu, half_sqrt3, 0.0),
            _ => Vector3::new(0.5 - mu, -half_sqrt3, 0.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cr3bp::dynamics::State;

    #[test]
    fn libration_points_are_equilibria() {
        let m = Cr3bp::default();
        for p in [
            LibrationPoint::L1,
            LibrationPoint::L2,
            LibrationPoint::L3,
            LibrationPoint::L4,
            LibrationPoint::L5,
        ] {
            let r = p.position(&m);
            let s = State::new(r[0], r[1], r[2], 0.0, 0.0, 0.0);
            let a = m.acceleration(&s, &Vector3::zeros());
            assert!(a.norm() < 1e-14, "{p}: acceleration {a}");
            if let Some(g) = p.gamma(&m) {
                let res = p.quintic_residual(&m, g).unwrap();
                assert!(res.abs() < 1e-15, "{p}: quintic residual {res:e}");
            }
        }
        // Earth-Moon values for this mu, to the 8 digits usually quoted.
        assert!((LibrationPoint::L1.position(&m)[0] - 0.83691513).abs() < 5e-9);
        assert!((LibrationPoint::L2.position(&m)[0] - 1.15568217).abs() < 5e-9);
    }

    #[test]
    fn names_parse_and_bad_names_are_errors() {
        assert_eq!("l2".parse::<LibrationPoint>(), Ok(LibrationPoint::L2));
        assert!("L6".parse::<LibrationPoint>().is_err());
    }
}
