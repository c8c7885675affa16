//! `kane derivative`: read a request on stdin, write the response on stdout.

use std::io::Read;

/// Arguments of `kane derivative` (none: the request comes on standard input).
#[derive(clap::Args)]
pub struct Args {}

pub fn run(_: Args) -> Result<(), String> {
    let mut input = String::new();
    std::io::stdin()
        .read_to_string(&mut input)
        .map_err(|e| format!("cannot read standard input: {e}"))?;
    let output = kane_models::derivative::derivative_json(&input).map_err(|e| e.to_string())?;
    println!("{output}");
    Ok(())
}
