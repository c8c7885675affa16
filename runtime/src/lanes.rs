//! Four `f64` lanes: the value type of the generated code's vectorised right-hand sides.
//!
//! [`F64x4`] is an AVX2 register (`__m256d`) when the crate is built for a CPU with AVX2 and FMA
//! (`target-cpu=native` on such a machine, as this workspace's `.cargo/config.toml` asks), and
//! four plain `f64`s otherwise, with the same results lane by lane: every operation is the
//! scalar one in each lane (`mul_add` fused in both). A 3-vector lives in lanes 0..2; what lane
//! 3 holds is then unspecified and never read back.

#[cfg(all(
    target_arch = "x86_64",
    target_feature = "avx2",
    target_feature = "fma"
))]
mod avx2 {
    use core::arch::x86_64::*;

    /// Four `f64` lanes in an AVX2 register.
    #[derive(Clone, Copy, Debug)]
    #[repr(transparent)]
    pub struct F64x4(__m256d);

    // SAFETY (every block below): the module is compiled only when AVX2 and FMA are enabled
    // for the whole crate, so the intrinsics are available; loads and stores stay inside the
    // slices, whose bounds are checked first.
    impl F64x4 {
        /// `[x, x, x, x]`.
        #[inline(always)]
        pub fn splat(x: f64) -> F64x4 {
            F64x4(unsafe { _mm256_set1_pd(x) })
        }

        /// The lanes `[a, b, c, d]` (lane 0 first).
        #[inline(always)]
        pub fn new(a: f64, b: f64, c: f64, d: f64) -> F64x4 {
            F64x4(unsafe { _mm256_set_pd(d, c, b, a) })
        }

        /// `s[at..at + 4]`.
        #[inline(always)]
        pub fn load(s: &[f64], at: usize) -> F64x4 {
            let s = &s[at..at + 4];
            F64x4(unsafe { _mm256_loadu_pd(s.as_ptr()) })
        }

        /// `s[at..at + 3]` in lanes 0..2, lane 3 zero; reads nothing else.
        #[inline(always)]
        pub fn load3(s: &[f64], at: usize) -> F64x4 {
            let s = &s[at..at + 3];
            // The sign bit of each mask lane selects it.
            F64x4(unsafe { _mm256_maskload_pd(s.as_ptr(), _mm256_set_epi64x(0, -1, -1, -1)) })
        }

        /// Stores lanes `0..n` (`n <= 4`) into `s[at..at + n]`.
        #[inline(always)]
        pub fn store(self, s: &mut [f64], at: usize, n: usize) {
            let s = &mut s[at..at + n];
            let p = s.as_mut_ptr();
            unsafe {
                match n {
                    4 => _mm256_storeu_pd(p, self.0),
                    3 => {
                        _mm_storeu_pd(p, _mm256_castpd256_pd128(self.0));
                        _mm_store_sd(p.add(2), _mm256_extractf128_pd::<1>(self.0));
                    }
                    2 => _mm_storeu_pd(p, _mm256_castpd256_pd128(self.0)),
                    1 => _mm_store_sd(p, _mm256_castpd256_pd128(self.0)),
                    _ => {}
                }
            }
        }

        /// The four lanes.
        #[inline(always)]
        pub fn to_array(self) -> [f64; 4] {
            let mut out = [0.0; 4];
            unsafe { _mm256_storeu_pd(out.as_mut_ptr(), self.0) };
            out
        }

        /// `self * a + b`, rounded once.
        #[inline(always)]
        pub fn mul_add(self, a: F64x4, b: F64x4) -> F64x4 {
            F64x4(unsafe { _mm256_fmadd_pd(self.0, a.0, b.0) })
        }

        /// The square root of every lane, correctly rounded.
        #[inline(always)]
        pub fn sqrt(self) -> F64x4 {
            F64x4(unsafe { _mm256_sqrt_pd(self.0) })
        }

        /// Lanes picked from `self`: lane k of the result is lane `(P >> 2k) & 3` of `self`.
        #[inline(always)]
        pub fn permute<const P: i32>(self) -> F64x4 {
            F64x4(unsafe { _mm256_permute4x64_pd::<P>(self.0) })
        }

        /// Lane k from `b` where bit k of `M` is set, else from `self`.
        #[inline(always)]
        pub fn blend<const M: i32>(self, b: F64x4) -> F64x4 {
            F64x4(unsafe { _mm256_blend_pd::<M>(self.0, b.0) })
        }
    }

    impl core::ops::Add for F64x4 {
        type Output = F64x4;
        #[inline(always)]
        fn add(self, b: F64x4) -> F64x4 {
            F64x4(unsafe { _mm256_add_pd(self.0, b.0) })
        }
    }

    impl core::ops::Sub for F64x4 {
        type Output = F64x4;
        #[inline(always)]
        fn sub(self, b: F64x4) -> F64x4 {
            F64x4(unsafe { _mm256_sub_pd(self.0, b.0) })
        }
    }

    impl core::ops::Mul for F64x4 {
        type Output = F64x4;
        #[inline(always)]
        fn mul(self, b: F64x4) -> F64x4 {
            F64x4(unsafe { _mm256_mul_pd(self.0, b.0) })
        }
    }

    impl core::ops::Div for F64x4 {
        type Output = F64x4;
        #[inline(always)]
        fn div(self, b: F64x4) -> F64x4 {
            F64x4(unsafe { _mm256_div_pd(self.0, b.0) })
        }
    }

    impl core::ops::Neg for F64x4 {
        type Output = F64x4;
        #[inline(always)]
        fn neg(self) -> F64x4 {
            F64x4(unsafe { _mm256_xor_pd(self.0, _mm256_set1_pd(-0.0)) })
        }
    }
}

#[cfg(any(
    test,
    not(all(
        target_arch = "x86_64",
        target_feature = "avx2",
        target_feature = "fma"
    ))
))]
mod portable {
    /// Four `f64` lanes, operated on one by one.
    #[derive(Clone, Copy, Debug)]
    pub struct F64x4(pub(super) [f64; 4]);

    impl F64x4 {
        /// `[x, x, x, x]`.
        #[inline(always)]
        pub fn splat(x: f64) -> F64x4 {
            F64x4([x; 4])
        }

        /// The lanes `[a, b, c, d]` (lane 0 first).
        #[inline(always)]
        pub fn new(a: f64, b: f64, c: f64, d: f64) -> F64x4 {
            F64x4([a, b, c, d])
        }

        /// `s[at..at + 4]`.
        #[inline(always)]
        pub fn load(s: &[f64], at: usize) -> F64x4 {
            let s = &s[at..at + 4];
            F64x4([s[0], s[1], s[2], s[3]])
        }

        /// `s[at..at + 3]` in lanes 0..2, lane 3 zero; reads nothing else.
        #[inline(always)]
        pub fn load3(s: &[f64], at: usize) -> F64x4 {
            let s = &s[at..at + 3];
            F64x4([s[0], s[1], s[2], 0.0])
        }

        /// Stores lanes `0..n` (`n <= 4`) into `s[at..at + n]`.
        #[inline(always)]
        pub fn store(self, s: &mut [f64], at: usize, n: usize) {
            s[at..at + n].copy_from_slice(&self.0[..n]);
        }

        /// The four lanes.
        #[inline(always)]
        pub fn to_array(self) -> [f64; 4] {
            self.0
        }

        /// `self * a + b`, rounded once.
        #[inline(always)]
        pub fn mul_add(self, a: F64x4, b: F64x4) -> F64x4 {
            F64x4(core::array::from_fn(|k| self.0[k].mul_add(a.0[k], b.0[k])))
        }

        /// The square root of every lane, correctly rounded.
        #[inline(always)]
        pub fn sqrt(self) -> F64x4 {
            F64x4(self.0.map(f64::sqrt))
        }

        /// Lanes picked from `self`: lane k of the result is lane `(P >> 2k) & 3` of `self`.
        #[inline(always)]
        pub fn permute<const P: i32>(self) -> F64x4 {
            F64x4(core::array::from_fn(|k| {
                self.0[((P >> (2 * k)) & 3) as usize]
            }))
        }

        /// Lane k from `b` where bit k of `M` is set, else from `self`.
        #[inline(always)]
        pub fn blend<const M: i32>(self, b: F64x4) -> F64x4 {
            F64x4(core::array::from_fn(|k| {
                if (M >> k) & 1 == 1 {
                    b.0[k]
                } else {
                    self.0[k]
                }
            }))
        }

        fn zip(self, b: F64x4, f: impl Fn(f64, f64) -> f64) -> F64x4 {
            F64x4(core::array::from_fn(|k| f(self.0[k], b.0[k])))
        }
    }

    impl core::ops::Add for F64x4 {
        type Output = F64x4;
        #[inline(always)]
        fn add(self, b: F64x4) -> F64x4 {
            self.zip(b, |x, y| x + y)
        }
    }

    impl core::ops::Sub for F64x4 {
        type Output = F64x4;
        #[inline(always)]
        fn sub(self, b: F64x4) -> F64x4 {
            self.zip(b, |x, y| x - y)
        }
    }

    impl core::ops::Mul for F64x4 {
        type Output = F64x4;
        #[inline(always)]
        fn mul(self, b: F64x4) -> F64x4 {
            self.zip(b, |x, y| x * y)
        }
    }

    impl core::ops::Div for F64x4 {
        type Output = F64x4;
        #[inline(always)]
        fn div(self, b: F64x4) -> F64x4 {
            self.zip(b, |x, y| x / y)
        }
    }

    impl core::ops::Neg for F64x4 {
        type Output = F64x4;
        #[inline(always)]
        fn neg(self) -> F64x4 {
            F64x4(self.0.map(|x| -x))
        }
    }
}

#[cfg(all(
    target_arch = "x86_64",
    target_feature = "avx2",
    target_feature = "fma"
))]
pub use avx2::F64x4;
#[cfg(not(all(
    target_arch = "x86_64",
    target_feature = "avx2",
    target_feature = "fma"
)))]
pub use portable::F64x4;

/// The lane pattern of [`F64x4::permute`]: lane k of the result is lane `[a, b, c, d][k]`.
pub const fn lanes(a: i32, b: i32, c: i32, d: i32) -> i32 {
    a | (b << 2) | (c << 4) | (d << 6)
}

#[cfg(test)]
mod tests {
    use super::{lanes, portable, F64x4};

    /// Every operation of [`F64x4`] against the portable lanes, which define them, on values
    /// whose products and sums round: the lanes must agree bit for bit.
    #[test]
    fn the_register_lanes_agree_with_the_portable_ones_bit_for_bit() {
        let xs = [
            0.1,
            -2.7,
            3.3e-3,
            7.9e5,
            1.0 / 3.0,
            -0.0,
            5.5,
            2.0f64.sqrt(),
        ];
        let v = |k: usize| F64x4::load(&xs, k);
        let p = |k: usize| portable::F64x4::load(&xs, k);
        let same = |a: F64x4, b: portable::F64x4, what: &str| {
            let (a, b) = (a.to_array(), b.to_array());
            for k in 0..4 {
                assert_eq!(a[k].to_bits(), b[k].to_bits(), "{what}, lane {k}");
            }
        };
        same(v(0) + v(1), p(0) + p(1), "add");
        same(v(0) - v(2), p(0) - p(2), "sub");
        same(v(3) * v(4), p(3) * p(4), "mul");
        same(v(4) / v(0), p(4) / p(0), "div");
        same(v(2).sqrt(), p(2).sqrt(), "sqrt");
        same(v(3).sqrt(), p(3).sqrt(), "sqrt");
        same(-v(1), -p(1), "neg");
        same(
            v(0).mul_add(v(1), v(4)),
            p(0).mul_add(p(1), p(4)),
            "mul_add",
        );
        same(
            v(0).permute::<{ lanes(3, 1, 0, 0) }>(),
            p(0).permute::<{ lanes(3, 1, 0, 0) }>(),
            "permute",
        );
        same(
            v(0).blend::<0b0110>(v(4)),
            p(0).blend::<0b0110>(p(4)),
            "blend",
        );
        same(F64x4::splat(xs[7]), portable::F64x4::splat(xs[7]), "splat");
        same(
            F64x4::load3(&xs, 5),
            portable::F64x4::load3(&xs, 5),
            "load3",
        );
        same(
            F64x4::new(xs[0], xs[1], xs[2], xs[3]),
            portable::F64x4::new(xs[0], xs[1], xs[2], xs[3]),
            "new",
        );
        // mul_add rounds once: (1 + 2^-52)(1 - 2^-52) - 1 is -2^-104, not 0.
        let e = f64::EPSILON;
        let fused = F64x4::splat(1.0 + e).mul_add(F64x4::splat(1.0 - e), F64x4::splat(-1.0));
        assert_eq!(fused.to_array()[0], -e * e);
    }

    #[test]
    fn stores_write_the_first_lanes_only() {
        let (v, p) = (
            F64x4::new(1.0, 2.0, 3.0, 4.0),
            portable::F64x4::new(1.0, 2.0, 3.0, 4.0),
        );
        for n in 0..=4 {
            let (mut s, mut t) = ([9.0; 6], [9.0; 6]);
            v.store(&mut s, 1, n);
            p.store(&mut t, 1, n);
            let mut want = [9.0; 6];
            for k in 0..n {
                want[1 + k] = (k + 1) as f64;
            }
            assert_eq!(s, want, "{n} lanes");
            assert_eq!(t, want, "{n} portable lanes");
        }
    }
}
