//! The rigid body's right-hand side written by hand in AVX2 four-lane vectors: not part of
//! kane, a bound on what vectorised code could reach on the anchor's benchmark (README,
//! Performance). The same equations as the generated code (paper Section V.I, docs/MODEL.md §4)
//! arranged for the lanes: the orientation's third row c = C^T a3 and C v by the quaternion
//! rotation v + 2 e4 (e x v) + 2 e x (e x v), cross products by lane permutations, the
//! parameter-only values prepared (as `derivatives_prepared` has them). It takes the unit norm
//! of the Euler parameters for c's third component, so it agrees with the generated code to
//! rounding of the states' norms (checked to 1e-12 before timing).

use std::arch::x86_64::*;

use kane_runtime::nalgebra::SVector;
use kane_runtime::Loads;

/// Values per record (the anchor's layout): q (7), u (6), m, i1, i2, i3, Omega, F (3), M (3).
pub const STRIDE: usize = 24;

/// Parameter-only values of one record, in lanes.
#[repr(C, align(32))]
pub struct Prepared {
    inv_i: [f64; 4],
    gyro: [f64; 4],
    inv_m: [f64; 4],
    omega: f64,
}

impl Prepared {
    /// From a record's m, i1, i2, i3 and Omega.
    pub fn new(m: f64, i1: f64, i2: f64, i3: f64, omega: f64) -> Prepared {
        Prepared {
            inv_i: [1.0 / i1, 1.0 / i2, 1.0 / i3, 0.0],
            gyro: [(i2 - i3) / i1, (i3 - i1) / i2, (i1 - i2) / i3, 0.0],
            inv_m: [1.0 / m; 4],
            omega,
        }
    }
}

const fn lanes(a: i32, b: i32, c: i32, d: i32) -> i32 {
    a | (b << 2) | (c << 4) | (d << 6)
}
const YZX: i32 = lanes(1, 2, 0, 3);
const ZXY: i32 = lanes(2, 0, 1, 3);

/// q' into `out[0..7]` and u' into `out[7..13]` for the record at `r`; reads one value past
/// the record (the loads' fourth lane) and writes `out[13]`.
///
/// # Safety
/// AVX2 must be available; `r` must point at a record followed by at least one readable
/// value, `out` at 14 writable ones.
#[target_feature(enable = "avx2")]
#[inline]
pub unsafe fn rhs(r: *const f64, p: &Prepared, out: *mut f64) {
    let [ed, gd, ur, vd] = in_lanes(
        [
            _mm256_loadu_pd(r),         // e1 e2 e3 e4
            _mm256_loadu_pd(r.add(4)),  // g1 g2 g3 .
            _mm256_loadu_pd(r.add(7)),  // u1 u2 u3 .
            _mm256_loadu_pd(r.add(10)), // u5 u6 u7 .
            _mm256_loadu_pd(r.add(18)), // F .
            _mm256_loadu_pd(r.add(21)), // M .
        ],
        p,
    );
    _mm256_storeu_pd(out, ed);
    _mm256_storeu_pd(out.add(4), gd);
    _mm256_storeu_pd(out.add(7), ur);
    _mm256_storeu_pd(out.add(10), vd);
}

/// The same behind kane's present interface: q and u read from their `SVector`s and the loads
/// from their `Vector3`s (AVX masked loads, which read nothing past an end), q' and u' returned
/// as `SVector`s of 7 and 6 (each 3-vector stored as two values and one). What this costs
/// against [`rhs`] is the price of that interface to vector code (README, Performance).
///
/// # Safety
/// AVX2 must be available.
#[target_feature(enable = "avx2")]
#[inline]
pub unsafe fn rhs_by_value(
    q: &SVector<f64, 7>,
    u: &SVector<f64, 6>,
    loads: &Loads<1>,
    p: &Prepared,
) -> (SVector<f64, 7>, SVector<f64, 6>) {
    // Lanes 0..2 (the sign bit of each mask lane selects it); lane 3 reads as zero.
    let three = |x: *const f64| _mm256_maskload_pd(x, _mm256_set_epi64x(0, -1, -1, -1));
    let [ed, gd, ur, vd] = in_lanes(
        [
            _mm256_loadu_pd(q.as_ptr()),
            three(q.as_ptr().add(4)),
            three(u.as_ptr()),
            three(u.as_ptr().add(3)),
            three(loads.force[0].as_ptr()),
            three(loads.torque[0].as_ptr()),
        ],
        p,
    );
    let mut qd = SVector::<f64, 7>::zeros();
    let mut ud = SVector::<f64, 6>::zeros();
    let store3 = |x: *mut f64, y: __m256d| {
        _mm_storeu_pd(x, _mm256_castpd256_pd128(y));
        _mm_store_sd(x.add(2), _mm256_extractf128_pd::<1>(y));
    };
    _mm256_storeu_pd(qd.as_mut_ptr(), ed);
    store3(qd.as_mut_ptr().add(4), gd);
    store3(ud.as_mut_ptr(), ur);
    store3(ud.as_mut_ptr().add(3), vd);
    (qd, ud)
}

/// The same from kane's `SVector`s into one 13-value state derivative (q' then u', as an
/// integrator's state holds them), every load and store four values wide and in bounds: g, v
/// and M read with the value before them and moved down a lane, v' stored with u'_3 ahead of
/// it. What remains of the interface's cost once the results need not be split into two
/// vectors of 7 and 6 (README, Performance).
///
/// # Safety
/// AVX2 must be available.
#[target_feature(enable = "avx2")]
#[inline]
pub unsafe fn rhs_into(
    q: &SVector<f64, 7>,
    u: &SVector<f64, 6>,
    loads: &Loads<1>,
    p: &Prepared,
    out: &mut SVector<f64, 13>,
) {
    let up = |x: __m256d| _mm256_permute4x64_pd::<{ lanes(1, 2, 3, 3) }>(x);
    let f = loads.force[0].as_ptr();
    let [ed, gd, ur, vd] = in_lanes(
        [
            _mm256_loadu_pd(q.as_ptr()),
            up(_mm256_loadu_pd(q.as_ptr().add(3))),
            _mm256_loadu_pd(u.as_ptr()),
            up(_mm256_loadu_pd(u.as_ptr().add(2))),
            _mm256_loadu_pd(f),
            up(_mm256_loadu_pd(f.add(2))),
        ],
        p,
    );
    let o = out.as_mut_ptr();
    // v' lanes moved up one, ur's third value in lane 0: one store of out[9..13].
    let tail = _mm256_blend_pd::<1>(
        _mm256_permute4x64_pd::<{ lanes(0, 0, 1, 2) }>(vd),
        _mm256_permute4x64_pd::<{ lanes(2, 2, 2, 2) }>(ur),
    );
    _mm256_storeu_pd(o, ed);
    _mm256_storeu_pd(o.add(4), gd);
    _mm256_storeu_pd(o.add(7), ur);
    _mm256_storeu_pd(o.add(9), tail);
}

/// e', g', the rotational and the translational u' from e, g, omega^{ab}, v, F and M, each a
/// 3-vector in lanes 0..2 (e in all four).
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn in_lanes([e, g, w, v, f, m]: [__m256d; 6], p: &Prepared) -> [__m256d; 4] {
    let two = _mm256_set1_pd(2.0);
    let om = _mm256_set1_pd(p.omega);
    let e3 = _mm256_permute4x64_pd::<{ lanes(2, 2, 2, 2) }>(e);
    let e4 = _mm256_permute4x64_pd::<{ lanes(3, 3, 3, 3) }>(e);
    // c = 2 (e3 e + e4 (-e2, e1, e4)) - (0, 0, 1)
    let e21 = _mm256_xor_pd(
        _mm256_permute4x64_pd::<{ lanes(1, 0, 3, 3) }>(e),
        _mm256_set_pd(0.0, 0.0, 0.0, -0.0),
    );
    let c = _mm256_sub_pd(
        _mm256_mul_pd(
            two,
            _mm256_add_pd(_mm256_mul_pd(e3, e), _mm256_mul_pd(e4, e21)),
        ),
        _mm256_set_pd(0.0, 1.0, 0.0, 0.0),
    );
    let omega = _mm256_add_pd(w, _mm256_mul_pd(om, c));
    // e' = (u1 (e4, e3, -e2, -e1) + u2 (-e3, e4, e1, -e2) + u3 (e2, -e1, e4, -e3)) / 2
    let term = |u: __m256d, pe: __m256d, sign: __m256d| _mm256_mul_pd(u, _mm256_xor_pd(pe, sign));
    let ed = _mm256_mul_pd(
        _mm256_set1_pd(0.5),
        _mm256_add_pd(
            _mm256_add_pd(
                term(
                    _mm256_permute4x64_pd::<{ lanes(0, 0, 0, 0) }>(w),
                    _mm256_permute4x64_pd::<{ lanes(3, 2, 1, 0) }>(e),
                    _mm256_set_pd(-0.0, -0.0, 0.0, 0.0),
                ),
                term(
                    _mm256_permute4x64_pd::<{ lanes(1, 1, 1, 1) }>(w),
                    _mm256_permute4x64_pd::<{ lanes(2, 3, 0, 1) }>(e),
                    _mm256_set_pd(-0.0, 0.0, 0.0, -0.0),
                ),
            ),
            term(
                _mm256_permute4x64_pd::<{ lanes(2, 2, 2, 2) }>(w),
                _mm256_permute4x64_pd::<{ lanes(1, 0, 3, 2) }>(e),
                _mm256_set_pd(-0.0, 0.0, -0.0, 0.0),
            ),
        ),
    );
    // C v = v + e4 t + e x t, t = 2 e x v; g' = C v + Omega (g2, -g1, 0)
    let (e_yzx, e_zxy) = (
        _mm256_permute4x64_pd::<YZX>(e),
        _mm256_permute4x64_pd::<ZXY>(e),
    );
    let (v_yzx, v_zxy) = (
        _mm256_permute4x64_pd::<YZX>(v),
        _mm256_permute4x64_pd::<ZXY>(v),
    );
    let t = _mm256_mul_pd(
        two,
        _mm256_sub_pd(_mm256_mul_pd(e_yzx, v_zxy), _mm256_mul_pd(e_zxy, v_yzx)),
    );
    let cv = _mm256_add_pd(
        _mm256_add_pd(v, _mm256_mul_pd(e4, t)),
        _mm256_sub_pd(
            _mm256_mul_pd(e_yzx, _mm256_permute4x64_pd::<ZXY>(t)),
            _mm256_mul_pd(e_zxy, _mm256_permute4x64_pd::<YZX>(t)),
        ),
    );
    let gd = _mm256_add_pd(
        cv,
        _mm256_mul_pd(
            _mm256_permute4x64_pd::<{ lanes(1, 0, 3, 3) }>(g),
            _mm256_set_pd(0.0, 0.0, -p.omega, p.omega),
        ),
    );
    // u_rot' = M / i + Omega (u x c) + ((i2 - i3) / i1 w2 w3, ..); v' = F / m - w x v
    let (w_yzx, w_zxy) = (
        _mm256_permute4x64_pd::<YZX>(omega),
        _mm256_permute4x64_pd::<ZXY>(omega),
    );
    let u_cross_c = _mm256_sub_pd(
        _mm256_mul_pd(
            _mm256_permute4x64_pd::<YZX>(w),
            _mm256_permute4x64_pd::<ZXY>(c),
        ),
        _mm256_mul_pd(
            _mm256_permute4x64_pd::<ZXY>(w),
            _mm256_permute4x64_pd::<YZX>(c),
        ),
    );
    let ur = _mm256_add_pd(
        _mm256_add_pd(
            _mm256_mul_pd(m, _mm256_load_pd(p.inv_i.as_ptr())),
            _mm256_mul_pd(om, u_cross_c),
        ),
        _mm256_mul_pd(_mm256_load_pd(p.gyro.as_ptr()), _mm256_mul_pd(w_yzx, w_zxy)),
    );
    let w_cross_v = _mm256_sub_pd(_mm256_mul_pd(w_yzx, v_zxy), _mm256_mul_pd(w_zxy, v_yzx));
    let vd = _mm256_sub_pd(
        _mm256_mul_pd(f, _mm256_load_pd(p.inv_m.as_ptr())),
        w_cross_v,
    );
    [ed, gd, ur, vd]
}
