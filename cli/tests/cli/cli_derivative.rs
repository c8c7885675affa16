//! `kane derivative` end to end: good requests answer JSON, every malformed request of
//! docs/MODEL.md §6 is a clear error on stderr with exit code 1 (never a panic, exit 101).

use std::io::Write;
use std::process::{Command, Stdio};

fn run(input: &str) -> (i32, String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_kane"))
        .arg("derivative")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("kane runs");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

const TWO_BODY: &str = r#"{"model": "two_body",
  "params": {"m_b": 100, "m_r": 100, "ib1": 833.6, "ib2": 833.6, "ib3": 0.5, "ir1": 833.6, "ir2": 833.6, "ir3": 0.5,
             "s1": 0, "s2": 0, "s3": 5, "j1": 0.01, "j2": 0, "j3": 5},
  "t": 1000.0, "reference": [0.8234, 0, 0.02, 0, 0.13, 0],
  "q": [0.1, 0.2, 0.3, 0.9273618495495704, 0.3, 10, -5, 2],
  "u": [0.001, -0.002, 0.003, 0.1, 0.01, 0.02, -0.01],
  "environment": {"gravity_gradient": true, "sail": {"ac": 0.01, "reference": {"ac": 0.01}}}}"#;

#[test]
fn answers_a_good_request() {
    let (code, out, err) = run(TWO_BODY);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["qdot"].as_array().unwrap().len(), 8);
    assert_eq!(v["udot"].as_array().unwrap().len(), 7);
    assert_eq!(v["mass_matrix"].as_array().unwrap().len(), 7);
    assert_eq!(v["forcing"].as_array().unwrap().len(), 7);
}

fn edit(from: &str, to: &str) -> String {
    assert!(TWO_BODY.contains(from), "{from}");
    TWO_BODY.replacen(from, to, 1)
}

#[test]
fn rejects_every_malformed_request_with_a_clear_message() {
    let cases: Vec<(String, &str)> = vec![
        ("not json".into(), "not valid JSON"),
        (
            edit("\"two_body\"", "\"three_body\""),
            "unknown model `three_body`",
        ),
        (edit("\"m_b\": 100, ", ""), "missing parameter `m_b`"),
        (
            edit("\"j3\": 5", "\"j3\": 5, \"j4\": 1"),
            "no parameter `j4`",
        ),
        (
            edit("\"t\": 1000.0", "\"t\": 1000.0, \"dt\": 1"),
            "unknown field `dt`",
        ),
        (
            edit(
                "\"gravity_gradient\": true",
                "\"gravity_gradient\": true, \"drag\": 1",
            ),
            "unknown field `drag`",
        ),
        (
            edit(
                "[0.8234, 0, 0.02, 0, 0.13, 0]",
                "[0.8234, 0, 0.02, 0, 0.13]",
            ),
            "key `reference`: must have 6 numbers, found 5",
        ),
        (
            edit("0.3, 10, -5, 2]", "0.3, 10, -5]"),
            "key `q`: must have 8 numbers, found 7",
        ),
        (
            edit("-0.01]", "-0.01, 0]"),
            "key `u`: must have 7 numbers, found 8",
        ),
        (edit("\"t\": 1000.0", "\"t\": 1e999"), "not valid JSON"),
        (
            edit("\"m_r\": 100", "\"m_r\": 0"),
            "mass of body R must be positive",
        ),
        (
            edit("\"m_b\": 100", "\"m_b\": -3"),
            "mass of body B must be positive",
        ),
        (edit("\"ib3\": 0.5", "\"ib3\": 2000"), "triangle inequality"),
        (
            edit("0.9273618495495704", "0.95"),
            "Euler parameters are not unit",
        ),
        (edit("\"s1\": 0", "\"s1\": \"zero\""), "not valid JSON"),
        (
            edit("\"t\": 1000.0", "\"t\": \"0\""),
            "key `t`: invalid type: string",
        ),
        (
            edit("\"model\": \"two_body\",", ""),
            "missing field `model`",
        ),
    ];
    for (input, expect) in cases {
        let (code, out, err) = run(&input);
        assert_eq!(code, 1, "exit code for {expect}: stderr {err}");
        assert!(out.is_empty(), "nothing on stdout for {expect}");
        assert!(err.contains(expect), "stderr for {expect:?}: {err}");
    }
}

#[test]
fn answers_the_jacobian_when_asked() {
    // d(q', u')/d(q, u) against 4th-order central differences of the program's own q' and u'
    // (loads included, reference fixed). The step is at most 1e-7 of each coordinate's scale,
    // so the perturbed Euler parameters stay within the request's 1e-6 unit-norm check.
    // Truncation (h^4) is negligible, but u' is a small difference of larger terms, so the
    // differences carry rounding noise, measured as the spread between steps h and h/4: the
    // bound is 1e-5 of the entry plus 10 times that spread, plus 1e-10 of the row's largest
    // entry: the spread can miss the rounding of an entry far below its row (d u2'/d e4 here,
    // 1e-8 of its row, whose differences at these steps are off by 2e-3 of it, 2e-11 of the
    // row; with steps of 1e-5, which the unit-norm check does not allow here, the Jacobian
    // agrees with them to 1.4e-5 of the entry). A 1e-4 error in any block fails it.
    use kane_cli::derivative::{derivative, Request};
    let registry = kane_cli::Registry::builtin();
    // Gravity and gravity gradient: smooth. (The two-sided sail's force is only once
    // differentiable where a sail is edge-on, which spoils high-order differences near it; the
    // runtime's own tests cover the sail's Jacobian away from that.)
    let mut request: Request = serde_json::from_str(&edit(
        ", \"sail\": {\"ac\": 0.01, \"reference\": {\"ac\": 0.01}}",
        "",
    ))
    .unwrap();
    request.jacobian = true;
    let base = derivative(&registry, &request).unwrap();
    let jac = base.jacobian.clone().unwrap();
    let (nq, nu) = (request.q.len(), request.u.len());
    assert_eq!(jac.len(), nq + nu);
    assert!(jac.iter().all(|r| r.len() == nq + nu));
    let x0: Vec<f64> = request.q.iter().chain(&request.u).copied().collect();
    let eval = |x: &[f64]| {
        let mut r = request.clone();
        r.jacobian = false;
        r.q = x[..nq].to_vec();
        r.u = x[nq..].to_vec();
        let resp = derivative(&registry, &r).unwrap();
        [resp.qdot, resp.udot].concat()
    };
    for col in 0..nq + nu {
        // 4th-order central differences at steps h and h/4.
        let fd = |h: f64| {
            let at = |k: f64| {
                let mut x = x0.clone();
                x[col] += k * h;
                eval(&x)
            };
            let (p1, m1, p2, m2) = (at(1.0), at(-1.0), at(2.0), at(-2.0));
            (0..nq + nu)
                .map(|r| (8.0 * (p1[r] - m1[r]) - (p2[r] - m2[r])) / (12.0 * h))
                .collect::<Vec<f64>>()
        };
        let h = 1e-7 * x0[col].abs().max(1.0);
        let (coarse, fine) = (fd(h), fd(h / 4.0));
        for row in 0..nq + nu {
            let scale = jac[row].iter().fold(0.0f64, |m, x| m.max(x.abs()));
            // The two differences disagree by their rounding noise (truncation is ~h^4).
            let noise = (coarse[row] - fine[row]).abs();
            let err = (coarse[row] - jac[row][col]).abs();
            assert!(
                err <= 1e-5 * jac[row][col].abs() + 1e-10 * scale + 10.0 * noise,
                "d row {row} / d col {col}: {} vs {} (row scale {scale:e}, noise {noise:e})",
                jac[row][col],
                coarse[row]
            );
        }
    }
    // Without the flag the answer has no jacobian key.
    let (code, out, _) = run(TWO_BODY);
    assert_eq!(code, 0);
    assert!(!out.contains("jacobian"));
}

/// The reaction-wheel spacecraft with its wheels at B* (d = 0), aligned with `a` and at rest
/// in inertial space (omega^{ab} = -Omega a3), the wheels at rest relative to the bus.
fn wheels_request(actuators: &str) -> String {
    format!(
        r#"{{"model": "reaction_wheels",
  "params": {{"m_b": 200, "ib1": 40, "ib2": 55, "ib3": 70, "m_w": 3, "j_axial": 0.05,
             "j_transverse": 0.03, "d": 0}},
  "t": 0, "reference": [0.8234, 0, 0.02, 0, 0.13, 0],
  "q": [0, 0, 0, 1, 0, 0, 0, 0, 0, 0],
  "u": [0, 0, -2.6616995272150692e-6, 0, 0, 0, 0, 0, 0],
  "environment": {{"gravity_gradient": false}}{actuators}}}"#
    )
}

#[test]
fn a_request_sets_the_actuator_inputs() {
    let udot = |actuators: &str| -> Vec<f64> {
        let (code, out, err) = run(&wheels_request(actuators));
        assert_eq!(code, 0, "{err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        let udot = v["udot"].as_array().unwrap();
        udot.iter().map(|x| x.as_f64().unwrap()).collect()
    };
    let (idle, driven) = (udot(""), udot(r#", "actuators": [0, 0, 0.05]"#));
    // u' is linear in the inputs: 0.05 N m on W3 turns the bus (with W1 and W2, each
    // j_transverse about b3) by -m / (ib3 + 2 j_transverse) and W3 by m / j_axial inertially,
    // w3' being W3's rate relative to the bus.
    let (bus, wheel) = (-0.05 / 70.06, 0.05 / 0.05);
    let (du3, dw3) = (driven[2] - idle[2], driven[5] - idle[5]);
    assert!((du3 - bus).abs() < 1e-15, "{du3:e}");
    assert!((du3 + dw3 - wheel).abs() < 1e-12, "{dw3:e}");
    for k in [0, 1, 3, 4, 6, 7, 8] {
        assert!((driven[k] - idle[k]).abs() < 1e-15, "u'[{k}]");
    }
    let (code, _, err) = run(&wheels_request(r#", "actuators": [0.05]"#));
    assert_eq!(code, 1);
    assert!(
        err.contains("key `actuators`: must have 3 numbers, found 1"),
        "{err}"
    );
}
