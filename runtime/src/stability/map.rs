//! Attitude stability of one rigid body at rest at a collinear point with its principal axes
//! along a, over the plane of inertia ratios (in the style of DeBra and Delp's circular-orbit
//! diagram).
//!
//! The axes' roles: b1 along a1 (the Earth-Moon line, the "radial" axis), b2 along a2 (the
//! direction of the frame's motion), b3 along a3 (the orbit normal). The ratios are
//! k1 = (I3 - I2)/I1 (about the radial axis, "yaw") and k2 = (I3 - I1)/I2 (about a2, "roll");
//! the pitch motion (about a3) is stable iff I2 > I1, i.e. k2 > k1. Every physical body has
//! |k1| < 1 and |k2| < 1 (the triangle inequality), and (k1, k2) fixes the inertias up to scale.

use nalgebra::DMatrix;

use super::equilibrium::{Linearization, Spectrum};
use super::error::StabilityError;

/// Relative size of the pitch / roll-yaw cross terms of the attitude matrix above which the
/// split into the two subsystems is refused (they are zero to rounding for principal axes
/// along a).
const DECOUPLED: f64 = 1e-10;

/// Principal inertias (I1, I2, I3) with ratios `k1`, `k2` and I3 = `i3`:
/// I1 = i3 (1 - k2)/(1 - k1 k2), I2 = i3 (1 - k1)/(1 - k1 k2).
pub fn inertias_from_ratios(k1: f64, k2: f64, i3: f64) -> Result<[f64; 3], StabilityError> {
    if !(k1.abs() < 1.0 && k2.abs() < 1.0) {
        return Err(StabilityError::InertiaRatios { k1, k2 });
    }
    if !(i3.is_finite() && i3 > 0.0) {
        return Err(StabilityError::Argument(format!(
            "I3 must be positive and finite, not {i3} kg m^2"
        )));
    }
    let d = 1.0 - k1 * k2;
    Ok([i3 * (1.0 - k2) / d, i3 * (1.0 - k1) / d, i3])
}

/// The ratios (k1, k2) of principal inertias (I1, I2, I3).
pub fn ratios_from_inertias(i: [f64; 3]) -> (f64, f64) {
    ((i[2] - i[1]) / i[0], (i[2] - i[0]) / i[1])
}

/// The attitude stability of one linearized rigid body.
#[derive(Clone, Debug, PartialEq)]
pub struct AttitudeModes {
    /// The whole attitude block (theta, omega^{ab}).
    pub all: Spectrum,
    /// The pitch subsystem (theta3, omega3).
    pub pitch: Spectrum,
    /// The roll-yaw subsystem (theta1, theta2, omega1, omega2).
    pub roll_yaw: Spectrum,
}

impl AttitudeModes {
    /// Splits the attitude block of a rigid body's linearization into pitch and roll-yaw.
    pub fn of(lin: &Linearization) -> Result<Self, StabilityError> {
        let a = lin.attitude();
        if a.nrows() != 6 {
            return Err(StabilityError::Argument(format!(
                "the pitch / roll-yaw split is for one rigid body (6 attitude states), not {}",
                a.nrows()
            )));
        }
        let pitch = [2, 5];
        let roll_yaw = [0, 1, 3, 4];
        let cross = pitch
            .iter()
            .flat_map(|&i| roll_yaw.iter().map(move |&j| (i, j)))
            .map(|(i, j)| a[(i, j)].abs().max(a[(j, i)].abs()))
            .fold(0.0, f64::max);
        if cross > DECOUPLED * a.amax() {
            return Err(StabilityError::Argument(format!(
                "pitch and roll-yaw are coupled (cross term {cross:e} of {:e}): are the principal axes along a?",
                a.amax()
            )));
        }
        let units = lin.attitude_units();
        let block = |idx: &[usize]| {
            let m: DMatrix<f64> = a.select_rows(idx).select_columns(idx);
            let u: Vec<f64> = idx.iter().map(|&i| units[i]).collect();
            Spectrum::of_scaled(&m, &u)
        };
        Ok(AttitudeModes {
            pitch: block(&pitch)?,
            roll_yaw: block(&roll_yaw)?,
            all: Spectrum::of_scaled(&a, &units)?,
        })
    }
}

/// One cell of the map.
#[derive(Clone, Debug, PartialEq)]
pub struct MapCell {
    /// k1 = (I3 - I2)/I1.
    pub k1: f64,
    /// k2 = (I3 - I1)/I2.
    pub k2: f64,
    /// The linearized attitude's modes there.
    pub modes: AttitudeModes,
}

/// The map over an `n` x `n` grid of cell centres covering (-1, 1)^2, row by row in k1 (k2
/// fastest). `linearize` gives the linearization of a body with principal inertias
/// (I1, I2, I3) (kg m^2; I3 = `i3`).
pub fn stability_map(
    n: usize,
    i3: f64,
    mut linearize: impl FnMut([f64; 3]) -> Result<Linearization, StabilityError>,
) -> Result<Vec<MapCell>, StabilityError> {
    if n == 0 {
        return Err(StabilityError::Argument(
            "the map needs at least one cell".into(),
        ));
    }
    let centre = |i: usize| -1.0 + (i as f64 + 0.5) * 2.0 / n as f64;
    let mut cells = Vec::with_capacity(n * n);
    for a in 0..n {
        for b in 0..n {
            let (k1, k2) = (centre(a), centre(b));
            let lin = linearize(inertias_from_ratios(k1, k2, i3)?)?;
            cells.push(MapCell {
                k1,
                k2,
                modes: AttitudeModes::of(&lin)?,
            });
        }
    }
    Ok(cells)
}
