//! Exact rational coefficients for the expression graph.
//!
//! Coefficients that the algebra itself produces (2, 1/2, -1, 3, products of those) and decimal
//! literals written in a model declaration are kept exact, so like terms cancel exactly and the
//! graph's hash-consing sees equal constants as equal.

use std::cmp::Ordering;
use std::fmt;

/// A reduced fraction `num / den` with `den > 0`.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct Rational {
    num: i128,
    den: i128,
}

fn gcd(mut a: i128, mut b: i128) -> i128 {
    a = a.abs();
    b = b.abs();
    while b != 0 {
        let t = a % b;
        a = b;
        b = t;
    }
    a
}

// Exact arithmetic by name (`a.add(b)`), kept inherent so no operator import is needed.
#[allow(clippy::should_implement_trait)]
impl Rational {
    /// The constant 0.
    pub const ZERO: Rational = Rational { num: 0, den: 1 };
    /// The constant 1.
    pub const ONE: Rational = Rational { num: 1, den: 1 };
    /// The constant -1.
    pub const MINUS_ONE: Rational = Rational { num: -1, den: 1 };

    /// `num / den`, reduced. Panics if `den == 0` (a bug in the caller, never user input).
    pub fn new(num: i128, den: i128) -> Rational {
        assert!(den != 0, "rational with zero denominator");
        let g = gcd(num, den).max(1);
        let s = if den < 0 { -1 } else { 1 };
        Rational {
            num: s * num / g,
            den: s * den / g,
        }
    }

    /// The integer `n` (denominator 1).
    pub fn integer(n: i128) -> Rational {
        Rational { num: n, den: 1 }
    }

    /// Parses a decimal literal such as `12`, `0.5`, `7.5e-6` exactly.
    pub fn parse_decimal(text: &str) -> Option<Rational> {
        let text = text.replace('_', "");
        let (mantissa, exponent) = match text.find(['e', 'E']) {
            Some(i) => (&text[..i], text[i + 1..].parse::<i32>().ok()?),
            None => (&text[..], 0),
        };
        let (int_part, frac_part) = match mantissa.find('.') {
            Some(i) => (&mantissa[..i], &mantissa[i + 1..]),
            None => (mantissa, ""),
        };
        if int_part.is_empty() && frac_part.is_empty() {
            return None;
        }
        let digits = format!("{int_part}{frac_part}");
        if !digits.bytes().all(|b| b.is_ascii_digit()) {
            return None;
        }
        let mut num: i128 = digits.parse().ok()?;
        let mut den: i128 = 1;
        let scale = exponent - frac_part.len() as i32;
        for _ in 0..scale.unsigned_abs() {
            if scale > 0 {
                num = num.checked_mul(10)?;
            } else {
                den = den.checked_mul(10)?;
            }
        }
        Some(Rational::new(num, den))
    }

    /// The numerator (carries the sign).
    pub fn num(self) -> i128 {
        self.num
    }

    /// The denominator, always positive.
    pub fn den(self) -> i128 {
        self.den
    }

    /// Whether this is 0.
    pub fn is_zero(self) -> bool {
        self.num == 0
    }

    /// Whether this is exactly 1.
    pub fn is_one(self) -> bool {
        self.num == 1 && self.den == 1
    }

    /// Whether this is below 0.
    pub fn is_negative(self) -> bool {
        self.num < 0
    }

    /// Whether the denominator is 1.
    pub fn is_integer(self) -> bool {
        self.den == 1
    }

    /// The absolute value.
    pub fn abs(self) -> Rational {
        Rational {
            num: self.num.abs(),
            den: self.den,
        }
    }

    /// The value as an `f64`: numerator and denominator each converted, then divided.
    pub fn to_f64(self) -> f64 {
        self.num as f64 / self.den as f64
    }

    /// The value of an exact integer operation. Panics if it overflowed 128 bits.
    fn exact(n: Option<i128>) -> i128 {
        n.expect("kane: exact coefficient overflowed 128 bits")
    }

    fn checked(num: Option<i128>, den: Option<i128>) -> Rational {
        match (num, den) {
            (Some(n), Some(d)) => Rational::new(n, d),
            _ => panic!("kane: exact coefficient overflowed 128 bits"),
        }
    }

    /// The exact sum `self + o`. Panics if it overflows 128 bits.
    pub fn add(self, o: Rational) -> Rational {
        // Integers (most coefficients the algebra makes) need no gcd.
        if self.den == 1 && o.den == 1 {
            return Rational::integer(Rational::exact(self.num.checked_add(o.num)));
        }
        let g = gcd(self.den, o.den);
        let den = (self.den / g).checked_mul(o.den);
        let num = self.num.checked_mul(o.den / g).and_then(|a| {
            o.num
                .checked_mul(self.den / g)
                .and_then(|b| a.checked_add(b))
        });
        Rational::checked(num, den)
    }

    /// The exact product `self * o`. Panics if it overflows 128 bits.
    pub fn mul(self, o: Rational) -> Rational {
        if self.den == 1 && o.den == 1 {
            return Rational::integer(Rational::exact(self.num.checked_mul(o.num)));
        }
        let g1 = gcd(self.num, o.den).max(1);
        let g2 = gcd(o.num, self.den).max(1);
        let num = (self.num / g1).checked_mul(o.num / g2);
        let den = (self.den / g2).checked_mul(o.den / g1);
        Rational::checked(num, den)
    }

    /// The negation `-self`.
    pub fn neg(self) -> Rational {
        Rational {
            num: -self.num,
            den: self.den,
        }
    }

    /// The reciprocal; `None` for zero.
    pub fn recip(self) -> Option<Rational> {
        (self.num != 0).then(|| Rational::new(self.den, self.num))
    }

    /// `self^p` for an integer power; `None` for `0^p` with `p < 0`.
    pub fn powi(self, p: i32) -> Option<Rational> {
        let base = if p < 0 { self.recip()? } else { self };
        let mut out = Rational::ONE;
        for _ in 0..p.unsigned_abs() {
            out = out.mul(base);
        }
        Some(out)
    }

    /// The exact square root when numerator and denominator are perfect squares.
    pub fn sqrt_exact(self) -> Option<Rational> {
        fn isqrt(n: i128) -> Option<i128> {
            if n < 0 {
                return None;
            }
            let r = (n as f64).sqrt().round() as i128;
            (r.checked_mul(r) == Some(n)).then_some(r)
        }
        Some(Rational::new(isqrt(self.num)?, isqrt(self.den)?))
    }
}

impl PartialOrd for Rational {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Rational {
    fn cmp(&self, other: &Self) -> Ordering {
        (self.num * other.den).cmp(&(other.num * self.den))
    }
}

impl fmt::Display for Rational {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.den == 1 {
            write!(f, "{}", self.num)
        } else {
            write!(f, "{}/{}", self.num, self.den)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arithmetic_is_exact_and_reduced() {
        let half = Rational::new(1, 2);
        let third = Rational::new(-2, -6);
        assert_eq!(half.add(third), Rational::new(5, 6));
        assert_eq!(half.mul(Rational::integer(4)), Rational::integer(2));
        assert_eq!(Rational::new(3, -6), Rational::new(-1, 2));
        assert_eq!(half.powi(-2), Some(Rational::integer(4)));
        assert_eq!(Rational::ZERO.powi(-1), None);
        assert_eq!(Rational::new(9, 4).sqrt_exact(), Some(Rational::new(3, 2)));
        assert_eq!(Rational::integer(2).sqrt_exact(), None);
    }

    #[test]
    fn decimal_literals_parse_exactly() {
        let cases = [
            ("12", Rational::integer(12)),
            ("0.5", Rational::new(1, 2)),
            ("7.5e-6", Rational::new(75, 10_000_000)),
            ("1e3", Rational::integer(1000)),
            ("3.", Rational::integer(3)),
            ("1_000.25", Rational::new(4001, 4)),
        ];
        for (text, want) in cases {
            assert_eq!(Rational::parse_decimal(text), Some(want), "{text}");
        }
        assert_eq!(Rational::parse_decimal("1.2.3"), None);
        assert_eq!(Rational::parse_decimal("."), None);
    }
}
