//! `kane derivative`: read a request on stdin, write the response on stdout.

use std::io::Read;

/// Evaluate one model at one state (MODEL.md §6): q', u', A and w in SI units.
///
/// Reads a JSON request on standard input and writes one JSON object on standard output.
/// Example:
///
///   echo '{"model": "rigid_body", "params": {"m": 100, "i1": 7.083, "i2": 11.333, "i3": 12.417},
///          "t": 0, "reference": [0.8369, 0, 0, 0, 0, 0],
///          "q": [0, 0, 0, 1, 0, 0, 0], "u": [0, 0, 0.001, 0, 0, 0]}' | kane derivative
#[derive(clap::Args)]
#[command(verbatim_doc_comment)]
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
