use kane_runtime::kane_model;

// Misspelt mounting keys and keywords get the nearest name and are read as it: `frme` as
// `frame`, `rotat` as `rotate`, `dge` as `deg`, `sprnig` as `spring`; a spring key on a weld is
// unknown there.
#[kane_model(
    root = fixed(B),
    body(B, mass = m, inertia = diag(i, i, i)),
    body(P, mass = m, inertia = diag(i, i, i)),
    body(Q, mass = m, inertia = diag(i, i, i)),
    joint(revolute(B -> P, axis = 1, angle = a, speed = u, frme = rotat(3, dge(30)), sprnig = k,
        at = [0.0, 0.0, 1.0], to_child = [0.0, 0.0, 1.0])),
    joint(weld(B -> Q, spring = k, at = [0.0, 0.0, 1.0], to_child = [0.0, 0.0, 1.0])),
)]
struct Model {
    m: f64,
    i: f64,
    k: f64,
}

fn main() {}
