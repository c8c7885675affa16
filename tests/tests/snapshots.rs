//! Snapshots of the derived equations of the paper's models (partial velocities, q', A, w, as
//! straight-line code with operation counts). A change in the derivation shows up here as a
//! reviewable diff. Regenerate with `INSTA_UPDATE=always cargo test --test snapshots`.

use kane_models::{RigidBody, TwoBody};
use kane_runtime::KaneModel;

#[test]
fn rigid_body_equations() {
    insta::assert_snapshot!(<RigidBody as KaneModel<7, 6, 1>>::EQUATIONS);
}

#[test]
fn two_body_equations() {
    insta::assert_snapshot!(<TwoBody as KaneModel<8, 7, 2>>::EQUATIONS);
}
