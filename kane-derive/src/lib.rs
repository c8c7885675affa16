//! The `#[kane_model]` attribute (work in progress).
