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

/// Every joint spring stores energy and every damper takes it out: a negative stiffness or
/// coefficient (a parameter's sign slip) is an error naming its coordinate or speed. (NaN
/// fails too; the parameters were checked finite before.)
fn springs_and_dampers_have_their_sign<
    M,
    const NQ: usize,
    const NU: usize,
    const NB: usize,
    const NA: usize,
>(
    model: &M,
) -> Result<(), Error>
where
    M: KaneModel<NQ, NU, NB, NA>,
{
    let negative = |x: f64| x.is_nan() || x < 0.0;
    let (springs, dampers) = (model.joint_springs(), model.joint_dampers());
    for j in M::JOINTS {
        let (JointType::Revolute { .. } | JointType::Prismatic { .. }, Some(c), Some(s)) =
            (j.kind, j.coordinate, j.speed)
        else {
            continue;
        };
        let revolute = matches!(j.kind, JointType::Revolute { .. });
        if negative(springs[c]) {
            return Err(Error::Spring {
                coordinate: M::Q_NAMES[c].to_string(),
                stiffness: springs[c],
                unit: if revolute { "N m/rad" } else { "N/m" },
            });
        }
        if negative(dampers[s]) {
            return Err(Error::Damper {
                speed: M::U_NAMES[s].to_string(),
                coefficient: dampers[s],
                unit: if revolute { "N m s/rad" } else { "N s/m" },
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
    springs_and_dampers_have_their_sign(model)
}

#[cfg(test)]
// The test model's rate field is unused on purpose (the macro warns of it as deprecated use).
#[allow(deprecated)]
mod tests {
    use std::collections::BTreeMap;

    use kane_runtime::constants::omega_rad_s;
    use kane_runtime::nalgebra::SVector;
    use kane_runtime::{kane_model, KaneModel};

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

    /// A bus with a spring-hinged, damped panel (its rest angle far off, 10 rad) and a
    /// spring-loaded, damped slide.
    #[kane_model(
        reference = rotating(axis = 3, rate = omega),
        root = floating(B, orientation = euler_parameters, angular = [u1, u2, u3], linear = [u4, u5, u6]),
        body(B, mass = 10.0, inertia = diag(1.0, 2.0, 2.5)),
        body(P, mass = 1.0, inertia = diag(0.1, 0.2, 0.25)),
        body(S, mass = 0.5, inertia = diag(0.01, 0.01, 0.01)),
        joint(revolute(B -> P, axis = 1, angle = a, speed = wa, spring = k, rest = 10.0,
            damper = c, at = [0.0, 0.5, 0.0], to_child = [0.0, 0.5, 0.0])),
        joint(prismatic(B -> S, axis = 3, displacement = x, speed = vx, spring = ks,
            damper = cs, at = [0.0, 0.0, 0.5], to_child = [0.0, 0.0, 0.1])),
    )]
    struct Sprung {
        omega: f64,
        k: f64,
        ks: f64,
        c: f64,
        cs: f64,
    }

    /// `configure`'s message for the stiffnesses `k`, `ks` and damper coefficients `c`, `cs`.
    fn check(k: f64, ks: f64, c: f64, cs: f64) -> Result<(), String> {
        let params = BTreeMap::from(
            [("k", k), ("ks", ks), ("c", c), ("cs", cs)].map(|(n, v)| (n.to_string(), v)),
        );
        configure(&mut Sprung::default(), "sprung", &params, omega_rad_s())
            .map_err(|e| e.to_string())
    }

    #[test]
    fn the_springs_are_those_the_energy_holds() {
        // The energy is quadratic: its second difference over a whole unit is the stiffness to
        // the rounding of energies of about k * 10^2.
        let model = Sprung {
            k: 2.5,
            ks: 40.0,
            ..Sprung::default()
        };
        let springs = model.joint_springs();
        for (c, name) in Sprung::Q_NAMES.iter().enumerate() {
            let energy = |h: f64| {
                let mut q = SVector::<f64, 9>::zeros();
                q[c] = h;
                model.spring_energy(&q)
            };
            let second = energy(1.0) - 2.0 * energy(0.0) + energy(-1.0);
            assert!(
                (second - springs[c]).abs() <= 1e-12,
                "{name}: {second} against {}",
                springs[c]
            );
        }
        let at = |name: &str| Sprung::Q_NAMES.iter().position(|n| *n == name).unwrap();
        assert_eq!((springs[at("a")], springs[at("x")]), (2.5, 40.0));
    }

    #[test]
    fn a_negative_spring_or_damper_is_an_error_naming_its_coordinate_or_speed() {
        assert!(check(2.0, 50.0, 0.1, 3.0).is_ok());
        assert!(
            check(0.0, 0.0, 0.0, 0.0).is_ok(),
            "no spring or damper at all"
        );
        let e = check(-0.5, 50.0, 0.0, 0.0).unwrap_err();
        assert!(
            e.contains("joint coordinate `a`") && e.contains("-0.5 N m/rad"),
            "{e}"
        );
        let e = check(1e-6, -3.0, 0.0, 0.0).unwrap_err();
        assert!(
            e.contains("joint coordinate `x`") && e.contains("-3 N/m"),
            "{e}"
        );
        let e = check(2.0, 50.0, -0.25, 0.0).unwrap_err();
        assert!(
            e.contains("joint speed `wa`") && e.contains("-0.25 N m s/rad"),
            "{e}"
        );
        let e = check(2.0, 50.0, 0.0, -1e-9).unwrap_err();
        assert!(
            e.contains("joint speed `vx`") && e.contains("-1e-9 N s/m"),
            "{e}"
        );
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
