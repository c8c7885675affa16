//! A scenario's spacecraft at rest at a collinear libration point, linearized
//! (`kane stability equilibrium --scenario`): its model, parameters, environment and loads from
//! the scenario, O at the point in place of the scenario's reference orbit.

use kane_runtime::attitude::angles_321_from_euler_parameters;
use kane_runtime::coupled::{CoupledSystem, InitialConditions, ReferenceSource, Translation};
use kane_runtime::cr3bp::{Cr3bp, Dynamics, LibrationPoint};
use kane_runtime::nalgebra::Vector3;
use kane_runtime::stability::equilibrium::{linearize, Linearization};
use kane_runtime::stability::rest::find_rest;
use kane_runtime::KaneModel;

use crate::error::Error;
use crate::joints::{joint_columns, joint_state};
use crate::registry::RegisteredLoad;
use crate::scenario::Scenario;
use crate::simulation::{configured, environment, orientation, user_loads};

/// A scenario's spacecraft linearized at rest, and the rest when it was searched for.
#[derive(Clone, Debug)]
pub struct ScenarioEquilibrium {
    /// The linearization (its `q` and `u` the rest's).
    pub linearization: Linearization,
    /// The rest found from the scenario's attitude and joints, if asked for.
    pub found: Option<FoundRest>,
}

/// Where Newton's method found the rest.
#[derive(Clone, Debug, PartialEq)]
pub struct FoundRest {
    /// Newton steps taken.
    pub steps: usize,
    /// The largest |u'| / Omega^2 of the attitude and joints there, each over its row's scale.
    pub residual: f64,
    /// The root's orientation relative to `a`, 3-2-1 Euler angles (deg).
    pub orientation_321_deg: [f64; 3],
    /// Each joint coordinate under its trajectory column's name, in that column's unit
    /// (`a1_deg`, `x_m`, a spherical joint's Euler parameters).
    pub joints: Vec<(String, f64)>,
}

/// Linearizes the scenario's spacecraft (model `M`) at rest at `point`: the root at O with no
/// velocity relative to `a`, its attitude `initial.orientation`, the joints at
/// `initial.joints` (a joint given a speed spins steadily, see [`linearize`]), or, with `find`,
/// at the rest Newton's method finds from there ([`find_rest`]). The scenario's initial offset
/// and body rates, which set a run's departure from this rest, are not used.
pub fn linearize_scenario<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
    s: &Scenario,
    loads: &[RegisteredLoad],
    point: LibrationPoint,
    find: bool,
) -> Result<ScenarioEquilibrium, Error>
where
    M: KaneModel<NQ, NU, NB, NA> + Default,
{
    if s.environment.sail.is_some() {
        return Err(Error::key(
            "environment.sail",
            "a rest at a libration point is about the natural CR3BP's point (the sunlight turns in the rotating frame): leave the sail out",
        ));
    }
    let model = configured::<M, NQ, NU, NB, NA>(s)?;
    let root = M::FLOATING_ROOT
        .ok_or_else(|| Error::key("model.kind", "the model has no floating root"))?;
    let sources = user_loads::<M, NQ, NU, NB, NA>(s, loads)?;
    let system = CoupledSystem::new(
        model,
        environment(s)?,
        ReferenceSource::Integrated(Dynamics::natural(Cr3bp::default())),
    )?
    .with_user_loads(sources);
    let (joint_q, joint_u) = joint_state::<M, NQ, NU, NB, NA>(s)?;
    let rest = InitialConditions {
        orientation: orientation(s)?,
        angular_velocity: Vector3::zeros(),
        delta: Vector3::zeros(),
        translation: Translation::RelativeVelocity(Vector3::zeros()),
    };
    let (mut q, u) = rest.state(system.model(), &root, joint_q, joint_u);
    let found = if find {
        let r = find_rest(&system, point, &q, &u)?;
        q = r.q;
        Some(FoundRest {
            steps: r.steps,
            residual: r.residual,
            orientation_321_deg: angles_321_from_euler_parameters(&root.orientation.map(|i| q[i]))
                .map(f64::to_degrees),
            joints: joint_columns::<M, NQ, NU, NB, NA>()
                .into_iter()
                .map(|(c, name, factor)| (name, q[c] * factor))
                .collect(),
        })
    } else {
        None
    };
    Ok(ScenarioEquilibrium {
        linearization: linearize(&system, point, &q, &u)?,
        found,
    })
}
