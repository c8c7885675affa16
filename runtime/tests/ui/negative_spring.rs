use kane_runtime::kane_model;

// A mass of zero, a negative spring and a negative damper, all given as numbers: one error
// each, at the number.
#[kane_model(
    root = fixed(B),
    body(B, mass = m, inertia = diag(i, i, i)),
    body(P, mass = 0.0, inertia = diag(i, i, i)),
    body(Q, mass = m, inertia = diag(i, i, i)),
    joint(revolute(B -> P, axis = 1, angle = a, speed = u, spring = -2.0,
        at = [0.0, 0.0, 1.0], to_child = [0.0, 0.0, 1.0])),
    joint(prismatic(P -> Q, axis = 3, displacement = x, speed = v, spring = 2.0, damper = -0.5,
        at = [0.0, 0.0, 1.0], to_child = [0.0, 0.0, 1.0])),
)]
struct Model {
    m: f64,
    i: f64,
}

fn main() {}
