//! Benches of the named models: the cart-pole's warm MPC step (solve and
//! sweep, N = 40, as the daemon takes it once per sampling period), and the
//! unicycle's warm DDP with automatic against hand-written derivatives.

use criterion::{BatchSize, Criterion};
use nalgebra::{SMatrix, SVector};
use rhcd::model::{Auto, CartPole, Unicycle, UnicycleParams};
use rhcd::ne::{Gains, sweep};
use rhcd::ocp::{
    DdpSettings, DdpSolver, ModelCost, OutputCost, Problem, Rk4, Solution, Solver, TerminalWeight,
};
use std::hint::black_box;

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
    let mut solver = DdpSolver::new(40, 0.02, settings(1));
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
}

/// The unicycle's warm DDP at N = 500 with its hand-written derivatives and
/// with automatic ones, on the same problem from the same warm start.
pub fn unicycle_derivatives(c: &mut Criterion) {
    let m = Unicycle {
        params: UnicycleParams {
            mass: 4.0,
            inertia: 0.08,
            la: 0.25,
        },
    };
    let cost = OutputCost {
        model: m,
        q: SMatrix::identity(),
        r: SMatrix::identity(),
        p: SMatrix::identity() * 5.0,
        dt: 0.01,
    };
    let x0 = m.from_output(
        &nalgebra::Vector4::new(6.0, 2.0, 5.0, -4.0),
        -1.1071487177940904,
    );
    let hand = Problem::new(Rk4::new(m, 0.01), cost, 500);
    let auto = Problem::new(Rk4::new(Auto::<Unicycle, 5, 4>::new(m), 0.01), cost, 500);
    let mut solver = DdpSolver::new(500, 0.01, settings(50));
    let mut first = Solution::zeros(500, 0.01);
    solver.solve(&hand, &x0, &mut first, &|| false).unwrap();
    let after_first = solver.clone();
    let x_next = first.x[50] + SVector::<f64, 5>::from([0.1, -0.1, 0.05, 0.1, -0.1]);
    c.bench_function("ddp_unicycle_warm_hand/N=500", |b| {
        b.iter_batched(
            || (after_first.clone(), first.clone()),
            |(mut s, mut out)| {
                s.solve(&hand, black_box(&x_next), &mut out, &|| false)
                    .unwrap()
            },
            BatchSize::LargeInput,
        )
    });
    c.bench_function("ddp_unicycle_warm_auto/N=500", |b| {
        b.iter_batched(
            || (after_first.clone(), first.clone()),
            |(mut s, mut out)| {
                s.solve(&auto, black_box(&x_next), &mut out, &|| false)
                    .unwrap()
            },
            BatchSize::LargeInput,
        )
    });
}
