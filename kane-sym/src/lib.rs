//! Symbolic engine and Kane derivation (work in progress).
