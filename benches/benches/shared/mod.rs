//! What the benchmarks share.

use std::hint::black_box;

/// Keeps a benchmarked call's result: left in memory where the call wrote it, its address
/// handed to `black_box`, as the C anchor's harness leaves its output array. Handing over the
/// value itself (what criterion's `iter` does with a closure's result) copies it to a second
/// place on the stack with loads that straddle the stores just made, a store-forwarding stall
/// the anchor does not pay: about 0.05 of the anchor for the rigid body's right-hand side, and
/// more for vector code that stores its lanes in pieces (README, Performance).
#[inline(always)]
pub fn keep<T>(value: T) {
    black_box(&value);
}
