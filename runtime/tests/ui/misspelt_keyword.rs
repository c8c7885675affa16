use kane_runtime::kane_model;

// Misspelt keywords are suggested and read as meant, so the joint's own mistake (axis 4) is
// still found and nothing else is reported.
#[kane_model(
    refrence = rotating(axis = 3, rate = omega),
    root = floating(B, orientation = euler_parameters, angular = [u1, u2, u3], linear = [u5, u6, u7]),
    body(B, mass = m, inertia = diagonal(i, i, i)),
    bdy(R, mass = m, inertia = diag(i, i, i)),
    joint(revolut(B -> R, axis = 4, angle = beta, sped = u4, at = [0.0, 0.0, 1.0], to_child = [0.0, 0.0, 1.0])),
)]
struct Model {
    omega: f64,
    m: f64,
    i: f64,
}

fn main() {}
