//! No allocation on the hot paths after construction (the benchmarks of
//! docs/benchmarks.md time the same calls), counted per thread by the test binary's
//! global allocator.

use crate::alloc_counter::this_thread;
use crate::common::*;
use nalgebra::SVector;
use rhcd::assemble::{design, paper, unicycle};
use rhcd::control::{FastLoop, Plan, Planner};
use rhcd::ne::{Gains, correction, sweep};
use rhcd::ocp::{Discretization, RiccatiSolver, Solution, Solver};

#[test]
fn solve_sweep_correction_tick_and_handoff_do_not_allocate() {
    let cfg = paper();
    let prob = paper::problem(&cfg, &design(&cfg).unwrap());
    let mut solver = RiccatiSolver::new(&prob).unwrap();
    let mut sol = Solution::zeros(prob.steps, prob.dynamics.dt());
    let mut gains = Gains::zeros(prob.steps);
    let loop_config = paper::paper_loop_config(&cfg, &design(&cfg).unwrap());
    let mut opt = paper::optimizer(&cfg, &design(&cfg).unwrap(), loop_config.clone()).unwrap();
    let mut fast = FastLoop::new(loop_config.clone());
    let mut plans: Vec<_> = (0..3).map(|_| Box::new(Plan::new(&cfg.grid))).collect();
    let (mut tx, mut rx) = rtrb::RingBuffer::<Box<Plan<4, 2>>>::new(4);
    let x0 = SVector::<f64, 4>::from([6.0, 2.0, 5.0, -4.0]);

    let before = this_thread();
    let mut u_sum = 0.0;
    for k in 0..3u64 {
        solver.solve(&prob, &x0, &mut sol, &|| false).unwrap();
        sweep(&prob, &sol, &mut gains).unwrap();
        let dx = SVector::<f64, 4>::from([0.01, 0.0, -0.02, 0.0]);
        u_sum +=
            (sol.u[0] + correction::delta_u(&gains, 0, &correction::propagate(&gains, 0, &dx)))[0];
        // A full interval of fast-loop ticks; at its first tick, the
        // optimizer's whole step (predict, solve, sweep) and the handoff.
        let tick = k * loop_config.grid.ticks_per_interval;
        for n in tick..tick + loop_config.grid.ticks_per_interval {
            let (u, retired) = fast.tick(n, &x0);
            u_sum += u[0];
            plans.extend(retired);
            if n == tick {
                let req = fast.request(tick, x0);
                let mut plan = plans.pop().unwrap();
                opt.plan(&req, &mut plan, &|| false).unwrap();
                tx.push(plan).unwrap();
                plans.extend(fast.offer(rx.pop().unwrap()));
            }
        }
    }
    let after = this_thread();
    assert!(u_sum.is_finite());
    assert_eq!(fast.stats().adoptions, 2, "plans 1 and 2 were adopted");
    assert_eq!(before, after, "(allocations, frees) before and after");
}

#[test]
fn warm_ddp_solve_and_sweep_on_the_unicycle_do_not_allocate() {
    let cfg = load("config/unicycle-constrained.toml");
    let parts = unicycle::parts(&cfg).unwrap();
    let prob = unicycle::problem(&cfg, &design(&cfg).unwrap());
    let m = prob.cost.model;
    let x0 = m.from_output(&nalgebra::Vector4::new(6.0, 2.0, 5.0, -4.0), -1.1);
    let mut opt = parts.planner;
    let mut fast = FastLoop::new(parts.loop_config.clone());
    let mut plan = Box::new(Plan::new(&cfg.grid));
    // Construction and a first (cold) plan, then count a warm one.
    let req = fast.request(0, x0);
    opt.plan(&req, &mut plan, &|| false).unwrap();
    let (u, _) = fast.tick(0, &x0);
    let before = this_thread();
    let req = fast.request(500, x0);
    let report = opt.plan(&req, &mut plan, &|| false).unwrap();
    let after = this_thread();
    assert!(report.iterations >= 1 && u.iter().all(|v| v.is_finite()));
    assert_eq!(before, after, "(allocations, frees) around a warm DDP plan");
}

/// With the disturbance estimator on: the ticks that learn the push from
/// each new sample, the request that carries it, and a warm plan solved
/// against it (U shifted, u* offset) allocate nothing either.
#[test]
fn the_disturbance_estimators_ticks_and_plan_do_not_allocate() {
    let text = std::fs::read_to_string(repo_file("config/unicycle-constrained.toml")).unwrap()
        + "\n[estimator]\nkind = \"disturbance\"\n";
    let overrides = rhcd::config::raw::Overrides::default();
    let cfg = rhcd::config::Config::parse(&text, "pushed.toml", &overrides).unwrap();
    let parts = unicycle::parts(&cfg).unwrap();
    let m = unicycle::problem(&cfg, &design(&cfg).unwrap()).cost.model;
    let mut x = m.from_output(&nalgebra::Vector4::new(6.0, 2.0, 5.0, -4.0), -1.1);
    let mut opt = parts.planner;
    let mut fast = FastLoop::new(parts.loop_config.clone());
    let mut plan = Box::new(Plan::new(&cfg.grid));
    let req = fast.request(0, x);
    opt.plan(&req, &mut plan, &|| false).unwrap();
    // Samples that speed up faster than the model says: a push to learn.
    let mut tick = |n: u64, x: &mut SVector<f64, 5>| {
        let (u, _) = fast.tick(n, x);
        x[3] += 1e-4;
        u
    };
    for n in 0..500 {
        tick(n, &mut x);
    }
    let before = this_thread();
    for n in 500..1000 {
        assert!(tick(n, &mut x).iter().all(|v| v.is_finite()));
    }
    let req = fast.request(1000, x);
    let report = opt.plan(&req, &mut plan, &|| false).unwrap();
    let after = this_thread();
    assert!(req.disturbance[3] > 0.05, "{}", req.disturbance);
    assert!(report.iterations >= 1);
    assert!(plan.input_offset[0] < 0.0, "{}", plan.input_offset);
    assert_eq!(
        before, after,
        "(allocations, frees) around the ticks and a warm plan"
    );
}

/// A warm plan of `cfg`'s cart-pole and the ticks of the interval after it
/// allocate nothing: (allocations, frees) are the same before and after.
fn cart_pole_warm_plan_and_ticks(cfg: &rhcd::config::Config) {
    // A named model: automatic derivatives, Gauss-Newton DDP, output cost,
    // the LQR fallback law, all on the stack.
    use rhcd::model::CartPole;
    let parts = rhcd::assemble::named::parts::<CartPole, 4, 1, 4>(cfg).unwrap();
    let mut opt = parts.planner;
    let mut fast = FastLoop::new(parts.loop_config.clone());
    let mut plan = Box::new(Plan::new(&cfg.grid));
    let x0 = nalgebra::SVector::<f64, 4>::from([0.0, std::f64::consts::PI, 0.0, 0.0]);
    // A first (cold) plan, adopted; then count a warm plan and the ticks of
    // the interval that follows it.
    let req = fast.request(0, x0);
    opt.plan(&req, &mut plan, &|| false).unwrap();
    let mut x = x0;
    let before = this_thread();
    let req = fast.request(20, x);
    let report = opt.plan(&req, &mut plan, &|| false).unwrap();
    for n in 20..40 {
        let (u, _) = fast.tick(n, &x);
        assert!(u.iter().all(|v| v.is_finite()));
        x[0] += 1e-4;
    }
    let after = this_thread();
    assert!(report.iterations >= 1 && report.converged, "{report:?}");
    assert_eq!(
        before, after,
        "(allocations, frees) around a warm cart-pole plan and its ticks"
    );
}

#[test]
fn the_cart_poles_warm_plan_and_fast_ticks_do_not_allocate() {
    cart_pole_warm_plan_and_ticks(&load("config/cartpole.toml"));
}

/// The same with the cart held to a 0.8 m rail: the multipliers' updates
/// and the fast loop's measure of the crossing are on the stack too.
#[test]
fn on_a_rail_the_cart_poles_warm_plan_and_fast_ticks_do_not_allocate() {
    let text = std::fs::read_to_string(repo_file("config/cartpole.toml")).unwrap().replace(
        "input_max = [80.0]",
        "input_max = [80.0]\nstate_min = [-0.8, -inf, -inf, -inf]\nstate_max = [0.8, inf, inf, inf]",
    );
    let overrides = rhcd::config::raw::Overrides::default();
    let cfg = rhcd::config::Config::parse(&text, "cartpole.toml", &overrides).unwrap();
    assert!(cfg.constraints.state.is_some());
    cart_pole_warm_plan_and_ticks(&cfg);
}

/// A warm plan of a model that declares a path and a terminal constraint
/// (the base kept out of a disc, the constraint active along the plan), and
/// the ticks after it, allocate nothing: the constraints' values, Jacobians
/// and multipliers are on the stack.
#[test]
fn a_warm_plan_around_an_obstacle_does_not_allocate() {
    use crate::constraints::obstacle_base::{ObstacleBase, models};
    let _ = models();
    let text = std::fs::read_to_string(repo_file("config/kinematic_unicycle.toml"))
        .unwrap()
        .replacen(
            "kind = \"kinematic_unicycle\"",
            "kind = \"obstacle_base\"",
            2,
        );
    let overrides = rhcd::config::raw::Overrides::default();
    let cfg = rhcd::config::Config::parse(&text, "obstacle", &overrides).unwrap();
    let parts = rhcd::assemble::named::parts::<ObstacleBase, 3, 2, 2>(&cfg).unwrap();
    let mut opt = parts.planner;
    let mut fast = FastLoop::new(parts.loop_config.clone());
    let mut plan = Box::new(Plan::new(&cfg.grid));
    let x0 = nalgebra::SVector::<f64, 3>::from([-2.0, 1.0, 0.5]);
    let req = fast.request(0, x0);
    opt.plan(&req, &mut plan, &|| false).unwrap();
    let before = this_thread();
    let req = fast.request(100, x0);
    let report = opt.plan(&req, &mut plan, &|| false).unwrap();
    for n in 100..200 {
        let (u, _) = fast.tick(n, &x0);
        assert!(u.iter().all(|v| v.is_finite()));
    }
    let after = this_thread();
    assert!(report.iterations >= 1, "{report:?}");
    assert_eq!(
        before, after,
        "(allocations, frees) around a warm plan with constraints"
    );
}

/// With a trajectory (config/figure_eight.toml): a warm plan previewing it
/// stage by stage, its handoff, and the fast ticks of the interval after it
/// and of the terminal law past the plan's horizon (which reads r(t) from
/// the plan's table each tick), allocate and free nothing.
#[test]
fn a_warm_plan_and_the_ticks_following_a_trajectory_do_not_allocate() {
    use rhcd::model::KinematicUnicycle;
    let cfg = load("config/figure_eight.toml");
    assert!(cfg.reference.previews());
    let parts = rhcd::assemble::named::parts::<KinematicUnicycle, 3, 2, 2>(&cfg).unwrap();
    let mut opt = parts.planner;
    let mut fast = FastLoop::new(parts.loop_config.clone());
    let mut plans: Vec<_> = (0..3).map(|_| Box::new(Plan::new(&cfg.grid))).collect();
    let x0 = nalgebra::SVector::<f64, 3>::from([-0.176777, -0.176777, std::f64::consts::FRAC_PI_4]);
    let mut plan = plans.pop().unwrap();
    opt.plan(&fast.request(0, x0), &mut plan, &|| false)
        .unwrap();
    plans.extend(fast.offer(plan));
    for n in 0..=100 {
        plans.extend(fast.tick(n, &x0).1);
    }
    let mut plan = plans.pop().unwrap();
    let before = this_thread();
    let report = opt
        .plan(&fast.request(100, x0), &mut plan, &|| false)
        .unwrap();
    plans.extend(fast.offer(plan));
    // The first plan's interval, the second's, then past its 2 s horizon.
    for n in 101..2400 {
        let (u, retired) = fast.tick(n, &x0);
        plans.extend(retired);
        assert!(u.iter().all(|v| v.is_finite()));
    }
    let after = this_thread();
    assert!(report.iterations >= 1, "{report:?}");
    assert_eq!(fast.stats().adoptions, 2, "both plans were adopted");
    assert!(
        fast.stats().fallbacks >= 1,
        "the terminal law ran past the horizon"
    );
    assert_eq!(
        before, after,
        "(allocations, frees) around a warm plan and ticks on a trajectory"
    );
}
