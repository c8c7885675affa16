//! The paper spacecraft models (work in progress).
//!
//! - [`plot`]: every figure kane draws (family projections).

pub mod plot;
