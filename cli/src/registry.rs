//! The models a `kane` program knows, by name, and what its commands do with each.
//!
//! [`model::<M>("name")`](model) turns any `#[kane_model]` struct into a [`RegisteredModel`]:
//! the macro's [`ModelSizes`] supplies the state sizes, so the scenario runner and
//! `kane derivative` are instantiated for the model without anyone writing `NQ`, `NU`, `NB`
//! or `6 + NQ + NU`.

use std::sync::Arc;

use kane_models::{GimballedPayload, LockedTwoBody, ReactionWheels, RigidBody, TwoBody};
use kane_runtime::cr3bp::LibrationPoint;
use kane_runtime::loads::user::{LoadSource, ModelInfo};
use kane_runtime::{KaneModel, ModelSizes, SizeVisitor};

use crate::derivative::{evaluate, Request, Response};
use crate::equilibrium::{linearize_scenario, ScenarioEquilibrium};
use crate::error::Error;
use crate::scenario::Scenario;
use crate::simulation::{joint_column_names, run_model, Report};

/// A progress callback: `(t, t_end)` in seconds, after every accepted step.
pub type Progress<'a> = &'a mut dyn FnMut(f64, f64);

/// One model under its registered name, with the commands' entry points for it.
#[derive(Clone, Copy)]
pub struct RegisteredModel {
    /// The name scenario files and requests use (`model.kind`, `"model"`).
    pub name: &'static str,
    /// The struct's name.
    pub type_name: &'static str,
    /// Flies a scenario (`kane run`) with the registered user loads.
    pub run: fn(&Scenario, &[RegisteredLoad], Progress) -> Result<Report, Error>,
    /// Answers a `kane derivative` request.
    pub derivative: fn(&Request) -> Result<Response, Error>,
    /// The joint columns of its `trajectory.csv` (`beta_deg`), the keys of `joint_extremes`.
    pub joint_columns: fn() -> Vec<String>,
    /// Linearizes a scenario's spacecraft at rest at a collinear point (`kane stability
    /// equilibrium --scenario`), at the rest found from the scenario's if asked.
    pub equilibrium: fn(
        &Scenario,
        &[RegisteredLoad],
        LibrationPoint,
        bool,
    ) -> Result<ScenarioEquilibrium, Error>,
    /// The names of its q and u, in state order.
    pub state_names: fn() -> (Vec<&'static str>, Vec<&'static str>),
    /// The keys its scenarios' `model.params` must give.
    pub parameter_keys: fn() -> Vec<&'static str>,
}

/// Builds a user load source from the parameters of its `environment.loads` entry (every key
/// but `kind`) for a model; the message of an error names what is wrong.
pub type LoadBuilder = fn(
    &serde_json::Map<String, serde_json::Value>,
    &ModelInfo,
) -> Result<Arc<dyn LoadSource>, String>;

/// A user load source under the name scenario files give as `environment.loads[].kind`.
#[derive(Clone, Copy)]
pub struct RegisteredLoad {
    /// The name scenario files use.
    pub name: &'static str,
    /// Builds the source for one run.
    pub build: LoadBuilder,
}

/// Registers a user load source under `name`.
///
/// ```no_run
/// use std::sync::Arc;
/// use kane_cli::{load, model};
/// use kane_models::RigidBody as MySat;
/// use kane_runtime::loads::user::{LoadContext, LoadSource, LoadsMut, ModelInfo};
///
/// /// A constant thrust along the root's b1 axis (N), from `"thrust_n"`.
/// struct Thruster {
///     body: usize,
///     thrust_n: f64,
/// }
///
/// impl LoadSource for Thruster {
///     fn name(&self) -> &str {
///         "thruster"
///     }
///     fn add(&self, _ctx: &LoadContext, loads: &mut LoadsMut) {
///         loads.force[self.body].x += self.thrust_n;
///     }
/// }
///
/// fn thruster(
///     params: &kane_cli::serde_json::Map<String, kane_cli::serde_json::Value>,
///     info: &ModelInfo,
/// ) -> Result<Arc<dyn LoadSource>, String> {
///     let thrust_n = params
///         .get("thrust_n")
///         .and_then(|v| v.as_f64())
///         .ok_or("thrust_n (N) is required")?;
///     let body = info.root.ok_or("the thruster needs a floating root")?.body;
///     Ok(Arc::new(Thruster { body, thrust_n }))
/// }
///
/// fn main() -> std::process::ExitCode {
///     kane_cli::main_with_loads(&[model::<MySat>("my_sat")], &[load("thruster", thruster)])
/// }
/// ```
pub fn load(name: &'static str, build: LoadBuilder) -> RegisteredLoad {
    RegisteredLoad { name, build }
}

/// Registers the `#[kane_model]` struct `M` under `name`.
pub fn model<M>(name: &'static str) -> RegisteredModel
where
    M: ModelSizes + Default + Sync + 'static,
{
    M::with_sizes(Entries(name))
}

/// The entry points of a model, instantiated at its sizes.
struct Entries(&'static str);

impl<M: Default + Sync> SizeVisitor<M> for Entries {
    type Output = RegisteredModel;
    fn visit<
        const NQ: usize,
        const NU: usize,
        const NB: usize,
        const NA: usize,
        const NX: usize,
        const NS: usize,
    >(
        self,
    ) -> RegisteredModel
    where
        M: KaneModel<NQ, NU, NB, NA>,
    {
        RegisteredModel {
            name: self.0,
            type_name: M::NAME,
            run: run_model::<M, NQ, NU, NB, NA, NX, NS>,
            derivative: evaluate::<M, NQ, NU, NB, NA>,
            joint_columns: joint_column_names::<M, NQ, NU, NB, NA>,
            equilibrium: linearize_scenario::<M, NQ, NU, NB, NA>,
            state_names: || (M::Q_NAMES.to_vec(), M::U_NAMES.to_vec()),
            parameter_keys: crate::validate::parameter_keys::<M, NQ, NU, NB, NA>,
        }
    }
}

/// The models of one program (the paper's, then the user's) and its user load sources.
#[derive(Clone)]
pub struct Registry {
    models: Vec<RegisteredModel>,
    loads: Vec<RegisteredLoad>,
}

impl Registry {
    /// The paper's models (`rigid_body`, `two_body`, `locked_two_body`), the
    /// `reaction_wheels` and `gimballed_payload` spacecraft, and the load sources
    /// `pd_attitude` and `wheel_pd`.
    pub fn builtin() -> Registry {
        Registry {
            models: vec![
                model::<RigidBody>("rigid_body"),
                model::<TwoBody>("two_body"),
                model::<LockedTwoBody>("locked_two_body"),
                model::<ReactionWheels>("reaction_wheels"),
                model::<GimballedPayload>("gimballed_payload"),
            ],
            loads: vec![
                load("pd_attitude", crate::user_loads::pd_attitude),
                load("wheel_pd", crate::user_loads::wheel_pd),
            ],
        }
    }

    /// This registry with the user load sources `user`; a name registered twice is an error.
    pub fn with_loads(mut self, user: &[RegisteredLoad]) -> Result<Registry, Error> {
        for l in user {
            if self.loads.iter().any(|k| k.name == l.name) {
                return Err(Error::Argument(format!(
                    "load name `{}` is registered twice",
                    l.name
                )));
            }
            self.loads.push(*l);
        }
        Ok(self)
    }

    /// The registered load names, in registration order.
    pub fn load_names(&self) -> Vec<&'static str> {
        self.loads.iter().map(|l| l.name).collect()
    }

    /// The paper's models and `user`; a name registered twice is an error.
    pub fn with(user: &[RegisteredModel]) -> Result<Registry, Error> {
        let mut r = Registry::builtin();
        for m in user {
            if r.models.iter().any(|k| k.name == m.name) {
                return Err(Error::Argument(format!(
                    "model name `{}` is registered twice ({} and {})",
                    m.name,
                    r.get(m.name)?.type_name,
                    m.type_name
                )));
            }
            r.models.push(*m);
        }
        Ok(r)
    }

    /// The model registered as `name`.
    pub fn get(&self, name: &str) -> Result<&RegisteredModel, Error> {
        self.models
            .iter()
            .find(|m| m.name == name)
            .ok_or_else(|| Error::UnknownModel {
                name: name.to_string(),
                hint: crate::error::did_you_mean(name, self.models.iter().map(|m| m.name)),
                known: self.names().join(", "),
            })
    }

    /// Flies a scenario with the model its `model.kind` names.
    pub fn run(&self, scenario: &Scenario, progress: Progress) -> Result<Report, Error> {
        let model = self
            .get(&scenario.model.kind)
            .map_err(|e| Error::key("model.kind", e.to_string()))?;
        (model.run)(scenario, &self.loads, progress)
    }

    /// Linearizes a scenario's spacecraft, the model its `model.kind` names, at rest at
    /// `point` (at the rest found from the scenario's attitude and joints with `find`).
    pub fn equilibrium(
        &self,
        scenario: &Scenario,
        point: LibrationPoint,
        find: bool,
    ) -> Result<(&RegisteredModel, ScenarioEquilibrium), Error> {
        let model = self
            .get(&scenario.model.kind)
            .map_err(|e| Error::key("model.kind", e.to_string()))?;
        Ok((
            model,
            (model.equilibrium)(scenario, &self.loads, point, find)?,
        ))
    }

    /// The registered names, in registration order.
    pub fn names(&self) -> Vec<&'static str> {
        self.models.iter().map(|m| m.name).collect()
    }

    /// Every registered model.
    pub fn models(&self) -> &[RegisteredModel] {
        &self.models
    }
}
