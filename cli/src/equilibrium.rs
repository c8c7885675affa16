//! A scenario's spacecraft at rest at a collinear libration point, linearized
//! (`kane stability equilibrium --scenario`): its model, parameters, environment and loads from
//! the scenario, O at the point in place of the scenario's reference orbit.

use kane_runtime::coupled::{CoupledSystem, InitialConditions, ReferenceSource, Translation};
use kane_runtime::cr3bp::{Cr3bp, Dynamics, LibrationPoint};
use kane_runtime::nalgebra::Vector3;
use kane_runtime::stability::equilibrium::{linearize, Linearization};
use kane_runtime::KaneModel;

use crate::error::Error;
use crate::joints::joint_state;
use crate::registry::RegisteredLoad;
use crate::scenario::Scenario;
use crate::simulation::{configured, environment, orientation, user_loads};

/// Linearizes the scenario's spacecraft (model `M`) at rest at `point`: the root at O with no
/// velocity relative to `a`, its attitude `initial.orientation`, the joints at
/// `initial.joints` (a joint given a speed spins steadily, see [`linearize`]). The scenario's
/// initial offset and body rates, which set a run's departure from this rest, are not used.
pub fn linearize_scenario<M, const NQ: usize, const NU: usize, const NB: usize, const NA: usize>(
    s: &Scenario,
    loads: &[RegisteredLoad],
    point: LibrationPoint,
) -> Result<Linearization, Error>
where
    M: KaneModel<NQ, NU, NB, NA> + Default,
{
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
    let (q, u) = rest.state(system.model(), &root, joint_q, joint_u);
    Ok(linearize(&system, point, &q, &u)?)
}
