use kane_runtime::kane_model;

#[kane_model(
    reference = rotating(axis = 3, rate = omega),
    root = floating(B, orientation = euler_parameters, angular = [u1, u2, u3], linear = [u5, u6, u7]),
    jacobian = numeric,
    body(B, mass = m, inertia = diag(i, i, i)),
)]
struct Model {
    omega: f64,
    m: f64,
    i: f64,
}

fn main() {}
