//! Criterion benches of the controller's hot paths on the paper's problem.
//!
//! `cargo bench --bench controller`; compare medians and ratios within one run.

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::SVector;
use rhcd::config::{Config, raw::Overrides};
use rhcd::control::{FastLoop, Plan, Request, Strategy};
use rhcd::ne::{Gains, correction, sweep};
use rhcd::ocp::{Discretization, RiccatiSolver, Solution, Solver};
use rhcd::setup;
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
        let prob = setup::problem(&cfg);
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
        let mut solver = RiccatiSolver::new(&prob).unwrap();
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
    let law = setup::loop_config(&cfg, Strategy::Modified, false);
    let mut opt = setup::optimizer(&cfg, Strategy::Modified, law).unwrap();
    let mut plan = Box::new(Plan::new(cfg.ocp.steps, cfg.ocp.step));
    let x0 = SVector::<f64, 4>::from([6.0, 2.0, 5.0, -4.0]);
    let mut fast = FastLoop::new(law, cfg.ocp.step);
    let req = Request {
        k: 0,
        tick: 0,
        x: x0,
        state: fast.state(),
    };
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
    let end = start + cfg.ocp.steps as u64 * cfg.control.ticks_per_step - 1;
    c.bench_function("fast_loop_tick", |b| {
        b.iter(|| {
            let (u, _) = fast.tick(tick, black_box(&x0));
            tick = if tick >= end { start + 1 } else { tick + 1 };
            u
        })
    });
}

criterion_group!(benches, ocp, fast_path);
criterion_main!(benches);
