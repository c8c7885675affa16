//! The `kane` program's integration tests, one module per area, in one test binary (one link
//! of the command line instead of one per file).

mod common;

mod cli_derivative;
mod cli_orbit;
mod cli_run;
mod cli_stability;
mod cli_sweep;
mod control;
mod interrupt;
mod plots;
mod properties;
mod reliability;
mod scenarios;
mod spherical;
mod user_loads;
