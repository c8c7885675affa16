//! Prints the derived equations and operation counts of the built-in models.
//!
//! `cargo run --release -p kane-models --example equations`
use kane_models::{RigidBody, TwoBody};
use kane_runtime::KaneModel;

fn main() {
    println!("{}", <RigidBody as KaneModel<7, 6, 1>>::EQUATIONS);
    println!("{}", <TwoBody as KaneModel<8, 7, 2>>::EQUATIONS);
}
