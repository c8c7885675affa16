//! The `kane` command-line program.
use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod error;
mod family;
mod orbit;
mod report;

/// kane: spacecraft dynamics derived with Kane's method.
#[derive(Parser)]
#[command(
    name = "kane",
    version,
    after_help = "Example:\n  kane orbit halo --point L1 --branch northern --az-km 5000 --json"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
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
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Orbit(cmd) => orbit::run(cmd),
        Command::Family(cmd) => family::run(cmd),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
