//! The coupled speed case without the command line: `scenarios/speed_rotor_offset_10rad_s.json`
//! (the stacked rods with the rotor's center 1 cm off the joint axis, spinning at 10 rad/s about
//! the northern L1 halo of Az = 5000 km, nutation 5 deg, gravity and gravity gradient) for a
//! given number of revolutions. Prints the step statistics, the wall time per evaluation, the
//! end state to 17 digits and the coupled Jacobi drift, so the cost per evaluation can be
//! profiled (callgrind) and a change checked against the previous end state.
//!
//! `cargo run --release -p kane-models --example coupled_speed -- [revolutions] [stored]`
use std::time::Instant;

use kane_models::TwoBody;
use kane_runtime::attitude::{dcm_from_323, euler_parameters_from_dcm};
use kane_runtime::constants::{omega_rad_s, t_star_s};
use kane_runtime::coupled::{
    run, CoupledSystem, CoupledTolerances, InitialConditions, ReferenceSource, RunOptions,
    RunResult,
};
use kane_runtime::cr3bp::{halo_orbit, Branch, Cr3bp, LibrationPoint, ReferenceTrajectory};
use kane_runtime::loads::Environment;
use kane_runtime::nalgebra::SVector;
use kane_runtime::KaneModel;

/// Samples over the run (the Jacobi drift is their largest deviation).
const SAMPLES: usize = 20;

fn main() {
    let mut args = std::env::args().skip(1);
    let revolutions: f64 = args
        .next()
        .map_or(0.001, |a| a.parse().expect("revolutions"));
    let stored = args.next().is_some_and(|a| a == "stored");
    let orbit = halo_orbit(
        &Cr3bp::default(),
        LibrationPoint::L1,
        Branch::Northern,
        5000.0,
    )
    .expect("the Az = 5000 km halo");
    let mut model = TwoBody::stacked_rods(omega_rad_s());
    model.j1 = 0.01;
    let reference = if stored {
        ReferenceSource::Stored(ReferenceTrajectory::periodic(&orbit).expect("stored reference"))
    } else {
        ReferenceSource::Integrated(orbit.dynamics)
    };
    let system = CoupledSystem::new(model, Environment::default(), reference).expect("system");
    let root = TwoBody::FLOATING_ROOT.expect("a floating root");
    let initial = InitialConditions {
        orientation: euler_parameters_from_dcm(&dcm_from_323([0.0, 5f64.to_radians(), 0.0])),
        ..InitialConditions::default()
    };
    let mut u = SVector::zeros();
    u[3] = 10.0;
    let (q, u) = initial.state(system.model(), &root, SVector::zeros(), u);
    let t_end = revolutions * orbit.period * t_star_s();
    let outputs = (0..=SAMPLES)
        .map(|k| t_end * k as f64 / SAMPLES as f64)
        .collect();
    let start = Instant::now();
    let result = if stored {
        fly::<15>(&system, &orbit.state0, &q, &u, t_end, outputs)
    } else {
        fly::<21>(&system, &orbit.state0, &q, &u, t_end, outputs)
    };
    let wall = start.elapsed().as_secs_f64();
    let s = result.stats;
    println!(
        "{revolutions} rev ({}): {} steps, {} rejected, {} evaluations, {:.3} s, {:.1} ns/evaluation",
        if stored { "stored" } else { "integrated" },
        s.accepted,
        s.rejected,
        s.evaluations,
        wall,
        wall * 1e9 / s.evaluations as f64
    );
    let last = &result.last;
    println!("q = {}", digits(last.q.as_slice()));
    println!("u = {}", digits(last.u.as_slice()));
    let j0 = system.coupled_jacobi(&result.samples[0]).expect("J");
    let drift = result
        .samples
        .iter()
        .map(|s| ((system.coupled_jacobi(s).expect("J") - j0) / j0.abs()).abs())
        .fold(0.0, f64::max);
    println!("coupled Jacobi drift {drift:.6e}");
}

/// Runs the system from the halo's initial state and (q, u) for `t_end` seconds with the default
/// tolerances; `NX` is 21 with the reference integrated, 15 with it stored.
fn fly<const NX: usize>(
    system: &CoupledSystem<TwoBody, 8, 7, 2>,
    reference: &kane_runtime::cr3bp::State,
    q: &SVector<f64, 8>,
    u: &SVector<f64, 7>,
    t_end: f64,
    output_times: Vec<f64>,
) -> RunResult<8, 7> {
    let root = TwoBody::FLOATING_ROOT.expect("a floating root");
    let y0 = system.join::<NX>(reference, q, u).expect("layout");
    let opts = RunOptions {
        t0: 0.0,
        t_end,
        tolerances: CoupledTolerances::default().per_component::<8, 7, NX>(&root),
        output_times,
        max_delta_m: None,
        rectify_above_m: None,
        max_steps: 50_000_000,
        interrupt: None,
    };
    run(system, y0, &opts, &mut |_| {}).expect("run")
}

/// Every value to 17 significant digits.
fn digits(v: &[f64]) -> String {
    let all: Vec<String> = v.iter().map(|x| format!("{x:.16e}")).collect();
    all.join(" ")
}
