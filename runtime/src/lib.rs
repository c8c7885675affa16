//! Run-time side of kane.
//!
//! - [`constants`]: the Earth-Moon system constants and unit conversions of MODEL.md §1.

pub mod constants;
