//! The `kane` command-line program.

mod derivative;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// kane: spacecraft dynamics near the Earth-Moon libration points, derived with Kane's method.
#[derive(Parser)]
#[command(name = "kane", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    Derivative(derivative::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Derivative(args) => derivative::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::from(2)
        }
    }
}
