use kane_runtime::kane_model;

#[kane_model(
    root = floating(B, orientation = euler_parameters, angular = [u1, u2, u3], linear = [u5, u6, u7]),
    body(B, mass = m, inertia = diag(i, i, i), colour = red),
)]
struct Model {
    m: f64,
    i: f64,
}

fn main() {}
