use kane_runtime::kane_model;

// `to_chlid` is reported with the key it is close to and then read as it: no "needs
// `to_child`", and `P`'s child `Q` is not on a false cycle.
#[kane_model(
    root = floating(B, orientation = euler_parameters, angular = [u1, u2, u3], linear = [u5, u6, u7]),
    body(B, mass = m, inertia = diag(i, i, i)),
    body(P, mass = m, inertia = diag(i, i, i)),
    body(Q, mass = m, inertia = diag(i, i, i)),
    joint(revolute(B -> P, axis = 1, angle = a1, speed = u4, at = [0.0, 0.0, 1.0], to_chlid = [0.0, 0.0, 1.0])),
    joint(revolute(P -> Q, axis = 2, angle = a2, speed = u8, at = [0.0, 0.0, 1.0], to_child = [0.0, 0.0, 1.0])),
)]
struct Model {
    m: f64,
    i: f64,
}

fn main() {}
