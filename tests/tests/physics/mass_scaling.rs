//! Scaling every mass and inertia by the same factor, with loads that scale with them (gravity
//! forces with mass, gravity-gradient torques with inertia), leaves u' unchanged (docs/MODEL.md §7).

use kane_models::TwoBody;
use kane_runtime::nalgebra::{SVector, Vector3};
use kane_runtime::{KaneModel, Loads};
use kane_tests::sample::Sample;

fn rods(scale: f64) -> TwoBody {
    let m = 100.0 * scale;
    let (transverse, axial) = (m * (3.0 * 0.01 + 100.0) / 12.0, m * 0.01 / 2.0);
    TwoBody {
        omega: 2.6653e-6,
        m_b: m,
        m_r: 0.7 * m,
        ib1: transverse,
        ib2: 1.1 * transverse,
        ib3: axial,
        ir1: 0.7 * transverse,
        ir2: 0.7 * transverse,
        ir3: 0.7 * axial,
        s1: 0.01,
        s2: -0.02,
        s3: 5.0,
        j1: 0.03,
        j2: 0.0,
        j3: 5.0,
    }
}

#[test]
fn udot_is_invariant_under_mass_scaling() {
    let mut rng = Sample::new(3);
    for _ in 0..20 {
        let e = rng.euler_parameters();
        let q = SVector::<f64, 8>::from([
            e[0],
            e[1],
            e[2],
            e[3],
            rng.range(-3.0, 3.0),
            10.0,
            -20.0,
            5.0,
        ]);
        let u = SVector::<f64, 7>::from_fn(|i, _| {
            rng.range(-0.5, 0.5) * if i >= 4 { 10.0 } else { 1.0 }
        });
        // Per unit mass and per unit inertia load patterns.
        let accel = [Vector3::from(rng.vec3(1e-3)), Vector3::from(rng.vec3(1e-3))];
        let alpha = [Vector3::from(rng.vec3(1e-6)), Vector3::from(rng.vec3(1e-6))];
        let udot = |k: f64| {
            let model = rods(k);
            let mp = model.mass_properties();
            let loads = Loads {
                force: [accel[0] * mp[0].mass, accel[1] * mp[1].mass],
                torque: [mp[0].inertia * alpha[0], mp[1].inertia * alpha[1]],
                joint: [],
            };
            model.derivatives(&q, &u, |_| loads).1
        };
        let (base, scaled) = (udot(1.0), udot(37.5));
        // Scaling by 37.5 changes the rounding of every product; 1e-12 relative bounds that.
        assert!(
            (base - scaled).norm() <= 1e-12 * base.norm(),
            "{base} vs {scaled}"
        );
    }
}
