use kane_runtime::kane_model;

// A mounting turn takes an axis and an angle, an axis vector three components: one error each,
// at the turn and at the vector.
#[kane_model(
    root = fixed(B),
    body(B, mass = m, inertia = diag(i, i, i)),
    body(P, mass = m, inertia = diag(i, i, i)),
    body(Q, mass = m, inertia = diag(i, i, i)),
    joint(weld(B -> P, frame = [rotate(3, deg(30)), rotate(1)], at = [0.0, 0.0, 1.0], to_child = [0.0, 0.0, 1.0])),
    joint(prismatic(B -> Q, axis = [0.0, 1.0], displacement = d, speed = v, at = [0.0, 0.0, 1.0], to_child = [0.0, 0.0, 1.0])),
)]
struct Model {
    m: f64,
    i: f64,
}

fn main() {}
