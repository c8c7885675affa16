use kane_runtime::kane_model;

// A hinge along the zero vector has no direction: one error at the vector.
#[kane_model(
    root = fixed(B),
    body(B, mass = m, inertia = diag(i, i, i)),
    body(P, mass = m, inertia = diag(i, i, i)),
    joint(revolute(B -> P, axis = [0.0, 0.0, 0.0], angle = a, speed = u, at = [0.0, 0.0, 1.0], to_child = [0.0, 0.0, 1.0])),
)]
struct Model {
    m: f64,
    i: f64,
}

fn main() {}
