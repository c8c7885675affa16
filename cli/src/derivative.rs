//! `kane derivative`: one model evaluated at one state (docs/MODEL.md §6).
//!
//! Request: `{"model", "params", "t", "reference", "q", "u", "environment"?}`; response:
//! `{"qdot", "udot", "mass_matrix", "forcing"}`, SI units. Every malformed request is an
//! [`Error`] naming what is wrong; nothing is clamped or renormalised.

use std::collections::BTreeMap;

use kane_runtime::constants::omega_rad_s;
use kane_runtime::cr3bp::Sail;
use kane_runtime::loads::jacobian::{body_loads_with_jacobian, chain};
use kane_runtime::loads::{body_loads, Environment, SailEnvironment};
use kane_runtime::nalgebra::SVector;
use kane_runtime::{KaneModel, Loads};
use serde::{Deserialize, Serialize};

use crate::error::{parse_json, Error};
use crate::registry::Registry;
use crate::validate::{check_state, configure, finite, nonnegative, unit_euler_parameters, vector};

/// Default reference-sail angles of the contract (docs/MODEL.md §6, deg).
const DEFAULT_ALPHA_S_DEG: f64 = kane_runtime::cr3bp::forcing::REFERENCE_ALPHA_S_DEG;
const DEFAULT_THETA_S_DEG: f64 = 0.0;

/// A `kane derivative` request.
#[derive(Debug, Deserialize, Serialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct Request {
    /// A registered model name (`rigid_body`, `two_body`, `locked_two_body`, or a user's).
    pub model: String,
    /// Every parameter of the model by name (SI: kg, kg m^2, m); the frame rate `omega` is set
    /// to Omega = 1/t* and is not given here.
    pub params: BTreeMap<String, f64>,
    /// Time (s) since the reference orbit's epoch.
    pub t: f64,
    /// Reference state (x, y, z, x', y', z'), nondimensional.
    pub reference: Vec<f64>,
    /// Generalized coordinates in the model's q order (SI; Euler parameters of unit norm, used
    /// as given).
    pub q: Vec<f64>,
    /// Generalized speeds in the model's u order (SI: rad/s, m/s).
    pub u: Vec<f64>,
    /// Also answer with the Jacobian d(q', u')/d(q, u).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub jacobian: bool,
    /// Which loads act besides point-mass gravity; default gravity gradient on, no sail.
    #[serde(default)]
    pub environment: Option<EnvironmentSpec>,
    /// The joint actuator inputs in the model's `ACTUATORS` order (N m for revolute joints,
    /// N for prismatic ones); default all zero.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actuators: Option<Vec<f64>>,
}

/// The loads of a request besides point-mass gravity of Earth and Moon (which always acts).
#[derive(Debug, Deserialize, Serialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentSpec {
    /// Gravity-gradient torque from Earth and Moon (default true).
    #[serde(default = "default_true")]
    pub gravity_gradient: bool,
    /// The spacecraft's sail (every body's first axis a sail normal); default none.
    #[serde(default)]
    pub sail: Option<SailSpec>,
}

fn default_true() -> bool {
    true
}

/// The spacecraft's ideal two-sided sail.
#[derive(Debug, Deserialize, Serialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct SailSpec {
    /// Characteristic acceleration, nondimensional.
    pub ac: f64,
    /// The reference orbit's own sail, whose acceleration is subtracted; default none.
    #[serde(default)]
    pub reference: Option<SailReferenceSpec>,
}

/// The reference orbit's sail: its normal fixed in the sunlight frame by cone and clock angles.
#[derive(Debug, Deserialize, Serialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct SailReferenceSpec {
    /// Characteristic acceleration, nondimensional (L*/t*^2).
    pub ac: f64,
    /// Cone angle alpha_s (deg); default the paper's -35.264.
    #[serde(default)]
    pub alpha_s_deg: Option<f64>,
    /// Clock angle theta_s (deg); default 0.
    #[serde(default)]
    pub theta_s_deg: Option<f64>,
}

/// A `kane derivative` response, SI units.
#[derive(Debug, Serialize, Deserialize, PartialEq)]
pub struct Response {
    /// q' = f(q, u), in the model's q order.
    pub qdot: Vec<f64>,
    /// u' from A(q) u' = w(q, u, loads), in the model's u order.
    pub udot: Vec<f64>,
    /// The mass matrix A(q), row by row (NU x NU).
    pub mass_matrix: Vec<Vec<f64>>,
    /// The forcing w(q, u, loads), in the model's u order.
    pub forcing: Vec<f64>,
    /// When asked for: d(q', u')/d(q, u), (NQ + NU) rows of NQ + NU, SI, with the
    /// environment's loads included and the reference state held fixed; the Euler parameters
    /// are differentiated as the independent coordinates they are in q.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub jacobian: Option<Vec<Vec<f64>>>,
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
                    ac: nonnegative("environment.sail.reference.ac", r.ac)?,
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
                ac: nonnegative("environment.sail.ac", s.ac)?,
                reference,
            })
        }
    };
    Ok(Environment {
        gravity_gradient: spec.gravity_gradient,
        sail,
    })
}

/// Evaluates a request with the model `M` (every parameter zero until the request sets it).
pub fn evaluate<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
    request: &Request,
) -> Result<Response, Error>
where
    M: KaneModel<NQ, NU, NB, NA> + Default,
{
    let mut model = M::default();
    configure(&mut model, &request.model, &request.params, omega_rad_s())?;
    let t = finite("t", request.t)?;
    let reference = vector::<6>("reference", &request.reference)?;
    let q = SVector::<f64, NQ>::from(vector::<NQ>("q", &request.q)?);
    let u = SVector::<f64, NU>::from(vector::<NU>("u", &request.u)?);
    if let Some(root) = M::FLOATING_ROOT {
        unit_euler_parameters("q", root.orientation.map(|i| q[i]))?;
    }
    let env = environment(&request.environment)?;
    let inputs = match &request.actuators {
        Some(v) if NA == 0 && !v.is_empty() => {
            return Err(Error::key(
                "actuators",
                format!(
                    "model `{}` has no actuator inputs (no joint declares `actuator = ..`)",
                    request.model
                ),
            ))
        }
        Some(v) => vector::<NA>("actuators", v)?,
        None => [0.0; NA],
    };
    check_state(&model, [reference[0], reference[1], reference[2]], &q, &u)?;
    let mass = model.mass_properties();
    let kinematics = model.kinematics(&q, &u);
    let loads = Loads {
        joint: inputs,
        ..body_loads(t, &reference, &kinematics, &mass, &env)
    };
    let (qdot, udot) = model.derivatives(&q, &u, |_| loads);
    let a = model.mass_matrix(&q);
    let w = model.forcing(&q, &u, &loads);
    let jacobian = request.jacobian.then(|| {
        let (_, _, j) = model.derivatives_with_jacobian(&q, &u, |k, kj| {
            let (loads, body) = body_loads_with_jacobian(t, &reference, k, &mass, &env);
            let loads = Loads {
                joint: inputs,
                ..loads
            };
            (loads, Some(chain(&body, kj)))
        });
        let row = |r: usize| -> Vec<f64> {
            if r < NQ {
                (0..NQ)
                    .map(|c| j.qdot_q[(r, c)])
                    .chain((0..NU).map(|c| j.qdot_u[(r, c)]))
                    .collect()
            } else {
                let r = r - NQ;
                (0..NQ)
                    .map(|c| j.udot_q[(r, c)])
                    .chain((0..NU).map(|c| j.udot_u[(r, c)]))
                    .collect()
            }
        };
        (0..NQ + NU).map(row).collect::<Vec<_>>()
    });
    let response = Response {
        jacobian,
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
        .chain(response.jacobian.iter().flatten().flatten())
        .all(|x| x.is_finite());
    if all_finite {
        Ok(response)
    } else {
        Err(Error::NotFinite(
            "the loads or the forcing overflow: check the magnitudes of the parameters, the speeds and the reference state".into(),
        ))
    }
}

/// Evaluates a parsed request with the model it names.
pub fn derivative(registry: &Registry, request: &Request) -> Result<Response, Error> {
    (registry.get(&request.model)?.derivative)(request)
}

/// Parses a JSON request and evaluates it.
pub fn derivative_json(registry: &Registry, input: &str) -> Result<String, Error> {
    let request: Request = parse_json(input, "request is not valid JSON for `kane derivative`")?;
    let response = derivative(registry, &request)?;
    Ok(serde_json::to_string(&response).expect("a response serialises"))
}
