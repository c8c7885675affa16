//! Printers (plain text and LaTeX) and operation counts.
//!
//! Leaves (numbers and symbols) print inline; with [`Graph::listing`] every other live node is
//! one numbered line `tN = ...`, which is exactly the straight-line code that is generated.

use std::fmt::Write;

use super::{Graph, Id, Node, Rational};

/// Floating-point operations of straight-line code, counted as the generated code performs them.
#[derive(Clone, Copy, Default, Debug, PartialEq, Eq)]
pub struct OpCounts {
    /// Additions and subtractions (one fewer than the operands of each sum).
    pub add: usize,
    /// Multiplications, including those by coefficients and those that form integer powers.
    pub mul: usize,
    /// Divisions: one reciprocal per base that appears with a negative power.
    pub div: usize,
    /// sin, cos and sqrt calls.
    pub func: usize,
}

impl OpCounts {
    /// All operations: `add + mul + div + func`.
    pub fn total(&self) -> usize {
        self.add + self.mul + self.div + self.func
    }
}

impl std::fmt::Display for OpCounts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} operations ({} add/sub, {} mul, {} div, {} sin/cos/sqrt)",
            self.total(),
            self.add,
            self.mul,
            self.div,
            self.func
        )
    }
}

/// The terms of a sum that share one coefficient magnitude, computed as
/// `magnitude * (±t1 ± t2 ...)`: one multiplication per group instead of one per term.
pub struct TermGroup {
    /// The coefficients' common magnitude (positive).
    pub magnitude: Rational,
    /// The terms, each with its sign (true: subtracted) relative to the group's first term,
    /// which carries the group's own sign in `negative`.
    pub terms: Vec<(Id, bool)>,
    /// Whether the group's first term is subtracted.
    pub negative: bool,
}

/// A sum's terms grouped by coefficient magnitude, in order of first appearance.
pub fn term_groups(terms: &[(Id, Rational)]) -> Vec<TermGroup> {
    let mut groups: Vec<TermGroup> = Vec::new();
    for &(t, c) in terms {
        let magnitude = c.abs();
        match groups.iter_mut().find(|g| g.magnitude == magnitude) {
            Some(g) => {
                let relative = c.is_negative() != g.negative;
                g.terms.push((t, relative));
            }
            None => groups.push(TermGroup {
                magnitude,
                terms: vec![(t, false)],
                negative: c.is_negative(),
            }),
        }
    }
    groups
}

/// Precedence levels for parenthesisation.
const SUM: u8 = 1;
const PRODUCT: u8 = 2;
const ATOM: u8 = 3;

impl Graph {
    fn is_leaf(&self, id: Id) -> bool {
        matches!(self.node(id), Node::Num(_) | Node::Sym(_))
    }

    /// The operations one node costs in generated code.
    pub fn node_ops(&self, id: Id) -> OpCounts {
        let mut ops = OpCounts::default();
        match self.node(id) {
            Node::Num(_) | Node::Sym(_) => {}
            Node::Add { terms, constant } => {
                ops.add = terms.len() - 1 + usize::from(!constant.is_zero());
                ops.mul = term_groups(terms)
                    .iter()
                    .filter(|g| !g.magnitude.is_one())
                    .count();
            }
            Node::Mul(factors) => {
                // Negative powers multiply by a reciprocal computed once per base (see
                // `reciprocal_bases`), so a product costs only multiplications.
                let n: i32 = factors.iter().map(|f| f.1.abs()).sum();
                ops.mul = (n - 1) as usize;
            }
            Node::Sin(_) | Node::Cos(_) | Node::Sqrt(_) => ops.func = 1,
        }
        ops
    }

    /// For each node, whether some live product divides by it: the generated code computes
    /// its reciprocal once (`let rN = 1.0 / tN;`) and multiplies by that.
    pub fn reciprocal_bases(&self, live: &[bool]) -> Vec<bool> {
        let mut recip = vec![false; self.len()];
        for (i, _) in live.iter().enumerate().filter(|(_, &l)| l) {
            if let Node::Mul(factors) = self.node(Id(i as u32)) {
                for &(f, p) in factors.iter() {
                    if p < 0 {
                        recip[f.index()] = true;
                    }
                }
            }
        }
        recip
    }

    /// Operation count of the straight-line code that evaluates all of `roots`.
    pub fn op_counts(&self, roots: &[Id]) -> OpCounts {
        let live = self.live(roots);
        let mut total = OpCounts::default();
        for (i, _) in live.iter().enumerate().filter(|(_, &l)| l) {
            let ops = self.node_ops(Id(i as u32));
            total.add += ops.add;
            total.mul += ops.mul;
            total.func += ops.func;
        }
        total.div = self.reciprocal_bases(&live).iter().filter(|&&r| r).count();
        total
    }

    /// Plain text of one node, children shown by `child`.
    fn node_text(&self, id: Id, child: &dyn Fn(Id, u8) -> String) -> String {
        match self.node(id) {
            Node::Num(r) => r.to_string(),
            Node::Sym(s) => self.symbol_name(*s).to_string(),
            Node::Add { terms, constant } => {
                let mut out = String::new();
                for (k, group) in term_groups(terms).iter().enumerate() {
                    let unit = group.magnitude.is_one();
                    let inner = |first: bool, t: Id, minus: bool| {
                        let body = child(
                            t,
                            if unit || group.terms.len() == 1 {
                                PRODUCT
                            } else {
                                SUM
                            },
                        );
                        match (first, minus) {
                            (true, false) => body,
                            (true, true) => format!("-{body}"),
                            (false, m) => format!(" {} {body}", if m { "-" } else { "+" }),
                        }
                    };
                    let sign = if group.negative { "-" } else { "+" };
                    if k == 0 {
                        if group.negative {
                            out.push('-');
                        }
                    } else {
                        let _ = write!(out, " {sign} ");
                    }
                    if unit {
                        // Unit coefficients are not factored: each term keeps its own sign.
                        for (i, &(t, minus)) in group.terms.iter().enumerate() {
                            out.push_str(&inner(i == 0, t, i > 0 && minus != group.negative));
                        }
                    } else if group.terms.len() == 1 {
                        let _ = write!(
                            out,
                            "{}*{}",
                            rational_text(group.magnitude),
                            inner(true, group.terms[0].0, false)
                        );
                    } else {
                        let body: String = group
                            .terms
                            .iter()
                            .enumerate()
                            .map(|(i, &(t, minus))| inner(i == 0, t, minus))
                            .collect();
                        let _ = write!(out, "{}*({body})", rational_text(group.magnitude));
                    }
                }
                if !constant.is_zero() {
                    let sign = if constant.is_negative() { "-" } else { "+" };
                    let _ = write!(out, " {sign} {}", rational_text(constant.abs()));
                }
                out
            }
            Node::Mul(factors) => {
                let power = |f: Id, p: i32| {
                    if p.abs() == 1 {
                        child(f, ATOM)
                    } else {
                        format!("{}^{}", child(f, ATOM), p.abs())
                    }
                };
                let up: Vec<String> = factors
                    .iter()
                    .filter(|f| f.1 > 0)
                    .map(|&(f, p)| power(f, p))
                    .collect();
                let down: Vec<String> = factors
                    .iter()
                    .filter(|f| f.1 < 0)
                    .map(|&(f, p)| power(f, p))
                    .collect();
                let num = if up.is_empty() {
                    "1".to_string()
                } else {
                    up.join("*")
                };
                match down.len() {
                    0 => num,
                    1 => format!("{num}/{}", down[0]),
                    _ => format!("{num}/({})", down.join("*")),
                }
            }
            Node::Sin(x) => format!("sin({})", child(*x, 0)),
            Node::Cos(x) => format!("cos({})", child(*x, 0)),
            Node::Sqrt(x) => format!("sqrt({})", child(*x, 0)),
        }
    }

    fn precedence(&self, id: Id) -> u8 {
        match self.node(id) {
            Node::Add { .. } => SUM,
            Node::Mul(_) => PRODUCT,
            Node::Num(r) if !r.is_integer() || r.is_negative() => PRODUCT,
            _ => ATOM,
        }
    }

    /// The whole expression as one line of text (shared subexpressions are repeated).
    pub fn to_text(&self, id: Id) -> String {
        self.node_text(id, &|c, outer| {
            let inner = self.to_text(c);
            if self.precedence(c) < outer {
                format!("({inner})")
            } else {
                inner
            }
        })
    }

    /// The expression in LaTeX (shared subexpressions are repeated).
    pub fn to_latex(&self, id: Id) -> String {
        let wrap = |c: Id, outer: u8| {
            let inner = self.to_latex(c);
            if self.precedence(c) < outer {
                format!("\\left({inner}\\right)")
            } else {
                inner
            }
        };
        match self.node(id) {
            Node::Num(r) if r.is_integer() => r.to_string(),
            Node::Num(r) => format!(
                "{}\\frac{{{}}}{{{}}}",
                if r.is_negative() { "-" } else { "" },
                r.num().abs(),
                r.den()
            ),
            Node::Sym(s) => latex_name(self.symbol_name(*s)),
            Node::Add { terms, constant } => {
                let mut out = String::new();
                for (k, &(t, c)) in terms.iter().enumerate() {
                    if k > 0 || c.is_negative() {
                        out.push_str(if c.is_negative() { " - " } else { " + " });
                    }
                    let body = wrap(t, PRODUCT);
                    if c.abs().is_one() {
                        out.push_str(&body);
                    } else {
                        let _ = write!(out, "{} {}", self.latex_rational(c.abs()), body);
                    }
                }
                if !constant.is_zero() {
                    out.push_str(if constant.is_negative() { " - " } else { " + " });
                    out.push_str(&self.latex_rational(constant.abs()));
                }
                out.trim_start_matches(" + ").trim_start().to_string()
            }
            Node::Mul(factors) => {
                let part = |sel: &dyn Fn(i32) -> bool| -> Vec<String> {
                    factors
                        .iter()
                        .filter(|f| sel(f.1))
                        .map(|&(f, p)| {
                            if p.abs() == 1 {
                                wrap(f, PRODUCT)
                            } else {
                                format!("{}^{{{}}}", wrap(f, ATOM), p.abs())
                            }
                        })
                        .collect()
                };
                let up = part(&|p| p > 0);
                let down = part(&|p| p < 0);
                let num = if up.is_empty() {
                    "1".to_string()
                } else {
                    up.join(" ")
                };
                if down.is_empty() {
                    num
                } else {
                    format!("\\frac{{{num}}}{{{}}}", down.join(" "))
                }
            }
            Node::Sin(x) => format!("\\sin{{\\left({}\\right)}}", self.to_latex(*x)),
            Node::Cos(x) => format!("\\cos{{\\left({}\\right)}}", self.to_latex(*x)),
            Node::Sqrt(x) => format!("\\sqrt{{{}}}", self.to_latex(*x)),
        }
    }

    fn latex_rational(&self, r: Rational) -> String {
        if r.is_integer() {
            r.to_string()
        } else {
            format!("\\frac{{{}}}{{{}}}", r.num(), r.den())
        }
    }

    /// Straight-line listing of named outputs: one `tN = ...` line per live interior node, in
    /// evaluation order, then one `name = ...` line per output.
    pub fn listing(&self, outputs: &[(String, Id)]) -> String {
        let roots: Vec<Id> = outputs.iter().map(|o| o.1).collect();
        let live = self.live(&roots);
        let name = |id: Id| -> String {
            if self.is_leaf(id) {
                self.node_text(id, &|_, _| unreachable!("leaves have no children"))
            } else {
                format!("t{}", id.0)
            }
        };
        let child = |c: Id, outer: u8| {
            let text = name(c);
            if self.is_leaf(c) && self.precedence(c) < outer {
                format!("({text})")
            } else {
                text
            }
        };
        let mut out = String::new();
        for (i, _) in live.iter().enumerate().filter(|(_, &l)| l) {
            let id = Id(i as u32);
            if !self.is_leaf(id) {
                let _ = writeln!(out, "t{} = {}", id.0, self.node_text(id, &child));
            }
        }
        for (label, id) in outputs {
            let _ = writeln!(out, "{label} = {}", name(*id));
        }
        out
    }
}

fn rational_text(r: Rational) -> String {
    if r.is_integer() {
        r.to_string()
    } else {
        format!("({r})")
    }
}

fn latex_name(name: &str) -> String {
    match name.split_once('_') {
        Some((head, tail)) => format!("{head}_{{{tail}}}"),
        None => match name.find(|c: char| c.is_ascii_digit()) {
            Some(i) if i > 0 => format!("{}_{{{}}}", &name[..i], &name[i..]),
            _ => name.to_string(),
        },
    }
}
