//! Stage 1 of the macro: the generic syntax of `#[kane_model(...)]` arguments.
//!
//! The attribute is a comma-separated list of arguments; each argument is `key = term` or a
//! positional `term`. A term is an identifier, a number (optionally negative), a list
//! `[t, t, ...]`, a call `name(args)` or an arrow `A -> B`. Meaning is given to these in
//! [`super::declare`], one construct at a time.

use proc_macro2::Span;
use syn::parse::{Parse, ParseStream};
use syn::punctuated::Punctuated;
use syn::{bracketed, parenthesized, Ident, Token};

use crate::expr::Rational;

/// A term of the attribute language.
#[derive(Clone, Debug)]
pub enum Term {
    /// A bare identifier: a parameter, body, coordinate or speed name, or a keyword such as
    /// `inertial` or `euler_parameters`.
    Ident(Ident),
    /// A numeric literal, optionally negative (`3`, `0.5`, `-1.5e-2`, an `f64` suffix allowed).
    Number {
        /// The literal's exact value, sign included.
        value: Rational,
        /// Where it is written, the minus sign included.
        span: Span,
    },
    /// A bracketed list `[t, t, ...]`, e.g. `at = [s1, s2, s3]`.
    List {
        /// The span of the brackets and their contents.
        span: Span,
        /// The terms between the brackets.
        items: Vec<Term>,
    },
    /// A call `name(args)`, e.g. `body(B, ..)`, `rotating(axis = 3, rate = omega)`, `diag(..)`.
    Call {
        /// The name before the parentheses.
        name: Ident,
        /// The arguments inside them.
        args: Vec<Arg>,
    },
    /// An arrow `A -> B`: the parent and child bodies of a joint.
    Arrow {
        /// `A`, the parent body.
        from: Ident,
        /// `B`, the child body.
        to: Ident,
    },
}

/// `key = value` or a positional `value`.
#[derive(Clone, Debug)]
pub struct Arg {
    /// The `key` of `key = value`; `None` for a positional argument.
    pub key: Option<Ident>,
    /// The value.
    pub value: Term,
}

/// The whole attribute: its arguments.
pub struct Attribute {
    /// The top-level arguments in order: `reference = ..`, `root = ..`, `body(..)`,
    /// `joint(..)`.
    pub args: Vec<Arg>,
}

impl Term {
    /// Where the term is written, for errors (an arrow spans both names where the compiler
    /// allows it).
    pub fn span(&self) -> Span {
        match self {
            Term::Ident(i) => i.span(),
            Term::Number { span, .. } | Term::List { span, .. } => *span,
            Term::Call { name, .. } => name.span(),
            Term::Arrow { from, to } => from.span().join(to.span()).unwrap_or(from.span()),
        }
    }

    /// A short description for error messages.
    pub fn describe(&self) -> &'static str {
        match self {
            Term::Ident(_) => "a name",
            Term::Number { .. } => "a number",
            Term::List { .. } => "a list",
            Term::Call { .. } => "a call",
            Term::Arrow { .. } => "an arrow",
        }
    }
}

impl Arg {
    /// Where the argument is written, for errors: its key, or its value when it has none.
    pub fn span(&self) -> Span {
        self.key.as_ref().map_or(self.value.span(), Ident::span)
    }
}

fn parse_args(input: ParseStream) -> syn::Result<Vec<Arg>> {
    let args = Punctuated::<Arg, Token![,]>::parse_terminated(input)?;
    Ok(args.into_iter().collect())
}

impl Parse for Attribute {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        Ok(Attribute {
            args: parse_args(input)?,
        })
    }
}

impl Parse for Arg {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        if input.peek(Ident) && input.peek2(Token![=]) && !input.peek2(Token![=>]) {
            let key: Ident = input.parse()?;
            input.parse::<Token![=]>()?;
            Ok(Arg {
                key: Some(key),
                value: input.parse()?,
            })
        } else {
            Ok(Arg {
                key: None,
                value: input.parse()?,
            })
        }
    }
}

fn parse_number(input: ParseStream, negative: bool, minus: Option<Span>) -> syn::Result<Term> {
    let lit: syn::Lit = input.parse()?;
    if let (syn::Lit::Bool(b), false) = (&lit, negative) {
        // `true` / `false` (switches such as `jacobian = false`) read as names.
        return Ok(Term::Ident(Ident::new(
            if b.value { "true" } else { "false" },
            b.span,
        )));
    }
    let (digits, span) = match &lit {
        syn::Lit::Int(i) if i.suffix().is_empty() || i.suffix() == "f64" => {
            (i.base10_digits().to_string(), i.span())
        }
        syn::Lit::Float(f) if f.suffix().is_empty() || f.suffix() == "f64" => {
            (f.base10_digits().to_string(), f.span())
        }
        other => return Err(syn::Error::new_spanned(other, "expected a number")),
    };
    let value = Rational::parse_decimal(&digits).ok_or_else(|| {
        syn::Error::new(span, "number is too large or too precise to keep exactly")
    })?;
    let span = minus.and_then(|m| m.join(span)).unwrap_or(span);
    Ok(Term::Number {
        value: if negative { value.neg() } else { value },
        span,
    })
}

impl Parse for Term {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        if input.peek(syn::token::Bracket) {
            let content;
            let bracket = bracketed!(content in input);
            let items = Punctuated::<Term, Token![,]>::parse_terminated(&content)?;
            return Ok(Term::List {
                span: bracket.span.join(),
                items: items.into_iter().collect(),
            });
        }
        if input.peek(Token![-]) && !input.peek(Token![->]) {
            let minus: Token![-] = input.parse()?;
            return parse_number(input, true, Some(minus.span));
        }
        if input.peek(syn::Lit) {
            return parse_number(input, false, None);
        }
        let name: Ident = input.call(syn::ext::IdentExt::parse_any)?;
        if input.peek(syn::token::Paren) {
            let content;
            parenthesized!(content in input);
            return Ok(Term::Call {
                name,
                args: parse_args(&content)?,
            });
        }
        if input.peek(Token![->]) {
            input.parse::<Token![->]>()?;
            let to: Ident = input.parse()?;
            return Ok(Term::Arrow { from: name, to });
        }
        Ok(Term::Ident(name))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_issue_example() {
        let attr: Attribute = syn::parse_str(
            "reference = rotating(axis = 3, rate = omega),
             root = floating(B, orientation = euler_parameters, angular = [u1, u2, u3], linear = [u5, u6, u7]),
             body(B, mass = m_b, inertia = diag(ib1, ib2, ib3)),
             joint(revolute(B -> R, axis = 3, angle = beta, speed = u4, at = [0.0, -1.5e-2, s3], to_child = [j1, j2, j3])),",
        )
        .unwrap();
        assert_eq!(attr.args.len(), 4);
        assert_eq!(attr.args[0].key.as_ref().unwrap(), "reference");
        let Term::Call { name, args } = &attr.args[3].value else {
            panic!()
        };
        assert_eq!(name, "joint");
        let Term::Call { args, .. } = &args[0].value else {
            panic!()
        };
        assert!(matches!(&args[0].value, Term::Arrow { from, to } if from == "B" && to == "R"));
        let Term::List { items, .. } = &args[4].value else {
            panic!()
        };
        assert!(matches!(items[1], Term::Number { value, .. } if value == Rational::new(-3, 200)));
    }

    #[test]
    fn rejects_non_numeric_literals() {
        assert!(syn::parse_str::<Attribute>("body(B, mass = \"heavy\")").is_err());
    }
}
