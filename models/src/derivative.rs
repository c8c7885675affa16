//! `kane derivative`: one model evaluated at one state (MODEL.md §6).
//!
//! Request: `{"model", "params", "t", "reference", "q", "u", "environment"?}`; response:
//! `{"qdot", "udot", "mass_matrix", "forcing"}`, SI units. Every malformed request is an
//! [`Error`] naming what is wrong; nothing is clamped or renormalised.

use std::collections::BTreeMap;

use kane_runtime::constants::omega_rad_s;
use kane_runtime::cr3bp::Sail;
use kane_runtime::loads::{body_loads, Environment, SailEnvironment};
use kane_runtime::nalgebra::SVector;
use kane_runtime::KaneModel;
use serde::{Deserialize, Serialize};

use crate::{RigidBody, TwoBody};

/// Default reference-sail angles of MODEL.md §6 (deg).
const DEFAULT_ALPHA_S_DEG: f64 = kane_runtime::cr3bp::forcing::REFERENCE_ALPHA_S_DEG;
const DEFAULT_THETA_S_DEG: f64 = 0.0;
/// Largest accepted | |eps| - 1 | (MODEL.md §6).
const EULER_NORM_TOLERANCE: f64 = 1e-6;
/// Slack on the inertia triangle inequality, relative to the larger side, so that a body at
/// the thin-plate or thin-rod limit (I1 = I2 + I3 exactly in theory) is not rejected for a
/// rounding of its inputs.
const TRIANGLE_SLACK: f64 = 1e-12;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("request is not valid JSON for `kane derivative`: {0}")]
    Json(#[from] serde_json::Error),
    #[error("unknown model `{0}`; built-in models: rigid_body, two_body")]
    UnknownModel(String),
    #[error("model `{model}` is missing parameter `{key}` (expected: {expected})")]
    MissingParameter {
        model: String,
        key: String,
        expected: String,
    },
    #[error("model `{model}` has no parameter `{key}` (expected: {expected})")]
    UnknownParameter {
        model: String,
        key: String,
        expected: String,
    },
    #[error("`{key}` must have {expected} numbers, found {found}")]
    Length {
        key: String,
        expected: usize,
        found: usize,
    },
    #[error("`{key}` is not a finite number ({value})")]
    NonFinite { key: String, value: f64 },
    #[error("mass of body {body} must be positive, found {value} kg")]
    Mass { body: String, value: f64 },
    #[error("principal inertias of body {body} ({i1}, {i2}, {i3}) kg m^2 violate the triangle inequality")]
    Triangle {
        body: String,
        i1: f64,
        i2: f64,
        i3: f64,
    },
    #[error("Euler parameters are not unit: |eps| = {norm} (| |eps| - 1 | must be at most 1e-6)")]
    EulerNorm { norm: f64 },
    #[error("the derivative is not finite at this state (is the mass matrix singular?)")]
    NotFinite,
}

#[derive(Debug, Deserialize, Serialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct Request {
    pub model: String,
    pub params: BTreeMap<String, f64>,
    /// Time (s) since the reference orbit's epoch.
    pub t: f64,
    /// Reference state (x, y, z, x', y', z'), nondimensional.
    pub reference: Vec<f64>,
    pub q: Vec<f64>,
    pub u: Vec<f64>,
    #[serde(default)]
    pub environment: Option<EnvironmentSpec>,
}

#[derive(Debug, Deserialize, Serialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentSpec {
    #[serde(default = "default_true")]
    pub gravity_gradient: bool,
    #[serde(default)]
    pub sail: Option<SailSpec>,
}

fn default_true() -> bool {
    true
}

#[derive(Debug, Deserialize, Serialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct SailSpec {
    /// Characteristic acceleration, nondimensional.
    pub ac: f64,
    #[serde(default)]
    pub reference: Option<SailReferenceSpec>,
}

#[derive(Debug, Deserialize, Serialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct SailReferenceSpec {
    pub ac: f64,
    #[serde(default)]
    pub alpha_s_deg: Option<f64>,
    #[serde(default)]
    pub theta_s_deg: Option<f64>,
}

#[derive(Debug, Serialize, Deserialize, PartialEq)]
pub struct Response {
    pub qdot: Vec<f64>,
    pub udot: Vec<f64>,
    pub mass_matrix: Vec<Vec<f64>>,
    pub forcing: Vec<f64>,
}

fn finite(key: &str, value: f64) -> Result<f64, Error> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::NonFinite {
            key: key.to_string(),
            value,
        })
    }
}

fn exact<const N: usize>(key: &str, v: &[f64]) -> Result<SVector<f64, N>, Error> {
    if v.len() != N {
        return Err(Error::Length {
            key: key.to_string(),
            expected: N,
            found: v.len(),
        });
    }
    for (i, &x) in v.iter().enumerate() {
        finite(&format!("{key}[{i}]"), x)?;
    }
    Ok(SVector::from_column_slice(v))
}

fn environment(spec: &Option<EnvironmentSpec>) -> Result<Environment, Error> {
    let Some(spec) = spec else {
        return Ok(Environment::default());
    };
    let sail = match &spec.sail {
        None => None,
        Some(s) => {
            let reference = match &s.reference {
                None => None,
                Some(r) => Some(Sail {
                    ac: finite("environment.sail.reference.ac", r.ac)?,
                    alpha_s: finite(
                        "environment.sail.reference.alpha_s_deg",
                        r.alpha_s_deg.unwrap_or(DEFAULT_ALPHA_S_DEG),
                    )?
                    .to_radians(),
                    theta_s: finite(
                        "environment.sail.reference.theta_s_deg",
                        r.theta_s_deg.unwrap_or(DEFAULT_THETA_S_DEG),
                    )?
                    .to_radians(),
                }),
            };
            Some(SailEnvironment {
                ac: finite("environment.sail.ac", s.ac)?,
                reference,
            })
        }
    };
    Ok(Environment {
        gravity_gradient: spec.gravity_gradient,
        sail,
    })
}

/// Sets the model's parameters from the request: exactly the keys of MODEL.md §6 (every
/// parameter field but the frame rate, which is Omega = 1/t*).
pub fn configure<const NQ: usize, const NU: usize, const NB: usize, M: KaneModel<NQ, NU, NB>>(
    model: &mut M,
    name: &str,
    params: &BTreeMap<String, f64>,
) -> Result<(), Error> {
    let keys: Vec<&str> = M::PARAMETERS
        .iter()
        .copied()
        .filter(|p| Some(*p) != M::RATE_PARAMETER)
        .collect();
    let expected = keys.join(", ");
    for key in params.keys() {
        if !keys.contains(&key.as_str()) {
            return Err(Error::UnknownParameter {
                model: name.into(),
                key: key.clone(),
                expected,
            });
        }
    }
    for key in &keys {
        let value = params.get(*key).ok_or_else(|| Error::MissingParameter {
            model: name.into(),
            key: key.to_string(),
            expected: expected.clone(),
        })?;
        model.set_parameter(key, finite(&format!("params.{key}"), *value)?);
    }
    if let Some(rate) = M::RATE_PARAMETER {
        model.set_parameter(rate, omega_rad_s());
    }
    for (body, mp) in M::BODY_NAMES.iter().zip(model.mass_properties()) {
        if mp.mass <= 0.0 {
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
    Ok(())
}

fn evaluate<const NQ: usize, const NU: usize, const NB: usize, M: KaneModel<NQ, NU, NB>>(
    mut model: M,
    request: &Request,
) -> Result<Response, Error> {
    configure(&mut model, &request.model, &request.params)?;
    let t = finite("t", request.t)?;
    let reference: [f64; 6] = exact::<6>("reference", &request.reference)?.into();
    let q = exact::<NQ>("q", &request.q)?;
    let u = exact::<NU>("u", &request.u)?;
    // Both built-in models start q with the Euler parameters.
    let norm = q.fixed_rows::<4>(0).norm();
    if (norm - 1.0).abs() > EULER_NORM_TOLERANCE {
        return Err(Error::EulerNorm { norm });
    }
    let env = environment(&request.environment)?;
    let mass = model.mass_properties();
    let kinematics = model.kinematics(&q, &u);
    let loads = body_loads(t, &reference, &kinematics, &mass, &env);
    let (qdot, udot) = model.derivatives(&q, &u, |_| loads);
    let a = model.mass_matrix(&q);
    let w = model.forcing(&q, &u, &loads);
    let response = Response {
        qdot: qdot.iter().copied().collect(),
        udot: udot.iter().copied().collect(),
        mass_matrix: (0..NU)
            .map(|r| (0..NU).map(|c| a[(r, c)]).collect())
            .collect(),
        forcing: w.iter().copied().collect(),
    };
    let all_finite = response
        .qdot
        .iter()
        .chain(&response.udot)
        .chain(&response.forcing)
        .chain(response.mass_matrix.iter().flatten())
        .all(|x| x.is_finite());
    if all_finite {
        Ok(response)
    } else {
        Err(Error::NotFinite)
    }
}

/// Evaluates a parsed request.
pub fn derivative(request: &Request) -> Result<Response, Error> {
    match request.model.as_str() {
        "rigid_body" => evaluate(RigidBody::zeroed(), request),
        "two_body" => evaluate(TwoBody::zeroed(), request),
        other => Err(Error::UnknownModel(other.to_string())),
    }
}

/// Parses a JSON request and evaluates it.
pub fn derivative_json(input: &str) -> Result<String, Error> {
    let request: Request = serde_json::from_str(input)?;
    let response = derivative(&request)?;
    Ok(serde_json::to_string(&response)?)
}
