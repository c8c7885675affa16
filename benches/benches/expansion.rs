//! Time for the macro's work (parse, analyse, derive, generate tokens) on two_body, on a
//! 5-body revolute chain, and on the template spacecraft as it was (free joints) and as it is
//! (sprung and damped hinges and boom, a tilted weld); their operation counts are printed
//! first. `cargo bench -p kane-benches --bench expansion`
use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use proc_macro2::TokenStream;

const TWO_BODY: &str = "
    reference = rotating(axis = 3, rate = omega),
    root = floating(B, orientation = euler_parameters, angular = [u1, u2, u3], linear = [u5, u6, u7]),
    body(B, mass = m_b, inertia = diag(ib1, ib2, ib3)),
    body(R, mass = m_r, inertia = diag(ir1, ir2, ir3)),
    joint(revolute(B -> R, axis = 3, angle = beta, speed = u4, at = [s1, s2, s3], to_child = [j1, j2, j3])),";
const TWO_BODY_STRUCT: &str =
    "struct TwoBody { omega: f64, m_b: f64, m_r: f64, ib1: f64, ib2: f64, ib3: f64,
    ir1: f64, ir2: f64, ir3: f64, s1: f64, s2: f64, s3: f64, j1: f64, j2: f64, j3: f64 }";

fn chain_attr() -> String {
    let mut s = String::from(
        "reference = rotating(axis = 3, rate = omega),
         root = floating(B0, orientation = euler_parameters, angular = [w1, w2, w3], linear = [v1, v2, v3]),
         body(B0, mass = m, inertia = diag(i1, i2, i3)),",
    );
    for k in 1..5 {
        s += &format!(
            "body(B{k}, mass = m, inertia = diag(i1, i2, i3)),
             joint(revolute(B{} -> B{k}, axis = {}, angle = q{k}, speed = u{k}, at = [0.1, 0.0, l], to_child = [0.0, 0.2, l])),",
            k - 1,
            1 + k % 3
        );
    }
    s
}

const TEMPLATE_BODIES: &str = "
    reference = rotating(axis = 3, rate = omega),
    root = floating(Bus, orientation = euler_parameters(e1, e2, e3, e4),
        angular = [w1, w2, w3], linear = [v1, v2, v3], position = [g1, g2, g3]),
    body(Bus, mass = m_bus, inertia = full(i11, i22, i33, i12, i23, i13)),
    body(PanelPlus, mass = m_panel, inertia = diag(ip1, ip2, ip3)),
    body(PanelMinus, mass = m_panel, inertia = diag(ip1, ip2, ip3)),
    body(Boom, mass = m_boom, inertia = diag(ir1, ir1, ir3)),
    body(Camera, mass = m_camera, inertia = diag(ic, ic, ic)),";
/// The template's joints before the joint forces and mountings: free hinges and boom.
const TEMPLATE_FREE_JOINTS: &str = "
    joint(revolute(Bus -> PanelPlus, axis = 1, angle = theta_p, speed = w_p,
        at = [0.0, 0.8, 0.0], to_child = [0.0, 1.25, 0.0])),
    joint(revolute(Bus -> PanelMinus, axis = 1, angle = theta_m, speed = w_m,
        at = [0.0, -0.8, 0.0], to_child = [0.0, -1.25, 0.0])),
    joint(prismatic(Bus -> Boom, axis = 3, displacement = ext, speed = v_ext,
        at = [0.0, 0.0, 0.9], to_child = [0.0, 0.0, 1.0])),
    joint(weld(Bus -> Camera, at = [0.6, 0.0, 0.0], to_child = [0.1, 0.0, 0.0])),";
/// The template's joints now (examples/spacecraft/src/lib.rs).
const TEMPLATE_JOINTS: &str = "
    joint(revolute(Bus -> PanelPlus, axis = 1, angle = theta_p, speed = w_p,
        spring = k_hinge, damper = c_hinge, at = [0.0, 0.8, 0.0], to_child = [0.0, 1.25, 0.0])),
    joint(revolute(Bus -> PanelMinus, axis = 1, angle = theta_m, speed = w_m,
        spring = k_hinge, damper = c_hinge, at = [0.0, -0.8, 0.0], to_child = [0.0, -1.25, 0.0])),
    joint(prismatic(Bus -> Boom, axis = 3, displacement = ext, speed = v_ext,
        spring = k_boom, damper = c_boom, at = [0.0, 0.0, 0.9], to_child = [0.0, 0.0, 1.0])),
    joint(weld(Bus -> Camera, frame = rotate(2, deg(-20)),
        at = [0.6, 0.0, 0.0], to_child = [0.1, 0.0, 0.0])),";
const TEMPLATE_FREE_STRUCT: &str = "struct Spacecraft { omega: f64, m_bus: f64, i11: f64,
    i22: f64, i33: f64, i12: f64, i23: f64, i13: f64, m_panel: f64, ip1: f64, ip2: f64, ip3: f64,
    m_boom: f64, ir1: f64, ir3: f64, m_camera: f64, ic: f64 }";
const TEMPLATE_STRUCT: &str = "struct Spacecraft { omega: f64, m_bus: f64, i11: f64,
    i22: f64, i33: f64, i12: f64, i23: f64, i13: f64, m_panel: f64, ip1: f64, ip2: f64, ip3: f64,
    m_boom: f64, ir1: f64, ir3: f64, m_camera: f64, ic: f64, k_hinge: f64, c_hinge: f64,
    k_boom: f64, c_boom: f64 }";

fn expand(attr: &str, item: &str) -> TokenStream {
    kane_sym::expand(attr.parse().unwrap(), item.parse().unwrap())
}

/// Prints the operation counts of the generated functions.
fn operations(what: &str, attr: &str, item: &str) {
    let item = syn::parse_str(item).unwrap();
    let (model, mut eq) = kane_sym::derive_model(attr.parse().unwrap(), &item).unwrap();
    let ops = kane_sym::codegen::generate(&model, &mut eq).operations;
    println!(
        "{what}: operations derivatives {}, forcing {}, jacobian {}",
        ops.derivatives.total(),
        ops.forcing.total(),
        ops.jacobian.total()
    );
}

fn benches(c: &mut Criterion) {
    let chain = chain_attr();
    let chain_struct = "struct Chain { omega: f64, m: f64, i1: f64, i2: f64, i3: f64, l: f64 }";
    assert!(!expand(&chain, chain_struct)
        .to_string()
        .contains("compile_error"));
    let template_free = format!("{TEMPLATE_BODIES}{TEMPLATE_FREE_JOINTS}");
    let template = format!("{TEMPLATE_BODIES}{TEMPLATE_JOINTS}");
    operations("two_body", TWO_BODY, TWO_BODY_STRUCT);
    operations("template_free_joints", &template_free, TEMPLATE_FREE_STRUCT);
    operations("template", &template, TEMPLATE_STRUCT);
    let mut g = c.benchmark_group("expansion");
    g.sample_size(20);
    g.bench_function("two_body", |b| {
        b.iter(|| expand(black_box(TWO_BODY), TWO_BODY_STRUCT))
    });
    g.bench_function("five_body_chain", |b| {
        b.iter(|| expand(black_box(&chain), chain_struct))
    });
    g.bench_function("template_free_joints", |b| {
        b.iter(|| expand(black_box(&template_free), TEMPLATE_FREE_STRUCT))
    });
    g.bench_function("template", |b| {
        b.iter(|| expand(black_box(&template), TEMPLATE_STRUCT))
    });
    g.finish();
}

criterion_group!(expansion, benches);
criterion_main!(expansion);
