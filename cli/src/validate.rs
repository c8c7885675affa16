//! The checks shared by `kane derivative` requests and scenario files: finite numbers, vector
//! lengths, unit Euler parameters, and a model's parameters (every key known and given, masses
//! positive, principal inertias a body can have). Nothing is clamped or renormalised.

use std::collections::BTreeMap;

use kane_runtime::constants::{EARTH_RADIUS_KM, L_STAR_M, MOON_RADIUS_KM};
use kane_runtime::coupled::check_frame;
use kane_runtime::display::rounded;
use kane_runtime::loads::primaries;
use kane_runtime::nalgebra::{DMatrix, SVector, Vector3};
use kane_runtime::{FrameRate, JointType, KaneModel, ReferenceFrame};

use crate::error::Error;

/// Largest accepted | |eps| - 1 | of Euler parameters given as input.
pub const EULER_NORM_TOLERANCE: f64 = 1e-6;

/// Slack on the inertia triangle inequality, relative to the larger side, so that a body at
/// the thin-plate or thin-rod limit (I1 = I2 + I3 exactly in theory) is not rejected for a
/// rounding of its inputs.
pub const TRIANGLE_SLACK: f64 = 1e-12;

/// A finite number, or an error naming the key.
pub fn finite(key: &str, x: f64) -> Result<f64, Error> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(Error::key(key, format!("{x} is not a finite number")))
    }
}

/// A positive finite number.
pub fn positive(key: &str, x: f64) -> Result<f64, Error> {
    if finite(key, x)? > 0.0 {
        Ok(x)
    } else {
        Err(Error::key(
            key,
            format!("must be positive, found {}", rounded(x)),
        ))
    }
}

/// A finite number that is not negative.
pub fn nonnegative(key: &str, x: f64) -> Result<f64, Error> {
    if finite(key, x)? >= 0.0 {
        Ok(x)
    } else {
        Err(Error::key(
            key,
            format!("must not be negative, found {}", rounded(x)),
        ))
    }
}

/// Checks that a state can be evaluated: every body's center of mass outside the Earth and
/// the Moon (point-mass gravity is singular at their centers), and the mass matrix A(q)
/// positive definite (it is singular when a body that can turn has no inertia about the axis).
/// `reference` is the reference point's position (nondimensional).
pub fn check_state<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
    model: &M,
    reference: [f64; 3],
    q: &SVector<f64, NQ>,
    u: &SVector<f64, NU>,
) -> Result<(), Error>
where
    M: KaneModel<NQ, NU, NB, NA>,
{
    let o = Vector3::from(reference) * L_STAR_M;
    let radii = [("the Earth", EARTH_RADIUS_KM), ("the Moon", MOON_RADIUS_KM)];
    for (body, k) in M::BODY_NAMES.iter().zip(model.kinematics(q, u)) {
        for ((r_p, _), (primary, radius_km)) in primaries().into_iter().zip(radii) {
            let d_km = (o + k.position - r_p).norm() / 1e3;
            if d_km < radius_km || d_km.is_nan() {
                return Err(Error::InsidePrimary {
                    body: body.to_string(),
                    primary: primary.into(),
                    distance_km: d_km,
                    radius_km,
                });
            }
        }
    }
    let a = model.mass_matrix(q);
    let a = DMatrix::from_fn(NU, NU, |r, c| a[(r, c)]);
    if a.iter().any(|x| !x.is_finite()) || a.clone().cholesky().is_none() {
        return Err(Error::NotFinite(format!(
            "the mass matrix A(q) is singular: check the model's masses and inertias (a body that can turn needs a positive inertia about every axis it turns about; model `{}` has parameters {})",
            M::NAME,
            parameter_keys::<M, NQ, NU, NB, NA>().join(", ")
        )));
    }
    Ok(())
}

/// Exactly `N` finite numbers.
pub fn vector<const N: usize>(key: &str, v: &[f64]) -> Result<[f64; N], Error> {
    let a: [f64; N] = v
        .try_into()
        .map_err(|_| Error::key(key, format!("must have {N} numbers, found {}", v.len())))?;
    for (i, x) in a.iter().enumerate() {
        finite(&format!("{key}[{i}]"), *x)?;
    }
    Ok(a)
}

/// Euler parameters whose norm is 1 within [`EULER_NORM_TOLERANCE`].
pub fn unit_euler_parameters(key: &str, e: [f64; 4]) -> Result<[f64; 4], Error> {
    let norm = e.iter().map(|x| x * x).sum::<f64>().sqrt();
    if (norm - 1.0).abs() > EULER_NORM_TOLERANCE {
        return Err(Error::key(
            key,
            format!("Euler parameters are not unit: |eps| = {} (| |eps| - 1 | must be at most {EULER_NORM_TOLERANCE:e})", rounded(norm)),
        ));
    }
    Ok(e)
}

/// The parameter keys an input must give: every parameter field but the frame's rate, which
/// is set to Omega.
pub fn parameter_keys<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
) -> Vec<&'static str>
where
    M: KaneModel<NQ, NU, NB, NA>,
{
    let rate = match M::REFERENCE {
        ReferenceFrame::Rotating {
            rate: FrameRate::Parameter(p),
            ..
        } => Some(p),
        _ => None,
    };
    M::PARAMETERS
        .iter()
        .copied()
        .filter(|p| Some(*p) != rate)
        .collect()
}

/// Every joint spring stores energy: along each revolute or prismatic coordinate the springs'
/// energy has the second difference k h^2 (exactly, for the model language's linear springs),
/// so a negative one is a negative stiffness, named with its coordinate. (A damper's sign does
/// not show in the energy and is not checked.)
fn springs_store_energy<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
    model: &M,
) -> Result<(), Error>
where
    M: KaneModel<NQ, NU, NB, NA>,
{
    /// The step of the second difference (rad or m): the energy is exactly quadratic, so a
    /// whole unit loses nothing to truncation and lifts k h^2 farthest above the rounding of the
    /// other springs' energies.
    const STEP: f64 = 1.0;
    // Springs act on revolute and prismatic coordinates alone, so the rest of q (the Euler
    // parameters among it) does not enter the energy.
    let q = SVector::<f64, NQ>::zeros();
    let energy = |c: usize, h: f64| {
        let mut p = q;
        p[c] += h;
        model.spring_energy(&p)
    };
    for j in M::JOINTS {
        let (unit, Some(c)) = (
            match j.kind {
                JointType::Revolute { .. } => "N m/rad",
                JointType::Prismatic { .. } => "N/m",
                _ => continue,
            },
            j.coordinate,
        ) else {
            continue;
        };
        let (up, at, down) = (energy(c, STEP), energy(c, 0.0), energy(c, -STEP));
        let stiffness = (up - 2.0 * at + down) / (STEP * STEP);
        // Rounding of the three energies, which a spring's rest angle may make large.
        let noise = 1e-12 * (up.abs() + 2.0 * at.abs() + down.abs()) / (STEP * STEP);
        // A NaN stiffness (an energy that overflowed) fails too.
        if stiffness.is_nan() || stiffness < -noise {
            return Err(Error::Spring {
                coordinate: M::Q_NAMES[c].to_string(),
                stiffness,
                unit,
            });
        }
    }
    Ok(())
}

/// Checks the model's frame is the rotating Earth-Moon one (its rate parameter set to `rate`,
/// rad/s), sets its parameters from `params` (exactly the keys of [`parameter_keys`]), and
/// checks every body's mass properties and every joint spring's sign.
pub fn configure<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
    model: &mut M,
    name: &str,
    params: &BTreeMap<String, f64>,
    rate: f64,
) -> Result<(), Error>
where
    M: KaneModel<NQ, NU, NB, NA>,
{
    // The frame first, before any parameter is looked at: a model declared in another frame
    // (inertial, say) would otherwise be asked for its struct's leftover rate field.
    if let ReferenceFrame::Rotating {
        rate: FrameRate::Parameter(p),
        ..
    } = M::REFERENCE
    {
        model.set_parameter(p, rate);
    }
    check_frame(model).map_err(Error::Coupled)?;
    let keys = parameter_keys::<M, NQ, NU, NB, NA>();
    let expected = keys.join(", ");
    if let Some(key) = params.keys().find(|k| !keys.contains(&k.as_str())) {
        if M::PARAMETERS.contains(&key.as_str()) {
            return Err(Error::RateParameter {
                model: name.into(),
                key: key.clone(),
            });
        }
        return Err(Error::UnknownParameter {
            model: name.into(),
            key: key.clone(),
            hint: crate::error::did_you_mean(key, keys.iter().copied()),
            expected,
        });
    }
    for key in &keys {
        let value = params.get(*key).ok_or_else(|| Error::MissingParameter {
            model: name.into(),
            key: key.to_string(),
            expected: expected.clone(),
        })?;
        model.set_parameter(key, finite(&format!("params.{key}"), *value)?);
    }
    for (body, mp) in M::BODY_NAMES.iter().zip(model.mass_properties()) {
        // A NaN mass fails too.
        if mp.mass.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return Err(Error::Mass {
                body: body.to_string(),
                value: mp.mass,
            });
        }
        let (i1, i2, i3) = (mp.inertia[(0, 0)], mp.inertia[(1, 1)], mp.inertia[(2, 2)]);
        let ok = |a: f64, b: f64, c: f64| a + b - c >= -TRIANGLE_SLACK * (a + b).abs().max(c.abs());
        if !(ok(i1, i2, i3) && ok(i2, i3, i1) && ok(i3, i1, i2)) {
            return Err(Error::Triangle {
                body: body.to_string(),
                i1,
                i2,
                i3,
            });
        }
    }
    springs_store_energy(model)
}

#[cfg(test)]
// The test model's rate field is unused on purpose (the macro warns of it as deprecated use).
#[allow(deprecated)]
mod tests {
    use std::collections::BTreeMap;

    use kane_runtime::constants::omega_rad_s;
    use kane_runtime::kane_model;

    use super::configure;

    /// A spacecraft declared in an inertial frame, its rate field left in the struct.
    #[kane_model(
        reference = inertial,
        root = floating(B, orientation = euler_parameters, angular = [u1, u2, u3], linear = [u4, u5, u6]),
        body(B, mass = m, inertia = diag(1.0, 2.0, 3.0)),
    )]
    struct Inertial {
        omega: f64,
        m: f64,
    }

    /// A bus with a spring-hinged panel (its rest angle far off, 10 rad) and a spring-loaded
    /// slide.
    #[kane_model(
        reference = rotating(axis = 3, rate = omega),
        root = floating(B, orientation = euler_parameters, angular = [u1, u2, u3], linear = [u4, u5, u6]),
        body(B, mass = 10.0, inertia = diag(1.0, 2.0, 2.5)),
        body(P, mass = 1.0, inertia = diag(0.1, 0.2, 0.25)),
        body(S, mass = 0.5, inertia = diag(0.01, 0.01, 0.01)),
        joint(revolute(B -> P, axis = 1, angle = a, speed = wa, spring = k, rest = 10.0,
            at = [0.0, 0.5, 0.0], to_child = [0.0, 0.5, 0.0])),
        joint(prismatic(B -> S, axis = 3, displacement = x, speed = vx, spring = ks,
            at = [0.0, 0.0, 0.5], to_child = [0.0, 0.0, 0.1])),
    )]
    struct Sprung {
        omega: f64,
        k: f64,
        ks: f64,
    }

    #[test]
    fn a_spring_of_negative_stiffness_is_an_error_naming_its_coordinate() {
        let check = |k: f64, ks: f64| {
            let params = BTreeMap::from([("k".to_string(), k), ("ks".to_string(), ks)]);
            configure(&mut Sprung::default(), "sprung", &params, omega_rad_s())
                .map_err(|e| e.to_string())
        };
        assert!(check(2.0, 50.0).is_ok());
        assert!(check(0.0, 0.0).is_ok(), "no spring at all");
        // A small stiffness against the large energy of the far rest angle is not mistaken for
        // a negative one.
        assert!(check(1e-6, 50.0).is_ok());
        let e = check(-0.5, 50.0).unwrap_err();
        assert!(
            e.contains("joint coordinate `a`") && e.contains("-0.5 N m/rad"),
            "{e}"
        );
        let e = check(1e-6, -3.0).unwrap_err();
        assert!(
            e.contains("joint coordinate `x`") && e.contains("-3 N/m"),
            "{e}"
        );
        // A small negative stiffness is seen beside that energy and beside a stiff spring.
        let e = check(-1e-6, 50.0).unwrap_err();
        assert!(e.contains("`a`"), "{e}");
        let e = check(1e4, -1e-3).unwrap_err();
        assert!(e.contains("`x`") && e.contains("-0.001 N/m"), "{e}");
    }

    #[test]
    fn a_model_in_the_wrong_frame_is_that_error_not_a_missing_parameter() {
        let params = BTreeMap::from([("m".to_string(), 10.0)]);
        let e = configure(&mut Inertial::default(), "inertial", &params, omega_rad_s())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("must be declared in the rotating Earth-Moon frame"),
            "{e}"
        );
        assert!(e.contains("[0.0, 0.0, 0.0]"), "{e}");
    }
}
