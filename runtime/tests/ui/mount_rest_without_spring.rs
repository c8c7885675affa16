use kane_runtime::kane_model;

// A rest position without a spring, an angle unit on a parameter, and an actuator input named
// like a speed: one error each.
#[kane_model(
    root = fixed(B),
    body(B, mass = m, inertia = diag(i, i, i)),
    body(P, mass = m, inertia = diag(i, i, i)),
    joint(revolute(B -> P, axis = 1, angle = a, speed = u, rest = 0.1, actuator = u,
        frame = rotate(2, deg(tilt)), at = [0.0, 0.0, 1.0], to_child = [0.0, 0.0, 1.0])),
)]
struct Model {
    m: f64,
    i: f64,
    tilt: f64,
}

fn main() {}
