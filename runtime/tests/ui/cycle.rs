use kane_runtime::kane_model;

#[kane_model(
    root = floating(B, orientation = euler_parameters, angular = [u1, u2, u3], linear = [u5, u6, u7]),
    body(B, mass = m, inertia = diag(i, i, i)),
    body(P, mass = m, inertia = diag(i, i, i)),
    body(Q, mass = m, inertia = diag(i, i, i)),
    joint(weld(P -> Q, at = [0.0, 0.0, 1.0], to_child = [0.0, 0.0, 1.0])),
    joint(weld(Q -> P, at = [0.0, 0.0, 1.0], to_child = [0.0, 0.0, 1.0])),
)]
struct Model {
    m: f64,
    i: f64,
}

fn main() {}
