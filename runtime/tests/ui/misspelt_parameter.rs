use kane_runtime::kane_model;

// With many parameters, a misspelt one gets the nearest name, not the whole list.
#[kane_model(
    root = floating(B, orientation = euler_parameters, angular = [u1, u2, u3], linear = [u5, u6, u7]),
    body(B, mass = m_b, inertia = diag(ib1, ib2, ib3)),
    body(P1, mass = mp1, inertia = diag(ip1, ip2, ip3)),
    body(P2, mass = m_p2, inertia = diag(ip1, ip2, ip3)),
    joint(weld(B -> P1, at = [0.0, 0.0, 1.0], to_child = [0.0, 0.0, 1.0])),
    joint(weld(B -> P2, at = [0.0, 0.0, -1.0], to_child = [0.0, 0.0, -1.0])),
)]
struct Model {
    m_b: f64,
    m_p1: f64,
    m_p2: f64,
    ib1: f64,
    ib2: f64,
    ib3: f64,
    ip1: f64,
    ip2: f64,
    ip3: f64,
}

fn main() {}
