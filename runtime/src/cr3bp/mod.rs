//! CR3BP.
