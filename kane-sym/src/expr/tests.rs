//! Table-driven tests of the algebra, written as s-expressions in the style of egg's tests.
//! Symbols named `q*` are coordinates, `u*` speeds, `t` time, anything else a parameter.
//! Because every node is interned in canonical form, "equal" means "the same id".

use std::collections::HashMap;

use super::*;

fn symbol_of(name: &str) -> Symbol {
    let kind = match name.as_bytes()[0] {
        b'q' => SymbolKind::Coordinate,
        b'u' => SymbolKind::Speed,
        b't' if name == "t" => SymbolKind::Time,
        _ => SymbolKind::Param,
    };
    // A stable index per name: its bytes folded, good enough for a handful of test names.
    let index = name
        .bytes()
        .fold(7u32, |h, b| h.wrapping_mul(31).wrapping_add(b as u32));
    Symbol { kind, index }
}

fn tokens(text: &str) -> Vec<String> {
    text.replace('(', " ( ")
        .replace(')', " ) ")
        .split_whitespace()
        .map(str::to_string)
        .collect()
}

fn parse(g: &mut Graph, text: &str) -> Id {
    let toks = tokens(text);
    let mut pos = 0;
    let id = parse_at(g, &toks, &mut pos);
    assert_eq!(pos, toks.len(), "trailing input in {text}");
    id
}

fn parse_at(g: &mut Graph, toks: &[String], pos: &mut usize) -> Id {
    let tok = toks[*pos].clone();
    *pos += 1;
    if tok != "(" {
        let (negative, digits) = match tok.strip_prefix('-') {
            Some(rest) => (true, rest),
            None => (false, tok.as_str()),
        };
        if let Some(r) = Rational::parse_decimal(digits) {
            return g.num(if negative { r.neg() } else { r });
        }
        return g.symbol(symbol_of(&tok), &tok);
    }
    let op = toks[*pos].clone();
    *pos += 1;
    let mut args = Vec::new();
    while toks[*pos] != ")" {
        if op == "^" && args.len() == 1 {
            args.push(Err(toks[*pos].parse::<i32>().unwrap()));
            *pos += 1;
        } else {
            args.push(Ok(parse_at(g, toks, pos)));
        }
    }
    *pos += 1;
    let a: Vec<Id> = args.iter().filter_map(|x| x.ok()).collect();
    match op.as_str() {
        "+" => g.sum(&a),
        "*" => {
            let f: Vec<(Id, i32)> = a.iter().map(|&x| (x, 1)).collect();
            g.product(&f)
        }
        "-" if a.len() == 1 => g.neg(a[0]),
        "-" => g.sub(a[0], a[1]),
        "/" => g.div(a[0], a[1]),
        "^" => g.powi(a[0], args[1].unwrap_err()),
        "sin" => g.sin(a[0]),
        "cos" => g.cos(a[0]),
        "sqrt" => g.sqrt(a[0]),
        "d" => {
            let Node::Sym(s) = g.node(a[0]).clone() else {
                panic!("d takes a symbol first")
            };
            g.diff(a[1], s)
        }
        other => panic!("unknown operator {other}"),
    }
}

macro_rules! table {
    ($name:ident, $( $input:expr => $want:expr ),+ $(,)?) => {
        #[test]
        fn $name() {
            for (input, want) in [$(($input, $want)),+] {
                let mut g = Graph::new();
                let got = parse(&mut g, input);
                let expected = parse(&mut g, want);
                assert_eq!(got, expected, "{input}: got {}, want {}", g.to_text(got), g.to_text(expected));
            }
        }
    };
}

table! { constants_fold,
    "(+ 1 2)" => "3",
    "(* 2 0.5)" => "1",
    "(/ 1 3)" => "(/ 2 6)",
    "(^ 2 -2)" => "0.25",
    "(sqrt 2.25)" => "1.5",
    "(sin 0)" => "0",
    "(cos 0)" => "1",
}

table! { zero_and_one_vanish,
    "(+ x 0)" => "x",
    "(* x 1)" => "x",
    "(* x 0)" => "0",
    "(* (+ x y) 0)" => "0",
    "(^ x 0)" => "1",
    "(^ x 1)" => "x",
    "(- x x)" => "0",
    "(/ x x)" => "1",
}

table! { like_terms_collect,
    "(+ x x)" => "(* 2 x)",
    "(+ (* x y) (* 2 y x))" => "(* 3 x y)",
    "(+ x (- x) y)" => "y",
    "(+ (+ x 1) (+ y 2) (- x))" => "(+ y 3)",
    "(* x x)" => "(^ x 2)",
    "(* (^ x 2) (^ x -3))" => "(/ 1 x)",
    "(* 2 x 3 y)" => "(* 6 (* x y))",
    "(- (- x))" => "x",
}

table! { ordering_is_canonical,
    "(+ x y)" => "(+ y x)",
    "(* x y z)" => "(* z (* y x))",
    "(+ (* 2 x) (* 3 y))" => "(+ (* 3 y) (* 2 x))",
}

table! { products_of_sums_stay_factored,
    // (x + y)(x + y) is kept as a square, never expanded into x^2 + 2xy + y^2.
    "(* (+ x y) (+ y x))" => "(^ (+ x y) 2)",
    "(* 2 (+ x y))" => "(+ (* 2 x) (* 2 y))",
    "(* z (+ x y) (/ 1 (+ x y)))" => "z",
}

table! { trig_symmetries,
    "(sin (- x))" => "(- (sin x))",
    "(cos (- x))" => "(cos x)",
    "(sin (* -2 x))" => "(- (sin (* 2 x)))",
}

table! { pythagorean_identity,
    "(+ (^ (cos q) 2) (^ (sin q) 2))" => "1",
    "(+ (* m (^ (cos q) 2)) (* (^ (sin q) 2) m) x)" => "(+ m x)",
    "(+ (* 3 (^ (cos q) 2) y) (* 3 y (^ (sin q) 2)))" => "(* 3 y)",
}

#[test]
fn pythagorean_identity_leaves_other_coefficients_and_arguments_alone() {
    // Comparing ids would prove nothing here (both sides intern to the same node whatever the
    // simplifier does): the values must survive, which a wrong collection would change (to 1,
    // or to 1 + sin^2 q with the wrong argument).
    let mut g = Graph::new();
    let (q, p) = (0.3f64, 1.1f64);
    for (text, want) in [
        (
            "(+ (^ (cos q) 2) (* 2 (^ (sin q) 2)))",
            q.cos().powi(2) + 2.0 * q.sin().powi(2),
        ),
        (
            "(+ (^ (cos q) 2) (^ (sin p) 2))",
            q.cos().powi(2) + p.sin().powi(2),
        ),
    ] {
        let id = parse(&mut g, text);
        let got = eval::Evaluator::new(&g, |s| if s == symbol_of("q") { q } else { p }).eval(id);
        assert!((got - want).abs() < 1e-15, "{text}: {got} vs {want}");
        assert_ne!(id, parse(&mut g, "1"), "{text}");
    }
}

table! { derivatives,
    "(d q (sin q))" => "(cos q)",
    "(d q (cos q))" => "(- (sin q))",
    "(d q (^ q 3))" => "(* 3 (^ q 2))",
    "(d q (/ 1 q))" => "(- (^ q -2))",
    "(d q (* a q))" => "a",
    "(d q (sqrt q))" => "(/ 0.5 (sqrt q))",
    "(d q (sin (* 2 q)))" => "(* 2 (cos (* 2 q)))",
    "(d q (* (sin q) (cos q)))" => "(- (^ (cos q) 2) (^ (sin q) 2))",
    "(d q (+ a b))" => "0",
    "(d u (* u (+ q u)))" => "(+ q (* 2 u))",
    "(d q (^ (+ q a) 2))" => "(* 2 (+ q a))",
}

#[test]
fn coefficient_of_u3_in_a_known_velocity() {
    // v = (l cos q) u1 + (m q) u3 + r sin q: coefficient of u3 is m q, of u1 l cos q.
    let mut g = Graph::new();
    let v = parse(&mut g, "(+ (* l (cos q) u1) (* m q u3) (* r (sin q)))");
    let speeds = [symbol_of("u1"), symbol_of("u2"), symbol_of("u3")];
    let (coef, rem) = g.linear_in(v, &speeds).unwrap();
    assert_eq!(coef[0], parse(&mut g, "(* l (cos q))"));
    assert_eq!(coef[1], parse(&mut g, "0"));
    assert_eq!(coef[2], parse(&mut g, "(* m q)"));
    assert_eq!(rem, parse(&mut g, "(* r (sin q))"));
}

#[test]
fn coefficient_of_nested_sum_is_exact() {
    // v = (a + u1) * b - u2 * (c + d u1 q / u1): linear after simplification (u1/u1 = 1).
    let mut g = Graph::new();
    let v = parse(&mut g, "(- (* (+ a u1) b) (* u2 (+ c (/ (* d u1 q) u1))))");
    let speeds = [symbol_of("u1"), symbol_of("u2")];
    let (coef, rem) = g.linear_in(v, &speeds).unwrap();
    assert_eq!(coef[0], parse(&mut g, "b"));
    assert_eq!(coef[1], parse(&mut g, "(- (+ c (* d q)))"));
    assert_eq!(rem, parse(&mut g, "(* a b)"));
}

#[test]
fn nonlinear_speed_is_rejected() {
    let mut g = Graph::new();
    let v = parse(&mut g, "(* u1 u2)");
    let err = g
        .linear_in(v, &[symbol_of("u1"), symbol_of("u2")])
        .unwrap_err();
    assert_eq!(err.speed, symbol_of("u1"));
}

#[test]
fn substitution_rebuilds_in_canonical_form() {
    let mut g = Graph::new();
    let e = parse(&mut g, "(+ (* x y) (sin y))");
    let zero = g.zero();
    let map: HashMap<Symbol, Id> = [(symbol_of("y"), zero)].into_iter().collect();
    assert_eq!(g.substitute(&[e], &map)[0], g.zero());
    let x = parse(&mut g, "x");
    let map: HashMap<Symbol, Id> = [(symbol_of("y"), x)].into_iter().collect();
    let want = parse(&mut g, "(+ (^ x 2) (sin x))");
    assert_eq!(g.substitute(&[e], &map)[0], want);
}

#[test]
fn time_derivative_uses_chain_rule() {
    // d/dt sin(q) with q' = u  ->  u cos q
    let mut g = Graph::new();
    let e = parse(&mut g, "(sin q)");
    let u = parse(&mut g, "u");
    let got = g.time_derivative(e, &[(symbol_of("q"), u)]);
    assert_eq!(got, parse(&mut g, "(* u (cos q))"));
}

#[test]
fn derivative_matches_finite_difference() {
    let mut g = Graph::new();
    let e = parse(&mut g, "(/ (* (sin q) (sqrt (+ q a))) (+ 1 (^ (cos q) 2)))");
    let d = g.diff(e, symbol_of("q"));
    let at = |qv: f64| move |s: Symbol| if s == symbol_of("q") { qv } else { 0.7 };
    let (q0, h) = (0.4, 1e-6);
    let fd = (Evaluator::new(&g, at(q0 + h)).eval(e) - Evaluator::new(&g, at(q0 - h)).eval(e))
        / (2.0 * h);
    let exact = Evaluator::new(&g, at(q0)).eval(d);
    // Central difference error ~ h^2 f''' ~ 1e-12; round-off ~ 1e-16/h = 1e-10.
    assert!((fd - exact).abs() < 1e-9, "fd {fd} exact {exact}");
}

#[test]
fn hash_consing_shares_subexpressions() {
    let mut g = Graph::new();
    let a = parse(&mut g, "(* (sin q) (+ x y))");
    let before = g.len();
    let b = parse(&mut g, "(* (+ y x) (sin q))");
    assert_eq!(a, b);
    assert_eq!(g.len(), before, "no new nodes for an equal expression");
}

#[test]
fn printers_and_counts() {
    let mut g = Graph::new();
    let e = parse(&mut g, "(+ (* 2 x (sin q)) (/ y (^ z 2)) -1)");
    assert_eq!(g.to_text(e), "2*x*sin(q) + y/z^2 - 1");
    assert_eq!(
        g.to_latex(e),
        "2 x \\sin{\\left(q\\right)} + \\frac{y}{z^{2}} - 1"
    );
    let ops = g.op_counts(&[e]);
    // add node: 2 adds + 1 coefficient mul; x*sin: 1 mul; y/z^2 = y*(1/z)*(1/z): 2 mul and
    // one reciprocal 1/z; sin: 1.
    assert_eq!(
        ops,
        OpCounts {
            add: 2,
            mul: 4,
            div: 1,
            func: 1
        }
    );
    let listing = g.listing(&[("out".to_string(), e)]);
    assert!(
        listing.ends_with(&format!("out = t{}\n", e.index())),
        "{listing}"
    );
}
