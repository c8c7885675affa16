//! The `kane` command-line program.
use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod error;
mod family;
mod orbit;
mod report;

/// kane: spacecraft dynamics derived with Kane's method.
#[derive(Parser)]
#[command(name = "kane", version)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Compute one CR3BP periodic reference orbit (Earth-Moon).
    #[command(subcommand)]
    Orbit(orbit::OrbitCommand),
    /// Compute a family of CR3BP periodic orbits, write it as CSV and plot it.
    #[command(subcommand)]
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
