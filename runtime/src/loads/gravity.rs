//! Point-mass gravity differences without cancellation (Encke's method, Battin's f(q)).
//!
//! The coupled model needs g(r^O + rho) - g(r^O) with |rho| from millimetres to thousands of
//! kilometres while |r^O| is about 3.2e8 m; subtracting two absolute accelerations would lose
//! up to 11 of 16 digits. With d = r^O - r_P and r = d + rho (both relative to the primary P):
//!
//! g(r) - g(d) = GM / |r|^3 (F d - rho),  F = (|r|/|d|)^3 - 1 = q (3 + 3q + q^2) / (1 + (1+q)^(3/2)),
//! q = (|r|^2 - |d|^2) / |d|^2 = rho . (2 d + rho) / |d|^2,
//!
//! every term of which is formed from rho directly (Battin, An Introduction to the Mathematics
//! and Methods of Astrodynamics, §8.4).

use std::ops::{Add, Div, Mul, Sub};

use nalgebra::Vector3;

use crate::lanes::F64x4;

/// The reference point as seen from one primary, with what every body's offset from it reuses
/// (the powers of |d| are formed once per primary, not once per body).
#[derive(Clone, Copy, Debug)]
pub struct FromPrimary {
    gm: f64,
    /// d = r^O - r_P (m).
    d: Vector3<f64>,
    /// 2 d (m).
    two_d: Vector3<f64>,
    /// 1 / |d|^2 (1/m^2).
    inv_d2: f64,
    /// GM / |d|^3 (1/s^2).
    gm_inv_d3: f64,
    /// 3 GM / |d|^5 (1/s^2/m^2).
    three_gm_inv_d5: f64,
}

/// One body's offset `rho` from the reference point, seen from one primary.
#[derive(Clone, Copy, Debug)]
pub struct Offset {
    /// r = d + rho: the body relative to the primary (m).
    pub r: Vector3<f64>,
    /// g_P(r) - g_P(d) (m/s^2), without cancellation.
    pub gravity_difference: Vector3<f64>,
    /// 3 GM / |r|^5, the gravity-gradient factor (1/s^2/m^2).
    pub gradient_factor: f64,
}

impl FromPrimary {
    /// `gm` in m^3/s^2; `d` the reference point relative to the primary (m). One square root
    /// and one division.
    #[inline]
    pub fn new(gm: f64, d: Vector3<f64>) -> FromPrimary {
        let d2 = d.norm_squared();
        let d1 = d2.sqrt();
        let inv_d3 = 1.0 / (d2 * d1);
        let inv_d2 = inv_d3 * d1;
        FromPrimary {
            gm,
            d,
            two_d: 2.0 * d,
            inv_d2,
            gm_inv_d3: gm * inv_d3,
            three_gm_inv_d5: 3.0 * gm * inv_d3 * inv_d2,
        }
    }

    /// GM of the primary (m^3/s^2).
    pub fn gm(&self) -> f64 {
        self.gm
    }

    /// d = r^O - r_P, the reference point relative to the primary (m).
    pub fn d(&self) -> &Vector3<f64> {
        &self.d
    }

    /// The Encke difference and the gravity-gradient factor at offset `rho` (m). With
    /// s = 1 + q = |r|^2 / |d|^2, one square root gives s^(3/2) = |r|^3 / |d|^3 and one
    /// division P = 1 / ((1 + s^(3/2)) s^(3/2) s) every quotient: 1 / (1 + s^(3/2)) = P s^(3/2) s,
    /// |d|^3 / |r|^3 = P (1 + s^(3/2)) s and |d|^5 / |r|^5 = P (1 + s^(3/2)).
    #[inline]
    pub fn at(&self, rho: Vector3<f64>) -> Offset {
        let [c, f, gradient_factor] =
            encke_scalars(self.q(&rho), self.gm_inv_d3, self.three_gm_inv_d5);
        self.offset(rho, c, f, gradient_factor)
    }

    /// [`Self::at`] for four (primary, offset) pairs at once, the same operations lane by lane
    /// (to rounding: the compiler may fuse multiply-adds differently): one vector square root
    /// and one vector division for the four instead of four of each, whose latencies a body's
    /// loads otherwise wait on in turn.
    // Always inlined: returned from a call, the offsets go through memory and are reloaded
    // sixteen bytes at a time from eight-byte stores (in the `kane` program, where the compiler
    // did not inline it, the speed case took 235 ns per evaluation instead of 170).
    #[inline(always)]
    pub fn at_four(p: [&FromPrimary; 4], rho: [&Vector3<f64>; 4]) -> [Offset; 4] {
        let [c, f, g] = encke_scalars(
            F64x4::new(
                p[0].q(rho[0]),
                p[1].q(rho[1]),
                p[2].q(rho[2]),
                p[3].q(rho[3]),
            ),
            F64x4::new(
                p[0].gm_inv_d3,
                p[1].gm_inv_d3,
                p[2].gm_inv_d3,
                p[3].gm_inv_d3,
            ),
            F64x4::new(
                p[0].three_gm_inv_d5,
                p[1].three_gm_inv_d5,
                p[2].three_gm_inv_d5,
                p[3].three_gm_inv_d5,
            ),
        );
        let (c, f, g) = (c.to_array(), f.to_array(), g.to_array());
        // Written out: `array::map` is not inlined here and passes every offset through memory.
        [
            p[0].offset(*rho[0], c[0], f[0], g[0]),
            p[1].offset(*rho[1], c[1], f[1], g[1]),
            p[2].offset(*rho[2], c[2], f[2], g[2]),
            p[3].offset(*rho[3], c[3], f[3], g[3]),
        ]
    }

    /// q = (|r|^2 - |d|^2) / |d|^2 = rho . (2 d + rho) / |d|^2, formed from rho directly.
    #[inline(always)]
    fn q(&self, rho: &Vector3<f64>) -> f64 {
        rho.dot(&(self.two_d + rho)) * self.inv_d2
    }

    /// The offset `rho` with the scalars of [`encke_scalars`].
    #[inline(always)]
    fn offset(&self, rho: Vector3<f64>, c: f64, f: f64, gradient_factor: f64) -> Offset {
        Offset {
            r: self.d + rho,
            gravity_difference: c * (f * self.d - rho),
            gradient_factor,
        }
    }
}

/// The number types [`encke_scalars`] runs on: `f64` for one offset, [`F64x4`] for four.
trait Lanes:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self>
{
    fn splat(x: f64) -> Self;
    fn sqrt(self) -> Self;
}

impl Lanes for f64 {
    #[inline(always)]
    fn splat(x: f64) -> f64 {
        x
    }
    #[inline(always)]
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
}

impl Lanes for F64x4 {
    #[inline(always)]
    fn splat(x: f64) -> F64x4 {
        F64x4::splat(x)
    }
    #[inline(always)]
    fn sqrt(self) -> F64x4 {
        F64x4::sqrt(self)
    }
}

/// The scalars of an offset from q = (|r|^2 - |d|^2) / |d|^2 and its primary's GM / |d|^3 and
/// 3 GM / |d|^5: `[c, F, 3 GM / |r|^5]`, the gravity difference being c (F d - rho) with
/// c = GM / |r|^3; the quotients as [`FromPrimary::at`] describes.
#[inline(always)]
fn encke_scalars<T: Lanes>(q: T, gm_inv_d3: T, three_gm_inv_d5: T) -> [T; 3] {
    let one = T::splat(1.0);
    let s = one + q;
    let s_three_halves = s * s.sqrt();
    let s_five_halves = s_three_halves * s;
    let one_plus = one + s_three_halves;
    let p = one / (one_plus * s_five_halves);
    let p_one_plus = p * one_plus;
    let f = q * (T::splat(3.0) + T::splat(3.0) * q + q * q) * (p * s_five_halves);
    [
        gm_inv_d3 * (p_one_plus * s),
        f,
        three_gm_inv_d5 * p_one_plus,
    ]
}

/// g_P(d + rho) - g_P(d) for a point mass of parameter `gm` (m^3/s^2); `d` is the reference
/// point relative to the primary, `rho` the offset from the reference point (m).
pub fn encke_difference(gm: f64, d: Vector3<f64>, rho: Vector3<f64>) -> Vector3<f64> {
    FromPrimary::new(gm, d).at(rho).gravity_difference
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constants::{gm_earth_m3_s2, gm_moon_m3_s2, L_STAR_M, MU};

    /// Double-double arithmetic (about 32 significant digits), enough to evaluate the plain
    /// difference g(d + rho) - g(d) exactly to double precision even after the cancellation.
    #[derive(Clone, Copy, Debug)]
    struct Dd(f64, f64);

    fn two_sum(a: f64, b: f64) -> Dd {
        let s = a + b;
        let bb = s - a;
        Dd(s, (a - (s - bb)) + (b - bb))
    }

    impl Dd {
        fn from(x: f64) -> Dd {
            Dd(x, 0.0)
        }
        fn add(self, o: Dd) -> Dd {
            let s = two_sum(self.0, o.0);
            let t = two_sum(self.1, o.1);
            let v = two_sum(s.0, s.1 + t.0);
            two_sum(v.0, v.1 + t.1)
        }
        fn neg(self) -> Dd {
            Dd(-self.0, -self.1)
        }
        fn mul(self, o: Dd) -> Dd {
            let p = self.0 * o.0;
            let e = self.0.mul_add(o.0, -p);
            two_sum(p, e + (self.0 * o.1 + self.1 * o.0))
        }
        fn div(self, o: Dd) -> Dd {
            let q1 = self.0 / o.0;
            let r = self.add(o.mul(Dd::from(q1)).neg());
            let q2 = r.0 / o.0;
            let r = r.add(o.mul(Dd::from(q2)).neg());
            let q3 = r.0 / o.0;
            two_sum(q1, q2).add(Dd::from(q3))
        }
        fn sqrt(self) -> Dd {
            let x = Dd::from(self.0.sqrt());
            // One Newton step in double-double: x + (a - x^2) / (2x).
            x.add(self.add(x.mul(x).neg()).div(x.mul(Dd::from(2.0))))
        }
    }

    /// -GM r / |r|^3 in double-double.
    fn gravity_dd(gm: f64, r: [Dd; 3]) -> [Dd; 3] {
        let n2 = r[0].mul(r[0]).add(r[1].mul(r[1])).add(r[2].mul(r[2]));
        let r3 = n2.mul(n2.sqrt());
        r.map(|c| Dd::from(-gm).mul(c).div(r3))
    }

    fn reference_difference(gm: f64, d: Vector3<f64>, rho: Vector3<f64>) -> Vector3<f64> {
        let dd = [Dd::from(d.x), Dd::from(d.y), Dd::from(d.z)];
        let r = [0, 1, 2].map(|k| Dd::from(d[k]).add(Dd::from(rho[k])));
        let (g1, g0) = (gravity_dd(gm, r), gravity_dd(gm, dd));
        Vector3::from_fn(|k, _| {
            let x = g1[k].add(g0[k].neg());
            x.0 + x.1
        })
    }

    #[test]
    fn matches_extended_precision_from_a_millimetre_to_ten_thousand_km() {
        // Reference point near L1 and on a halo-like offset; Earth and Moon as primaries.
        let r_o = Vector3::new(0.8369, 0.012, 0.05) * L_STAR_M;
        let primaries = [
            (Vector3::new(-MU * L_STAR_M, 0.0, 0.0), gm_earth_m3_s2()),
            (
                Vector3::new((1.0 - MU) * L_STAR_M, 0.0, 0.0),
                gm_moon_m3_s2(),
            ),
        ];
        let directions = [
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.3, -0.8, 0.52),
            Vector3::new(-0.6, 0.1, -0.79),
        ];
        let mut worst = 0.0f64;
        for exp in -3..=7 {
            let size = 10f64.powi(exp); // 1 mm .. 10 000 km
            for dir in &directions {
                let rho = dir.normalize() * size;
                for (r_p, gm) in &primaries {
                    let d = r_o - r_p;
                    let got = encke_difference(*gm, d, rho);
                    let want = reference_difference(*gm, d, rho);
                    let err = (got - want).norm() / want.norm();
                    worst = worst.max(err);
                }
            }
        }
        // The Encke form has no cancellation: its error is a few roundings of each operand,
        // ~1e-15 relative. The naive f64 difference would be wrong at 1e-5 for 1 mm.
        assert!(worst < 1e-13, "worst relative error {worst:e}");
    }

    #[test]
    fn gradient_factor_is_three_gm_over_r_to_the_fifth() {
        let (gm, d) = (gm_moon_m3_s2(), Vector3::new(-6.0e7, 1.0e6, 2.0e7));
        for rho in [Vector3::new(1e-3, 0.0, 0.0), Vector3::new(3e6, -1e6, 5e5)] {
            let o = FromPrimary::new(gm, d).at(rho);
            let want = 3.0 * gm / (d + rho).norm().powi(5);
            assert!((o.gradient_factor / want - 1.0).abs() < 1e-14);
            assert_eq!(o.r, d + rho);
        }
    }

    #[test]
    fn four_offsets_at_once_are_the_offsets_one_by_one() {
        let earth = FromPrimary::new(gm_earth_m3_s2(), Vector3::new(3.2e8, 1.0e6, 2.0e7));
        let moon = FromPrimary::new(gm_moon_m3_s2(), Vector3::new(-6.0e7, 1.0e6, 2.0e7));
        let rho = [
            Vector3::new(1e-3, 0.0, 0.0),
            Vector3::new(3e6, -1e6, 5e5),
            Vector3::new(-2.5, 7.0, 0.3),
            Vector3::zeros(),
        ];
        let four = FromPrimary::at_four(
            [&earth, &moon, &moon, &earth],
            [&rho[0], &rho[1], &rho[2], &rho[3]],
        );
        for (k, p) in [&earth, &moon, &moon, &earth].into_iter().enumerate() {
            let one = p.at(rho[k]);
            // The same operations in each lane; the compiler may fuse multiply-adds differently
            // in the two, so the results agree to a few roundings, not necessarily bit for bit.
            let close = |a: f64, b: f64, scale: f64| (a - b).abs() <= 4.0 * f64::EPSILON * scale;
            let g = one.gravity_difference.norm();
            for i in 0..3 {
                assert!(
                    close(four[k].gravity_difference[i], one.gravity_difference[i], g),
                    "{k}"
                );
                assert_eq!(four[k].r[i], one.r[i]);
            }
            assert!(close(
                four[k].gradient_factor,
                one.gradient_factor,
                one.gradient_factor
            ));
        }
    }

    #[test]
    fn naive_difference_would_fail() {
        // Documents why Encke is needed: the plain f64 difference at 1 mm is far off.
        let (r_p, gm) = (Vector3::new(-MU * L_STAR_M, 0.0, 0.0), gm_earth_m3_s2());
        let d = Vector3::new(0.8369, 0.0, 0.0) * L_STAR_M - r_p;
        let rho = Vector3::new(1e-3, 0.0, 0.0);
        let g = |r: Vector3<f64>| -gm * r / r.norm().powi(3);
        let naive = g(d + rho) - g(d);
        let want = reference_difference(gm, d, rho);
        // About 1e-5 relative: ten orders of magnitude worse than the Encke form.
        assert!((naive - want).norm() / want.norm() > 1e-8);
    }
}
