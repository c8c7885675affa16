//! The symbolic engine and the compile-time Kane derivation behind `#[kane_model]`.
//!
//! The macro is a pipeline of separate stages, each a module:
//! 1. [`model::syntax`]: the generic syntax of the attribute (syn);
//! 2. [`model::declare`]: meaning for each construct (reference, root, body, joint);
//! 3. [`model::analyse`]: names resolved, the body tree checked, errors collected ([`ctxt`]);
//! 4. [`kane`]: Kane's equations on the expression graph ([`expr`], [`frames`], [`solve`]),
//!    their sums' common factors pulled out ([`factor`]), the accelerations' parameter-only
//!    pivots distributed where a factor cancels ([`distribute`]), then [`jacobian`]: their
//!    Jacobian on the same graph;
//! 5. [`codegen`]: straight-line Rust through `quote`, the parameter-only values computed once
//!    per model ([`prepare`]), a floating root's rates in four-lane vectors ([`lanes`]).
//!
//! [`expand`] runs them all; `kane-derive` is a thin shell around it.

#![warn(missing_docs)]

pub mod codegen;
pub mod ctxt;
pub mod distribute;
mod expand;
pub mod expr;
pub mod factor;
pub mod frames;
pub mod jacobian;
pub mod kane;
pub mod lanes;
pub mod model;
pub mod prepare;
pub mod solve;
// Every stage on `quote!` input through the public API; a unit test, not an integration test
// (see Cargo.toml).
#[cfg(test)]
mod stages_test;

pub use expand::{derive_model, expand};
