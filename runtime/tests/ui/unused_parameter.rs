// A parameter field that no declaration uses is a warning at the field (the `deprecated` lint,
// the only warning a proc macro can raise on stable Rust); denied here so the test sees it.
#![deny(deprecated)]

use kane_runtime::kane_model;

#[kane_model(
    root = floating(B, orientation = euler_parameters, angular = [u1, u2, u3], linear = [u5, u6, u7]),
    body(B, mass = m, inertia = diag(i, i, i)),
)]
struct Model {
    m: f64,
    i: f64,
    spare: f64,
    #[kane(skip)]
    label: String,
}

fn main() {}
