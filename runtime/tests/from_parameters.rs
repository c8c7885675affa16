//! The generated `from_parameters` constructor: every parameter by name, errors naming every
//! unknown and missing one.

use std::collections::BTreeMap;

use kane_runtime::{kane_model, KaneModel, ParameterError};

#[kane_model(
    root = floating(B, orientation = euler_parameters, angular = [u1, u2, u3], linear = [u5, u6, u7]),
    body(B, mass = m, inertia = diag(i1, i2, i3)),
)]
#[derive(Debug, PartialEq)]
struct Rigid {
    m: f64,
    i1: f64,
    i2: f64,
    i3: f64,
    #[kane(skip)]
    label: String,
}

fn map(entries: &[(&str, f64)]) -> BTreeMap<String, f64> {
    entries.iter().map(|(k, v)| (k.to_string(), *v)).collect()
}

#[test]
fn sets_every_parameter_by_name() {
    let model = Rigid::from_parameters(&map(&[
        ("m", 100.0),
        ("i1", 7.0),
        ("i2", 11.0),
        ("i3", 12.0),
    ]))
    .unwrap();
    assert_eq!(
        model,
        Rigid {
            m: 100.0,
            i1: 7.0,
            i2: 11.0,
            i3: 12.0,
            label: String::new(),
        }
    );
    assert_eq!(model.parameter("i2"), Some(11.0));
}

#[test]
fn names_every_unknown_and_missing_parameter() {
    let err = Rigid::from_parameters(&map(&[
        ("m", 1.0),
        ("i4", 2.0),
        ("label", 3.0),
        ("i1", 1.0),
    ]))
    .unwrap_err();
    assert_eq!(
        err,
        ParameterError {
            model: "Rigid",
            unknown: vec!["i4".into(), "label".into()],
            missing: vec!["i2".into(), "i3".into()],
        }
    );
    assert_eq!(
        err.to_string(),
        "parameters of `Rigid`: unknown `i4`, `label`; missing `i2`, `i3`"
    );
    let err = Rigid::from_parameters(&BTreeMap::new()).unwrap_err();
    assert_eq!(
        err.to_string(),
        "parameters of `Rigid`: missing `m`, `i1`, `i2`, `i3`"
    );
}

#[kane_model(
    root = fixed(B),
    body(B, mass = 1.0, inertia = diag(1.0, 2.0, 3.0)),
)]
#[derive(Debug)]
struct NoParameters {}

#[test]
fn a_model_without_parameters_takes_an_empty_map() {
    assert!(NoParameters::from_parameters(&BTreeMap::new()).is_ok());
    let err = NoParameters::from_parameters(&map(&[("m", 1.0)])).unwrap_err();
    assert_eq!(err.unknown, ["m"]);
    assert!(err.missing.is_empty());
}
