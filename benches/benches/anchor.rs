//! kane's right-hand sides (A, w, the LDL^T solve and q', with the loads given) over the 64
//! states of the C performance anchor (`benches/data/`), cycling through them as the anchor's
//! own harness does, so the two are timed on the same work. Compare with the anchor's `run.sh`
//! in the same minute on the same core (README, Performance).
//! `cargo bench -p kane-benches --bench anchor`
use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use kane_models::{RigidBody, TwoBody};
use kane_runtime::nalgebra::{SVector, Vector3};
use kane_runtime::{KaneModel, Loads};

#[cfg(target_arch = "x86_64")]
#[path = "anchor/hand_simd.rs"]
mod hand_simd;
#[path = "shared/mod.rs"]
mod shared;
use shared::keep;

/// One record: the model with its parameters (and their constants), the state and the loads.
struct Case<M: KaneModel<NQ, NU, NB>, const NQ: usize, const NU: usize, const NB: usize> {
    model: M,
    constants: M::Constants,
    q: SVector<f64, NQ>,
    u: SVector<f64, NU>,
    loads: Loads<NB>,
}

/// The records of `file`, `params` naming the parameters in record order (then Omega).
fn cases<M, const NQ: usize, const NU: usize, const NB: usize>(
    file: &str,
    params: &[&str],
    rate: &str,
) -> Vec<Case<M, NQ, NU, NB>>
where
    M: KaneModel<NQ, NU, NB> + Default,
{
    let bytes = std::fs::read(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("data")
            .join(file),
    )
    .expect("benches/data holds the anchor's states");
    let values: Vec<f64> = bytes
        .chunks_exact(8)
        .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
        .collect();
    let stride = NQ + NU + params.len() + 1 + 6 * NB;
    assert_eq!(values.len(), 64 * stride, "{file}: 64 records of {stride}");
    values
        .chunks_exact(stride)
        .map(|r| {
            let mut model = M::default();
            for (k, p) in params.iter().enumerate() {
                assert!(model.set_parameter(p, r[NQ + NU + k]));
            }
            assert!(model.set_parameter(rate, r[NQ + NU + params.len()]));
            let l = &r[NQ + NU + params.len() + 1..];
            let v = |i: usize| Vector3::new(l[i], l[i + 1], l[i + 2]);
            Case {
                constants: model.constants(),
                model,
                q: SVector::from_column_slice(&r[..NQ]),
                u: SVector::from_column_slice(&r[NQ..NQ + NU]),
                loads: Loads {
                    force: std::array::from_fn(|b| v(6 * b)),
                    torque: std::array::from_fn(|b| v(6 * b + 3)),
                    joint: [],
                },
            }
        })
        .collect()
}

/// Times `derivatives` and `derivatives_prepared` over the records, each result kept where it
/// was written ([`keep`]).
fn ring<M, const NQ: usize, const NU: usize, const NB: usize>(
    c: &mut Criterion,
    name: &str,
    cases: &[Case<M, NQ, NU, NB>],
) where
    M: KaneModel<NQ, NU, NB>,
{
    let mut i = 0usize;
    c.bench_function(name, |b| {
        b.iter(|| {
            let k = &cases[i & 63];
            i = i.wrapping_add(1);
            keep(
                k.model
                    .derivatives(black_box(&k.q), black_box(&k.u), |_| k.loads),
            );
        })
    });
    // The same with each record's parameter-only quantities prepared once, as an integrator
    // over a trajectory uses them.
    c.bench_function(&format!("{name}_prepared"), |b| {
        b.iter(|| {
            let k = &cases[i & 63];
            i = i.wrapping_add(1);
            keep(k.model.derivatives_prepared(
                black_box(&k.constants),
                black_box(&k.q),
                black_box(&k.u),
                |_| k.loads,
            ));
        })
    });
    // And written into one array, as the coupled system writes its state derivative (and the
    // anchor its output array).
    let mut out = [0.0f64; 64];
    c.bench_function(&format!("{name}_prepared_into"), |b| {
        b.iter(|| {
            let k = &cases[i & 63];
            i = i.wrapping_add(1);
            k.model.derivatives_into(
                black_box(&k.constants),
                black_box(&k.q),
                black_box(&k.u),
                |_| k.loads,
                &mut out,
            );
            black_box(&out);
        })
    });
}

fn benches(c: &mut Criterion) {
    let two = cases::<TwoBody, 8, 7, 2>(
        "states_two_body.bin",
        &[
            "m_b", "m_r", "ib1", "ib2", "ib3", "ir1", "ir2", "ir3", "s1", "s2", "s3", "j1", "j2",
            "j3",
        ],
        "omega",
    );
    let rigid =
        cases::<RigidBody, 7, 6, 1>("states_rigid_body.bin", &["m", "i1", "i2", "i3"], "omega");
    ring(c, "anchor_states/rigid_body_rhs", &rigid);
    ring(c, "anchor_states/two_body_rhs", &two);
    #[cfg(target_arch = "x86_64")]
    if is_x86_feature_detected!("avx2") {
        hand_vectorised(c, &rigid);
        hand_vectorised_by_value(c, &rigid);
        hand_vectorised_into(c, &rigid);
    }
}

/// The bound: the rigid body's right-hand side in hand-written AVX2 over the same records
/// (README, Performance), checked against the generated code first.
#[cfg(target_arch = "x86_64")]
fn hand_vectorised(c: &mut Criterion, rigid: &[Case<RigidBody, 7, 6, 1>]) {
    use hand_simd::STRIDE;
    let mut records = vec![0.0; 64 * STRIDE + 8];
    for (r, case) in records.chunks_exact_mut(STRIDE).zip(rigid) {
        r[..7].copy_from_slice(case.q.as_slice());
        r[7..13].copy_from_slice(case.u.as_slice());
        let m = &case.model;
        r[13..18].copy_from_slice(&[m.m, m.i1, m.i2, m.i3, m.omega]);
        r[18..21].copy_from_slice(case.loads.force[0].as_slice());
        r[21..24].copy_from_slice(case.loads.torque[0].as_slice());
    }
    let prepared = prepare_hand(rigid);
    check_hand(rigid, "padded", |k| {
        let mut out = [0.0; 16];
        // SAFETY: AVX2 was detected; the record is followed by 8 padding values, out has 16.
        unsafe {
            hand_simd::rhs(
                records.as_ptr().add(k * STRIDE),
                &prepared[k],
                out.as_mut_ptr(),
            )
        };
        SVector::from_column_slice(&out[..13])
    });
    let mut i = 0usize;
    let mut out = [0.0f64; 16];
    c.bench_function("anchor_states/rigid_body_rhs_hand_avx2", |b| {
        b.iter(|| {
            let k = i & 63;
            i = i.wrapping_add(1);
            // SAFETY: as above.
            unsafe {
                hand_simd::rhs(
                    black_box(records.as_ptr().add(k * STRIDE)),
                    black_box(&prepared[k]),
                    out.as_mut_ptr(),
                )
            };
            black_box(&out);
        })
    });
}

/// The hand-vectorised right-hand side behind kane's present interface (`SVector`s in and out),
/// checked against the generated code first: what that interface costs vector code.
#[cfg(target_arch = "x86_64")]
fn hand_vectorised_by_value(c: &mut Criterion, rigid: &[Case<RigidBody, 7, 6, 1>]) {
    let prepared = prepare_hand(rigid);
    check_hand(rigid, "by value", |k| {
        let case = &rigid[k];
        // SAFETY: AVX2 was detected (the caller's condition).
        let (qd, ud) =
            unsafe { hand_simd::rhs_by_value(&case.q, &case.u, &case.loads, &prepared[k]) };
        let mut out = SVector::<f64, 13>::zeros();
        out.fixed_rows_mut::<7>(0).copy_from(&qd);
        out.fixed_rows_mut::<6>(7).copy_from(&ud);
        out
    });
    let mut i = 0usize;
    c.bench_function("anchor_states/rigid_body_rhs_hand_avx2_by_value", |b| {
        b.iter(|| {
            let k = i & 63;
            i = i.wrapping_add(1);
            let case = &rigid[k];
            // SAFETY: as above.
            keep(unsafe {
                hand_simd::rhs_by_value(
                    black_box(&case.q),
                    black_box(&case.u),
                    &case.loads,
                    black_box(&prepared[k]),
                )
            });
        })
    });
}

/// The same from the `SVector`s into one 13-value derivative, every load and store four values
/// wide and in bounds: what the layout costs once the results need not be split.
#[cfg(target_arch = "x86_64")]
fn hand_vectorised_into(c: &mut Criterion, rigid: &[Case<RigidBody, 7, 6, 1>]) {
    let prepared = prepare_hand(rigid);
    let into =
        |case: &Case<RigidBody, 7, 6, 1>, p: &hand_simd::Prepared, out: &mut SVector<f64, 13>| {
            // SAFETY: AVX2 was detected (the caller's condition).
            unsafe { hand_simd::rhs_into(&case.q, &case.u, &case.loads, p, out) }
        };
    check_hand(rigid, "into", |k| {
        let mut out = SVector::<f64, 13>::zeros();
        into(&rigid[k], &prepared[k], &mut out);
        out
    });
    let mut i = 0usize;
    let mut out = SVector::<f64, 13>::zeros();
    c.bench_function("anchor_states/rigid_body_rhs_hand_avx2_into", |b| {
        b.iter(|| {
            let k = i & 63;
            i = i.wrapping_add(1);
            into(black_box(&rigid[k]), black_box(&prepared[k]), &mut out);
            black_box(&out);
        })
    });
}

/// Each record's parameter-only values for the hand-written code.
#[cfg(target_arch = "x86_64")]
fn prepare_hand(rigid: &[Case<RigidBody, 7, 6, 1>]) -> Vec<hand_simd::Prepared> {
    rigid
        .iter()
        .map(|k| {
            hand_simd::Prepared::new(k.model.m, k.model.i1, k.model.i2, k.model.i3, k.model.omega)
        })
        .collect()
}

/// Asserts that `rhs(k)` (q' and u' of record `k` in one array) agrees with the generated code
/// on every record.
#[cfg(target_arch = "x86_64")]
fn check_hand(
    rigid: &[Case<RigidBody, 7, 6, 1>],
    name: &str,
    rhs: impl Fn(usize) -> SVector<f64, 13>,
) {
    for (k, case) in rigid.iter().enumerate() {
        let (qd, ud) = case
            .model
            .derivatives_prepared(&case.constants, &case.q, &case.u, |_| case.loads);
        let out = rhs(k);
        let scale = qd.amax().max(ud.amax());
        for (i, want) in qd.iter().chain(ud.iter()).enumerate() {
            assert!(
                (out[i] - want).abs() <= 1e-12 * scale,
                "{name}: record {k}, output {i}"
            );
        }
    }
}

criterion_group!(anchor, benches);
criterion_main!(anchor);
