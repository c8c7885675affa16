use kane_runtime::kane_model;

#[kane_model(
    reference = rotating(axis = 3, rate = omega),
    root = floating(B, orientation = euler_parameters, angular = [u1, u2, u3], linear = [u5, u6, u7]),
    body(B, mass = m, inertia = diag(i, i, i)),
    body(R, mass = m, inertia = diag(i, i, i)),
    joint(revolute(B -> R, axis = 4, angle = beta, speed = u4, at = [0.0, 0.0, 1.0], to_child = [0.0, 0.0, 1.0])),
)]
struct Model {
    omega: f64,
    m: f64,
    i: f64,
}

fn main() {}
