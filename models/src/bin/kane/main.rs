//! The `kane` command-line program.
use clap::Parser;

/// kane: spacecraft dynamics derived with Kane's method.
#[derive(Parser)]
#[command(name = "kane", version)]
struct Cli {}

fn main() {
    let _cli = Cli::parse();
}
