//! The guards of a coupled run, through the runtime API: every early stop returns what was
//! computed with its reason (collision, step budget, stalled rectification, interrupt), and
//! bounds already exceeded at the start act at the start.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use kane_models::RigidBody;
use kane_runtime::constants::{omega_rad_s, L_STAR_M, MU};
use kane_runtime::coupled::simulate::{CRAWL_FACTOR, CRAWL_WINDOW, MAX_STALLED_RECTIFICATIONS};
use kane_runtime::coupled::{
    run, CoupledSystem, CoupledTolerances, InitialConditions, Primary, ReferenceSource, RunOptions,
    RunResult, StopReason,
};
use kane_runtime::cr3bp::{Cr3bp, Dynamics, State};
use kane_runtime::loads::{Environment, SailEnvironment};
use kane_runtime::nalgebra::{SVector, Vector3};
use kane_runtime::KaneModel;

const NX: usize = 6 + 7 + 6;

fn body() -> RigidBody {
    let mut m = RigidBody::default();
    for (k, v) in [("m", 100.0), ("i1", 7.083), ("i2", 11.333), ("i3", 12.417)] {
        m.set_parameter(k, v);
    }
    m.set_parameter("omega", omega_rad_s());
    m
}

/// Flies the rigid body from `reference` (nondimensional) with G* at `delta_m` from O for
/// `days`, with `edit` applied to the options.
fn fly(
    reference: [f64; 6],
    delta_m: [f64; 3],
    environment: Environment,
    days: f64,
    edit: impl FnOnce(&mut RunOptions<NX>),
) -> RunResult<7, 6> {
    let initial = InitialConditions {
        delta: Vector3::from(delta_m),
        ..InitialConditions::default()
    };
    fly_from(reference, initial, environment, days, edit)
}

/// [`fly`] from any initial conditions.
fn fly_from(
    reference: [f64; 6],
    initial: InitialConditions,
    environment: Environment,
    days: f64,
    edit: impl FnOnce(&mut RunOptions<NX>),
) -> RunResult<7, 6> {
    let system = CoupledSystem::new(
        body(),
        environment,
        ReferenceSource::Integrated(Dynamics::natural(Cr3bp::default())),
    )
    .unwrap();
    let root = RigidBody::FLOATING_ROOT.unwrap();
    let (q, u) = initial.state(system.model(), &root, SVector::zeros(), SVector::zeros());
    let y0 = system.join::<NX>(&State::from(reference), &q, &u).unwrap();
    let t_end = days * 86_400.0;
    let mut opts = RunOptions {
        t0: 0.0,
        t_end,
        tolerances: CoupledTolerances::default().per_component::<7, 6, NX>(&root),
        output_times: (0..=100).map(|k| t_end * k as f64 / 100.0).collect(),
        max_delta_m: None,
        rectify_above_m: None,
        max_steps: 1_000_000,
        interrupt: None,
    };
    edit(&mut opts);
    run(&system, y0, &opts, &mut |_| {}).unwrap()
}

const NEAR_L1: [f64; 6] = [0.8369, 0.0, 0.0, 0.0, 0.0, 0.0];

#[test]
fn a_fall_into_the_moon_stops_at_its_surface() {
    let r = fly(
        [0.95, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.0; 3],
        Environment::default(),
        10.0,
        |_| {},
    );
    let StopReason::Collision { t, primary, .. } = r.stop else {
        panic!("{:?}", r.stop);
    };
    assert_eq!(primary, Primary::Moon);
    assert_eq!(r.last.t, t);
    let d = ((r.last.reference[0] - (1.0 - MU)).powi(2) + r.last.reference[1].powi(2)).sqrt();
    eprintln!(
        "collision at {:.9} km from the Moon's center",
        d * L_STAR_M / 1e3
    );
    // The event is located on the step's dense output by root finding (measured: at the surface
    // to 1e-9 km); 1 mm is far above that and far below the ~2 km the body falls per second
    // there, so a collision reported at a step's end instead of on the surface fails it.
    assert!(
        (d * L_STAR_M / 1e3 - 1737.4).abs() < 1e-6,
        "{} km",
        d * L_STAR_M / 1e3
    );
    assert!(!r.samples.is_empty() && r.samples.iter().all(|s| s.t <= t));
}

#[test]
fn a_start_inside_a_primary_is_a_collision_at_the_start() {
    let r = fly(
        [-MU, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.0; 3],
        Environment::default(),
        1.0,
        |_| {},
    );
    assert!(
        matches!(
            r.stop,
            StopReason::Collision {
                t: 0.0,
                primary: Primary::Earth,
                ..
            }
        ),
        "{:?}",
        r.stop
    );
}

#[test]
fn the_step_budget_returns_the_samples_so_far() {
    let r = fly(NEAR_L1, [0.0; 3], Environment::default(), 10.0, |o| {
        o.max_steps = 20
    });
    assert!(
        matches!(r.stop, StopReason::MaxSteps { max_steps: 20, .. }),
        "{:?}",
        r.stop
    );
    assert!(r.stop.is_partial());
    assert!(r.last.t > 0.0 && r.last.t < 10.0 * 86_400.0);
}

#[test]
fn a_run_whose_steps_cannot_finish_within_the_budget_stops_crawling() {
    // Tumbling at 10 rad/s, the body needs steps of a fraction of a second: 100 days would take
    // millions of them against a budget of 50 000, which the guard sees after its first
    // window of 10 000 steps instead of after the whole budget.
    let initial = InitialConditions {
        angular_velocity: Vector3::new(10.0, 0.3, -0.2),
        ..InitialConditions::default()
    };
    let r = fly_from(NEAR_L1, initial, Environment::default(), 100.0, |o| {
        o.max_steps = 50_000;
    });
    let StopReason::Crawling {
        t,
        step_s,
        projected,
    } = r.stop
    else {
        panic!("{:?}", r.stop);
    };
    assert_eq!(
        r.stats.accepted, CRAWL_WINDOW,
        "checked after the first window"
    );
    assert!(r.stop.is_partial());
    assert_eq!(r.last.t, t);
    assert!(
        (t / CRAWL_WINDOW as f64 - step_s).abs() < 1e-9 * step_s,
        "the window's mean step"
    );
    assert!(projected > CRAWL_FACTOR * 50_000.0, "{projected}");
    assert!((projected - (100.0 * 86_400.0 - t) / step_s).abs() < 1e-6 * projected);
}

#[test]
fn an_interrupt_ends_the_run_after_the_current_step() {
    let flag = Arc::new(AtomicBool::new(true));
    let r = fly(NEAR_L1, [0.0; 3], Environment::default(), 10.0, |o| {
        o.interrupt = Some(flag.clone())
    });
    assert!(
        matches!(r.stop, StopReason::Interrupted { .. }),
        "{:?}",
        r.stop
    );
    assert_eq!(r.stats.accepted, 1);
}

#[test]
fn bounds_exceeded_at_the_start_act_at_the_start() {
    let r = fly(
        NEAR_L1,
        [5000.0, 0.0, 0.0],
        Environment::default(),
        1.0,
        |o| o.max_delta_m = Some(1000.0),
    );
    assert!(
        matches!(r.stop, StopReason::DeltaExceeded { t: 0.0, .. }),
        "{:?}",
        r.stop
    );
    let r = fly(
        NEAR_L1,
        [5000.0, 0.0, 0.0],
        Environment::default(),
        0.01,
        |o| o.rectify_above_m = Some(1000.0),
    );
    assert_eq!(r.rectifications.first(), Some(&0.0));
    assert_eq!(r.stop, StopReason::Finished);
}

#[test]
fn rectifications_without_progress_stop_the_run() {
    // A sail the natural reference does not have: |delta| grows from 0 at once, and a 1 nm
    // threshold is crossed on every step.
    let sail = Environment {
        sail: Some(SailEnvironment {
            ac: 0.05,
            reference: None,
        }),
        ..Environment::default()
    };
    let r = fly(NEAR_L1, [0.0; 3], sail, 10.0, |o| {
        o.rectify_above_m = Some(1e-9)
    });
    assert!(
        matches!(r.stop, StopReason::RectificationStalled { .. }),
        "{:?}",
        r.stop
    );
    assert!(r.rectifications.len() >= MAX_STALLED_RECTIFICATIONS);
    assert!(r.last.t < 10.0 * 86_400.0);
}
