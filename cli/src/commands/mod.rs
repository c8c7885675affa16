//! The commands of the `kane` program, one module each, and [`main`], which runs them for a
//! registry of models.

pub mod derivative;
pub mod family;
pub mod orbit;
pub mod paper;
pub mod run;
pub mod stability;
pub mod sweep;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::error::Error;
use crate::registry::{RegisteredLoad, RegisteredModel, Registry};

/// kane: spacecraft dynamics near the Earth-Moon libration points, derived with Kane's method.
#[derive(Parser)]
#[command(
    name = "kane",
    version,
    about,
    after_help = "Example:\n  kane orbit halo --point L1 --branch northern --az-km 5000 --json"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Evaluate one model at one state: q', u', A and w (JSON on stdin and stdout).
    #[command(
        after_help = "Example:\n  echo '{\"model\": \"rigid_body\", \"params\": {\"m\": 100, \"i1\": 7.083, \"i2\": 11.333, \"i3\": 12.417},\n         \"t\": 0, \"reference\": [0.8369, 0, 0, 0, 0, 0], \"q\": [0, 0, 0, 1, 0, 0, 0], \"u\": [0, 0, 0.001, 0, 0, 0]}' \\\n    | kane derivative"
    )]
    Derivative(derivative::Args),
    /// Run a coupled orbit-attitude scenario: trajectory.csv, summary.json and plots.
    #[command(
        after_help = "Writes DIR/trajectory.csv (time, 3-2-1 and 3-2-3 angles, joint angles, delta, u, monitors),\nDIR/summary.json and DIR/*.png; with a `control` section also DIR/control.json and\nDIR/control.png (turn-and-hold corrections). Scenario schema: README, section 'Scenario files'.\n\nExamples:\n  kane run scenarios/v1_rigid_az5000_perturbed.json --out out/v1\n  kane run scenarios/v6_control_decoupled_0p2.json --out out/v6_control"
    )]
    Run(run::Args),
    /// Run many variations of one scenario on every core into one table (or merge shards).
    #[command(
        after_help = "The sweep file names a base scenario, a grid and a random sample over any scenario values\n(README, section 'Sweeps'). The table has one row per run: the varied values, its status (ok, partial\nfor a run a guard stopped early, error with the message), the summary figures.\n\nExamples:\n  kane sweep sweeps/v2_rods_spin.json --out sweep.csv\n  kane sweep sweeps/v2_rods_spin.json --out shard_3.csv --shard 3/8\n  kane sweep merge shard_*.csv --out sweep.csv"
    )]
    Sweep(sweep::Args),
    /// Run the paper's case studies (built into the program) and write their figures.
    #[command(
        after_help = "Each scenario's results go to DIR/<scenario>/, the paper's figure sets to DIR/figures/.\n\nExample:\n  kane paper --out out/paper"
    )]
    Paper(paper::Args),
    /// Compute one CR3BP periodic reference orbit (Earth-Moon).
    #[command(
        subcommand,
        after_help = "Example:\n  kane orbit lyapunov --point L2 --ay-km 10000 --json"
    )]
    Orbit(orbit::OrbitCommand),
    /// Compute a family of CR3BP periodic orbits, write it as CSV and plot it.
    #[command(
        subcommand,
        after_help = "Example:\n  kane family halo --point L1 --az-km 500..70000 --members 60 --csv f.csv --plot f.png"
    )]
    Family(family::FamilyCommand),
    /// Attitude stability: linearized equilibria at a collinear point, the inertia-ratio map,
    /// periodic orbit-attitude solutions along a halo family and their Floquet multipliers.
    #[command(
        subcommand,
        after_help = "Examples:\n  kane stability equilibrium --point L1 --json\n  kane stability map --point L2 --cells 200 --plot map.png\n  kane stability family --point L1 --az-km 500..70000 --members 50 --csv f.csv --plot f.png"
    )]
    Stability(stability::StabilityCommand),
}

/// The `kane` program for the paper's models and `models`: parses the command line, runs the
/// command, and reports a failure as one `error: ...` line on stderr with exit code 1 (clap's
/// own usage errors exit with 2; README, section 'Reliability', lists every status).
pub fn main(models: &[RegisteredModel]) -> ExitCode {
    main_with_loads(models, &[])
}

/// [`main`] with the user's load sources `loads` registered too (scenario files name them in
/// `environment.loads`).
pub fn main_with_loads(models: &[RegisteredModel], loads: &[RegisteredLoad]) -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // Help and version go to stdout, usage errors to stderr; neither may panic.
            let _ = e.print();
            return ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(2));
        }
    };
    match Registry::with(models)
        .and_then(|r| r.with_loads(loads))
        .and_then(|registry| execute(&registry, cli.command))
    {
        Ok(()) | Err(Error::BrokenPipe) => ExitCode::SUCCESS,
        Err(e) => {
            crate::output::note(&format!("error: {e}"));
            ExitCode::from(e.exit_status())
        }
    }
}

fn execute(registry: &Registry, command: Command) -> Result<(), Error> {
    match command {
        Command::Derivative(args) => derivative::run(registry, args),
        Command::Run(args) => run::run(registry, args),
        Command::Sweep(args) => sweep::run(registry, args),
        Command::Paper(args) => paper::run(registry, args),
        Command::Orbit(cmd) => orbit::run(cmd),
        Command::Family(cmd) => family::run(cmd),
        Command::Stability(cmd) => stability::run(registry, cmd),
    }
}
