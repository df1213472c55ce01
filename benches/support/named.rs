//! Benches of the named models: the cart-pole's warm MPC step (solve and
//! sweep, N = 40, as the daemon takes it once per sampling period), and the
//! unicycle's warm DDP with automatic against hand-written derivatives.

use criterion::{BatchSize, Criterion};
use nalgebra::{SMatrix, SVector};
use rhcd::assemble::{design, unicycle};
use rhcd::config::{Config, raw::Overrides};
use rhcd::model::{Auto, CartPole, Unicycle};
use rhcd::ne::{Gains, sweep};
use rhcd::ocp::{
    DdpSettings, DdpSolver, Discretization, ModelCost, Problem, Rk4, Solution, Solver,
    TerminalWeight,
};
use std::hint::black_box;
use std::path::Path;

/// The daemon's DDP settings for a plan every `shift` grid steps.
fn settings(shift: usize) -> DdpSettings {
    DdpSettings {
        max_iterations: 200,
        tolerance: 1e-10,
        warm_shift: Some(shift),
        ..Default::default()
    }
}

/// config/cartpole.toml's problem: N = 40 steps of 0.02 s from hanging down.
pub fn cartpole(c: &mut Criterion) {
    let q = SMatrix::<f64, 4, 4>::from_diagonal(&SVector::from([1e3, 1e3, 1e-2, 1e-2]));
    let r = SMatrix::<f64, 1, 1>::new(1e-2);
    let cost = ModelCost::new(
        CartPole::default(),
        q,
        r,
        TerminalWeight::Output(q),
        0.02,
        &SVector::zeros(),
    );
    let bounds = rhcd::ocp::InputBounds {
        lo: SVector::from([-80.0]),
        hi: SVector::from([80.0]),
    };
    let prob = Problem::new(
        Rk4::new(Auto::<CartPole, 4, 4>::new(CartPole::default()), 0.02),
        cost,
        40,
    )
    .with_bounds(Some(bounds));
    let x0 = SVector::from([0.0, std::f64::consts::PI, 0.0, 0.0]);
    // As src/assemble/named.rs builds it: Gauss-Newton steps, refined to
    // the KKT tolerance.
    let named = DdpSettings {
        gauss_newton: true,
        refine: true,
        ..settings(1)
    };
    let mut solver = DdpSolver::new(40, 0.02, named);
    let mut first = Solution::zeros(40, 0.02);
    solver.solve(&prob, &x0, &mut first, &|| false).unwrap();
    let after_first = solver.clone();
    // One period on, off the prediction as a 10 % heavier cart leaves it.
    let x_next = first.x[1] + SVector::from([0.001, -0.01, 0.01, -0.05]);
    let mut gains = Gains::zeros(40);
    c.bench_function("cartpole_warm_step/N=40", |b| {
        b.iter_batched(
            || (after_first.clone(), first.clone()),
            |(mut solver, mut out)| {
                solver
                    .solve(&prob, black_box(&x_next), &mut out, &|| false)
                    .unwrap();
                sweep(&prob, &out, &mut gains).unwrap();
            },
            BatchSize::LargeInput,
        )
    });
    // The solve alone, as a peer DDP without an NE sweep is timed in its
    // own closed loop: the sweep's exact second derivatives of the dynamics
    // are a large share of the step.
    c.bench_function("cartpole_warm_solve/N=40", |b| {
        b.iter_batched(
            || (after_first.clone(), first.clone()),
            |(mut solver, mut out)| {
                solver
                    .solve(&prob, black_box(&x_next), &mut out, &|| false)
                    .unwrap();
            },
            BatchSize::LargeInput,
        )
    });
}

/// The unicycle's warm DDP at N = 500 (config/unicycle-nonlinear.toml at
/// Δ = 0.01 s, as `ddp_unicycle_warm/N=500`) with its hand-written
/// derivatives and with automatic ones, on the same problem from the same
/// warm start.
pub fn unicycle_derivatives(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("config/unicycle-nonlinear.toml");
    let text = std::fs::read_to_string(path)
        .unwrap()
        .replace("step = 0.05", "step = 0.01");
    let cfg = Config::parse(&text, "unicycle-nonlinear.toml", &Overrides::default()).unwrap();
    let d = design(&cfg).unwrap();
    let hand = unicycle::problem(&cfg, &d);
    let m = hand.cost.model;
    let auto = Problem::new(
        Rk4::new(Auto::<Unicycle, 5, 4>::new(m), hand.dynamics.dt()),
        hand.cost,
        hand.steps,
    );
    let x0 = m.from_output(
        &nalgebra::Vector4::new(6.0, 2.0, 5.0, -4.0),
        -1.1071487177940904,
    );
    // A cold solve on the fine grid leaves the solver as the daemon's is
    // after its first plan: previous inputs, states and feedback gains.
    let mut first = Solution::zeros(hand.steps, hand.dynamics.dt());
    let mut warm = unicycle::fine_solver(&cfg, &d);
    warm.solve(&hand, &x0, &mut first, &|| false).unwrap();
    let x_next = first.x[50] + SVector::<f64, 5>::from([0.1, -0.1, 0.05, 0.1, -0.1]);
    c.bench_function("ddp_unicycle_warm_hand/N=500", |b| {
        b.iter_batched(
            || (warm.clone(), first.clone()),
            |(mut s, mut out)| {
                s.solve(&hand, black_box(&x_next), &mut out, &|| false)
                    .unwrap()
            },
            BatchSize::LargeInput,
        )
    });
    c.bench_function("ddp_unicycle_warm_auto/N=500", |b| {
        b.iter_batched(
            || (warm.clone(), first.clone()),
            |(mut s, mut out)| {
                s.solve(&auto, black_box(&x_next), &mut out, &|| false)
                    .unwrap()
            },
            BatchSize::LargeInput,
        )
    });
}
