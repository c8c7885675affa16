use kane_runtime::kane_model;

// An undefined parent is one error: its child is attached all the same, so it is not also
// "not connected to the root".
#[kane_model(
    root = floating(Bus, orientation = euler_parameters, angular = [u1, u2, u3], linear = [u5, u6, u7]),
    body(Bus, mass = m, inertia = diag(i, i, i)),
    body(Panel, mass = m, inertia = diag(i, i, i)),
    joint(revolute(Bsu -> Panel, axis = 1, angle = a1, speed = u4, at = [0.0, 0.0, 1.0], to_child = [0.0, 0.0, 1.0])),
)]
struct Model {
    m: f64,
    i: f64,
}

fn main() {}
