//! Each stage of the macro on `quote!` input, through the engine's public API (only `pub`
//! items are used): declare, analyse, derive (checked numerically against a pendulum written by
//! hand), generate, and expand.

use crate::codegen::generate;
use crate::ctxt::Ctxt;
use crate::expr::{Evaluator, SymbolKind};
use crate::kane::derive;
use crate::model::analyse::analyse;
use crate::model::declare::{declarations, JointKindDecl, ReferenceDecl, RootDecl};
use crate::model::syntax::Attribute;
use crate::model::Model;
use proc_macro2::TokenStream;
use quote::quote;

/// A physical pendulum on a base fixed in an inertial frame: rod P of mass 2 kg, I33 = 0.5 kg m^2
/// about its center, which sits 1.5 m from the hinge; the hinge turns about axis 3.
fn pendulum_attr() -> TokenStream {
    quote!(
        reference = inertial,
        root = fixed(B),
        body(B, mass = 10.0, inertia = diag(1.0, 1.0, 1.0)),
        body(P, mass = 2.0, inertia = diag(0.1, 0.5, i3)),
        joint(revolute(B -> P, axis = 3, angle = theta, speed = w, at = [0.0, 0.0, 0.0],
            to_child = [1.5, 0.0, 0.0])),
    )
}

fn pendulum_struct() -> syn::ItemStruct {
    syn::parse2(quote!(
        struct Pendulum {
            i3: f64,
        }
    ))
    .unwrap()
}

fn model() -> Model {
    let attr: Attribute = syn::parse2(pendulum_attr()).unwrap();
    let mut cx = Ctxt::new();
    let decls = declarations(&mut cx, &attr);
    let model = analyse(&mut cx, &pendulum_struct(), decls);
    cx.check().unwrap();
    model.unwrap()
}

#[test]
fn declare_reads_each_construct() {
    let attr: Attribute = syn::parse2(pendulum_attr()).unwrap();
    let mut cx = Ctxt::new();
    let d = declarations(&mut cx, &attr);
    cx.check().unwrap();
    assert!(matches!(d.reference, ReferenceDecl::Inertial));
    assert!(matches!(&d.root, Some(RootDecl::Fixed { body }) if body == "B"));
    let names: Vec<String> = d.bodies.iter().map(|b| b.name.to_string()).collect();
    assert_eq!(names, ["B", "P"]);
    assert_eq!(d.joints.len(), 1);
    assert!(matches!(d.joints[0].kind, JointKindDecl::Revolute { .. }));
    assert_eq!(d.joints[0].parent, "B");
    assert_eq!(d.joints[0].child, "P");
}

#[test]
fn analyse_resolves_names_and_orders_the_tree() {
    let m = model();
    assert_eq!(m.q_names, ["theta"]);
    assert_eq!(m.u_names, ["w"]);
    assert_eq!(
        m.params.iter().map(|p| p.to_string()).collect::<Vec<_>>(),
        ["i3"]
    );
    assert_eq!(m.order, [0, 1]);
    assert_eq!(m.parent_joint, [None, Some(0)]);
    assert!(m.unused_params.is_empty());
}

#[test]
fn derive_gives_the_pendulums_equations() {
    // Kane's equations of a pendulum about a fixed hinge: A = m l^2 + I33, and with a torque
    // M3 on P (in P's axes) and no other load, w = M3 (no gravity: the loads are inputs). The
    // center of mass accelerates only by the joint: with a force F on P, w = l F_2.
    let m = model();
    let eq = derive(&m).unwrap();
    let (mass, l, i3) = (2.0, 1.5, 0.5);
    let (theta, w) = (0.7, -0.3);
    let (f2, m3) = (0.25, 0.125);
    let mut ev = Evaluator::new(&eq.graph, |s| match s.kind {
        SymbolKind::Param => i3,
        SymbolKind::Coordinate => theta,
        SymbolKind::Speed => w,
        SymbolKind::Input => match s.index {
            // Body 1 (P): force components 6..9, torque 9..12.
            7 => f2,
            11 => m3,
            _ => 0.0,
        },
        SymbolKind::Time => 0.0,
        SymbolKind::Constant => m.constants[s.index as usize],
    });
    let a = ev.eval(eq.mass_matrix[0][0]);
    assert!((a - (mass * l * l + i3)).abs() < 1e-14, "A = {a}");
    let forcing = ev.eval(eq.forcing[0]);
    assert!((forcing - (m3 + l * f2)).abs() < 1e-14, "w = {forcing}");
    assert!((ev.eval(eq.udot[0]) - forcing / a).abs() < 1e-14);
    assert_eq!(ev.eval(eq.qdot[0]), w);
    // P's center of mass at l (cos theta, sin theta, 0) in the inertial frame.
    let p = eq.kinematics[1].position;
    let (x, y) = (ev.eval(p[0]), ev.eval(p[1]));
    assert!((x - l * theta.cos()).abs() < 1e-14 && (y - l * theta.sin()).abs() < 1e-14);
}

#[test]
fn generate_emits_the_trait_impls_without_allocation() {
    let m = model();
    let mut eq = derive(&m).unwrap();
    let code = generate(&m, &mut eq).tokens.to_string();
    for item in [
        "impl :: kane_runtime :: KaneModel < 1usize , 1usize , 2usize > for Pendulum",
        "impl :: kane_runtime :: ModelSizes for Pendulum",
        "impl :: core :: default :: Default for Pendulum",
        "const REFERENCE : :: kane_runtime :: ReferenceFrame = :: kane_runtime :: ReferenceFrame :: Inertial",
    ] {
        assert!(code.contains(item), "missing `{item}`");
    }
    // Token by token: `Vector3` is a static nalgebra type, `Vec` would be a heap one.
    let tokens: Vec<&str> = code.split_whitespace().collect();
    for heap in ["Vec", "Box", "vec", "String", "HashMap", "BTreeMap"] {
        assert!(!tokens.contains(&heap), "generated code names `{heap}`");
    }
}

#[test]
fn expand_keeps_the_struct_next_to_the_errors() {
    let out = crate::expand(
        quote!(
            root = fixed(B),
            body(B, mass = m, inertia = diag(1.0, 1.0, 1.0))
        ),
        quote!(
            struct Broken {
                x: f64,
            }
        ),
    )
    .to_string();
    assert!(out.contains("struct Broken"), "{out}");
    assert!(out.contains("compile_error"), "{out}");
    assert!(
        !out.contains("KaneModel"),
        "no impl for a broken model: {out}"
    );
}

/// Operation counts of `derivatives_prepared` and `constants` for a floating bus with one panel
/// on a hinge declared with `joint` (its keys after the ends).
fn hinge_operations(joint: &str) -> crate::codegen::Operations {
    let attr = format!(
        "root = floating(B, orientation = euler_parameters, angular = [u1, u2, u3], linear = [u5, u6, u7]),
         body(B, mass = 10.0, inertia = diag(1.0, 2.0, 3.0)),
         body(P, mass = 2.0, inertia = diag(0.1, 0.5, 0.4)),
         joint(revolute(B -> P, angle = theta, speed = w, at = [0.0, 0.5, 0.0],
             to_child = [0.0, 1.0, 0.0], {joint}))"
    );
    let item = syn::parse_str("struct M { tilt: f64, k: f64 }").unwrap();
    let (model, mut eq) = crate::derive_model(attr.parse().unwrap(), &item).unwrap();
    generate(&model, &mut eq).operations
}

#[test]
fn literal_mountings_fold_and_parameter_angles_cost_their_sine_and_cosine() {
    let plain = hinge_operations("axis = 1");
    // Literal turns and a literal direction: folded to constants, no sine, cosine or square
    // root beyond the joint angle's, neither per evaluation nor once per model.
    let literal = hinge_operations(
        "axis = [1.0, 1.0, 0.0], frame = [rotate(3, deg(30)), rotate(1, 0.2)], child_frame = rotate(2, deg(90))",
    );
    assert_eq!(literal.derivatives.func, plain.derivatives.func);
    assert_eq!(literal.constants.func, plain.constants.func);
    // A parameter angle: its sine and cosine once per model, in the constants.
    let param = hinge_operations("axis = 1, frame = rotate(3, tilt)");
    assert_eq!(param.derivatives.func, plain.derivatives.func);
    assert_eq!(param.constants.func, plain.constants.func + 2);
    // A quarter turn folds to an exact permutation (its entries exact, as the analyse unit test
    // `literal_mountings_and_axes_fold_exactly_where_they_can` checks): no function either.
    let quarter = hinge_operations("axis = 1, frame = rotate(3, deg(90))");
    assert_eq!(quarter.derivatives.func, plain.derivatives.func);
    assert_eq!(quarter.constants.func, plain.constants.func);
    // A spring and a damper are a handful of operations in the forcing (and its factoring).
    let sprung = hinge_operations("axis = 1, spring = k, damper = 0.5").derivatives;
    let plain = plain.derivatives;
    assert!(
        sprung.total() > plain.total() && sprung.total() <= plain.total() + 12,
        "{sprung} vs {plain}"
    );
}
