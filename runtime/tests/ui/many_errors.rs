use kane_runtime::kane_model;

// Every mistake is reported at once, each at its own token.
#[kane_model(
    root = floating(B, orientation = euler_parameters, angular = [u1, u2, u3], linear = [u5, u6, u7]),
    body(B, mass = m, inertia = diag(i, i, j)),
    body(R1, mass = m, inertia = diag(i, i, i)),
    body(R2, mass = m, inertia = diag(i, i, i)),
    joint(revolute(B -> R1, axis = 0, angle = a1, speed = u1, at = [0.0, 0.0, 1.0], to_child = [0.0, 0.0, 1.0])),
    joint(revolute(B -> R2, axis = 2, angle = a2, speed = w2, at = [0.0, 0.0, 1.0], to_child = [0.0, 0.0, 1.0])),
    joint(revolute(B -> R3, axis = 2, angle = a3, speed = w3, at = [0.0, 0.0, 1.0], to_child = [0.0, 0.0, 1.0])),
)]
struct Model {
    m: f64,
    i: f64,
}

fn main() {}
