//! The `kane` command line for any set of `#[kane_model]` spacecraft.
//!
//! A user crate gets the whole program for its own models with one line:
//!
//! ```no_run
//! # use kane_models::RigidBody as MySat;
//! fn main() -> std::process::ExitCode {
//!     kane_cli::main(&[kane_cli::model::<MySat>("my_sat")])
//! }
//! ```
//!
//! The paper's models (`rigid_body`, `two_body`, `locked_two_body`) are always registered;
//! scenario files and `kane derivative` requests name a model by its registered name.
//!
//! - [`registry`]: the registered models and what the commands do with each;
//! - [`scenario`]: the scenario file schema; [`simulation`]: a scenario flown as a coupled run,
//!   with its trajectory table and summary; [`control`]: its turn-and-hold corrections;
//!   [`derivative`]: `kane derivative` requests;
//! - [`sweep`]: many runs of one base scenario, shards and their merge;
//! - [`user_loads`]: the built-in user load sources (`pd_attitude`, `wheel_pd`) as a scenario
//!   names them;
//! - [`validate`]: the checks shared by requests and scenario files;
//! - [`plot`], [`figures`]: every figure kane draws; [`orbit_report`]: one orbit as JSON or text;
//! - [`output`]: standard output, output directories and files, written whole or not at all;
//!   [`interrupt`]: the Ctrl-C flag;
//! - [`commands`]: the clap commands; [`error`]: the one error type.

#![warn(missing_docs)]

pub mod commands;
pub mod control;
pub mod derivative;
pub mod equilibrium;
pub mod error;
pub mod figures;
pub mod interrupt;
pub mod joints;
pub mod orbit_report;
pub mod output;
pub mod plot;
pub mod registry;
pub mod scenario;
pub mod simulation;
pub mod sweep;
pub mod user_loads;
pub mod validate;

pub use commands::{main, main_with_loads};
pub use error::Error;
pub use registry::{load, model, RegisteredLoad, RegisteredModel, Registry};
/// The serde_json kane reads scenario files with: a load source's keys arrive as its
/// `serde_json::Map`, so a user crate needs no serde_json of its own.
pub use serde_json;
