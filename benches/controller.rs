//! Criterion benches of the controller's hot paths on the paper's problem.
//!
//! `cargo bench --bench controller`; compare medians and ratios within one run.

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};

#[path = "support/lq_qp.rs"]
mod lq_qp;
#[path = "support/named.rs"]
mod named;
#[path = "support/nmpc_cases.rs"]
mod nmpc_cases;
#[path = "support/trajectory.rs"]
mod trajectory;
use nalgebra::SVector;
use rhcd::assemble::{design, paper, unicycle};
use rhcd::config::{Config, raw::Overrides};
use rhcd::control::{FastLoop, Plan, Planner};
use rhcd::ne::{Gains, correction, sweep};
use rhcd::ocp::{Discretization, RiccatiSolver, Solution, Solver};
use std::hint::black_box;
use std::path::Path;

fn config(step: &str) -> Config {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("config/paper.toml");
    let text = std::fs::read_to_string(path).unwrap();
    Config::parse(
        &text.replace("step = 0.05", step),
        "paper.toml",
        &Overrides::default(),
    )
    .unwrap()
}

fn ocp(c: &mut Criterion) {
    let x0 = SVector::<f64, 4>::from([6.0, 2.0, 5.0, -4.0]);
    for (n, step) in [(100, "step = 0.05"), (500, "step = 0.01")] {
        let cfg = config(step);
        let prob = paper::problem(&cfg, &design(&cfg).unwrap());
        let mut sol = Solution::zeros(prob.steps, prob.dynamics.dt());
        let mut gains = Gains::zeros(prob.steps);
        c.bench_function(&format!("lq_solve_and_sweep_from_scratch/N={n}"), |b| {
            b.iter(|| {
                let mut solver = RiccatiSolver::new(&prob).unwrap();
                solver
                    .solve(&prob, black_box(&x0), &mut sol, &|| false)
                    .unwrap();
                sweep(&prob, &sol, &mut gains).unwrap();
            })
        });
        // The peer, on the same problem, after checking it agrees with us.
        let mut qp = lq_qp::LqQp::new(&prob);
        let x0a = [6.0, 2.0, 5.0, -4.0];
        let theirs = qp.first_input(&x0a);
        let mut solver = RiccatiSolver::new(&prob).unwrap();
        solver.solve(&prob, &x0, &mut sol, &|| false).unwrap();
        let gap = (sol.u[0][0] - theirs[0])
            .abs()
            .max((sol.u[0][1] - theirs[1]).abs());
        assert!(gap <= 1e-6, "Clarabel's u0 differs from ours by {gap}");
        c.bench_function(&format!("peer_clarabel_qp/N={n}"), |b| {
            b.iter(|| qp.first_input(black_box(&x0a)))
        });
        c.bench_function(&format!("lq_solve_riccati_cached/N={n}"), |b| {
            b.iter(|| {
                solver
                    .solve(&prob, black_box(&x0), &mut sol, &|| false)
                    .unwrap()
            })
        });
        c.bench_function(&format!("ne_sweep/N={n}"), |b| {
            b.iter(|| sweep(&prob, black_box(&sol), &mut gains).unwrap())
        });
        c.bench_function(&format!("lq_solve_and_sweep_riccati_cached/N={n}"), |b| {
            b.iter(|| {
                solver
                    .solve(&prob, black_box(&x0), &mut sol, &|| false)
                    .unwrap();
                sweep(&prob, &sol, &mut gains).unwrap();
            })
        });
    }
}

fn fast_path(c: &mut Criterion) {
    let cfg = config("step = 0.05");
    let loop_config = paper::paper_loop_config(&cfg, &design(&cfg).unwrap());
    let mut opt = paper::optimizer(&cfg, &design(&cfg).unwrap(), loop_config.clone()).unwrap();
    let mut plan = Box::new(Plan::new(&cfg.grid));
    let x0 = SVector::<f64, 4>::from([6.0, 2.0, 5.0, -4.0]);
    let mut fast = FastLoop::new(loop_config.clone());
    let req = fast.request(0, x0);
    opt.plan(&req, &mut plan, &|| false).unwrap();
    let dx = SVector::<f64, 4>::from([0.01, -0.02, 0.03, 0.0]);
    c.bench_function("correction_evaluation", |b| {
        b.iter(|| {
            let d = black_box(&dx);
            plan.solution.u[3]
                + correction::delta_u(&plan.gains, 3, &correction::propagate(&plan.gains, 2, d))
        })
    });
    let start = plan.start_tick;
    fast.offer(plan);
    let mut tick = start;
    let end = start + cfg.grid.steps as u64 * cfg.grid.ticks_per_step - 1;
    c.bench_function("fast_loop_tick", |b| {
        b.iter(|| {
            let (u, _) = fast.tick(tick, black_box(&x0));
            tick = if tick >= end { start + 1 } else { tick + 1 };
            u
        })
    });
}

fn handoff(c: &mut Criterion) {
    // One plan through the daemon's ring, offered, adopted at its start tick,
    // and the retired box back through the return ring.
    let cfg = config("step = 0.05");
    let loop_config = paper::paper_loop_config(&cfg, &design(&cfg).unwrap());
    let mut fast = FastLoop::new(loop_config.clone());
    let (mut tx, mut rx) = rtrb::RingBuffer::<Box<Plan<4, 2>>>::new(4);
    let (mut back_tx, mut back_rx) = rtrb::RingBuffer::<Box<Plan<4, 2>>>::new(4);
    let mut spare = Some(Box::new(Plan::new(&cfg.grid)));
    let x = SVector::<f64, 4>::from([6.0, 2.0, 5.0, -4.0]);
    let mut tick = 0u64;
    c.bench_function("plan_handoff", |b| {
        b.iter(|| {
            tick += loop_config.grid.ticks_per_interval;
            let mut plan = spare.take().unwrap();
            plan.start_tick = tick;
            tx.push(plan).unwrap();
            let plan = rx.pop().unwrap();
            assert!(fast.offer(plan).is_none());
            let (u, retired) = fast.tick(tick, black_box(&x));
            back_tx.push(retired.unwrap()).unwrap();
            spare = Some(back_rx.pop().unwrap());
            u
        })
    });
}

fn nonlinear(c: &mut Criterion) {
    // The direct unicycle OCP at N = 500 (Δ = 0.01 s): cold, and warm as in
    // the daemon (previous plan shifted by one period, new x₀
    // from the closed loop one period on).
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("config/unicycle-nonlinear.toml");
    let text = std::fs::read_to_string(path)
        .unwrap()
        .replace("step = 0.05", "step = 0.01");
    let cfg = Config::parse(&text, "unicycle-nonlinear.toml", &Overrides::default()).unwrap();
    let prob = unicycle::problem(&cfg, &design(&cfg).unwrap());
    let m = prob.cost.model;
    let x0 = m.from_output(
        &nalgebra::Vector4::new(6.0, 2.0, 5.0, -4.0),
        -1.1071487177940904,
    );
    let d = design(&cfg).unwrap();
    let mut sol = Solution::zeros(prob.steps, prob.dynamics.dt());
    // The daemon's solver, built fresh for each cold solve (outside the
    // timing): multi-start on the coarse grid, refined on the fine one.
    c.bench_function("ddp_unicycle_cold/N=500", |b| {
        b.iter_batched(
            || unicycle::solver(&cfg, &d),
            |mut solver| {
                solver
                    .solve(&prob, black_box(&x0), &mut sol, &|| false)
                    .unwrap()
            },
            BatchSize::LargeInput,
        )
    });
    // As the daemon does: the shifted plan, extended by the terminal law.
    let mut solver = unicycle::solver(&cfg, &d);
    solver.solve(&prob, &x0, &mut sol, &|| false).unwrap();
    let first = sol.clone();
    // The solver as the daemon leaves it after one plan: previous inputs,
    // states and feedback gains.
    let after_first = solver.clone();
    // One period on, off the prediction by a disturbance-sized error (|δx₀|
    // reaches 0.34 in the paper's example).
    let x_next = first.x[50] + nalgebra::SVector::<f64, 5>::from([0.1, -0.1, 0.05, 0.1, -0.1]);
    c.bench_function("ddp_unicycle_warm/N=500", |b| {
        b.iter_batched(
            || (after_first.clone(), first.clone()),
            |(mut solver, mut out)| {
                solver
                    .solve(&prob, black_box(&x_next), &mut out, &|| false)
                    .unwrap()
            },
            BatchSize::LargeInput,
        )
    });
    let mut gains = Gains::zeros(prob.steps);
    c.bench_function("ne_sweep_unicycle/N=500", |b| {
        b.iter(|| sweep(&prob, black_box(&first), &mut gains).unwrap())
    });
}

fn nmpc_cases(c: &mut Criterion) {
    // Every peer case (scripts/peer_nmpc.py times the same two steps): the
    // cold solve, and the warm MPC step after it — one sampling period on,
    // from the plan's state there perturbed by δ = (0.1, −0.1, 0.05, 0.1, −0.1).
    for case in nmpc_cases::cases() {
        let cfg = &case.config;
        let d = design(cfg).unwrap();
        let prob = unicycle::problem(cfg, &d);
        let x0 = prob
            .cost
            .model
            .from_output(&cfg.plant.initial_state, theta0(cfg));
        let mut sol = Solution::zeros(prob.steps, prob.dynamics.dt());
        c.bench_function(&format!("nmpc_cold/{}", case.name), |b| {
            b.iter_batched(
                || unicycle::solver(cfg, &d),
                |mut solver| {
                    solver
                        .solve(&prob, black_box(&x0), &mut sol, &|| false)
                        .unwrap()
                },
                BatchSize::LargeInput,
            )
        });
        let mut solver = unicycle::solver(cfg, &d);
        solver.solve(&prob, &x0, &mut sol, &|| false).unwrap();
        // What is timed reaches the peers' optimum (as tests/it/peer_nmpc.rs checks).
        assert!(sol.cost(&prob) <= case.best_cost * 1.001, "{}", case.name);
        if sol.cost(&prob) <= case.best_cost * (1.0 + 1e-6) {
            let du = (sol.u[0][0] - case.best_u0[0])
                .abs()
                .max((sol.u[0][1] - case.best_u0[1]).abs());
            assert!(du < 1e-3, "{}: u0", case.name);
        }
        let shift = cfg.grid.steps_per_interval();
        let x1 = sol.x[shift] + SVector::<f64, 5>::from([0.1, -0.1, 0.05, 0.1, -0.1]);
        let (after, first) = (solver.clone(), sol.clone());
        c.bench_function(&format!("nmpc_warm/{}", case.name), |b| {
            b.iter_batched(
                || (after.clone(), first.clone()),
                |(mut solver, mut out)| {
                    solver
                        .solve(&prob, black_box(&x1), &mut out, &|| false)
                        .unwrap()
                },
                BatchSize::LargeInput,
            )
        });
    }
}

/// θ(0) of a unicycle plant config.
fn theta0(cfg: &Config) -> f64 {
    match cfg.plant.kind {
        rhcd::config::PlantKind::Unicycle { theta0, .. } => theta0,
        _ => unreachable!("a unicycle case"),
    }
}

criterion_group!(
    benches,
    ocp,
    fast_path,
    handoff,
    nonlinear,
    nmpc_cases,
    named::cartpole,
    named::unicycle_derivatives,
    trajectory::warm_step
);
criterion_main!(benches);
