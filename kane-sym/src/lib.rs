//! The symbolic engine and the compile-time Kane derivation behind `#[kane_model]`.
//!
//! - [`expr`]: the hash-consed expression graph (algebra, calculus, printing, evaluation).

pub mod expr;
