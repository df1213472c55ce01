//! A warm MPC step (predict, solve, sweep: one `plan`) on a trajectory
//! against one on a constant set point, config/figure_eight.toml's
//! kinematic unicycle both: what previewing the reference stage by stage
//! costs the optimizer. Each step is taken from a snapshot of the planner
//! in a nominal closed loop, 1 s to 3 s in, while the robot moves (on the
//! curve, or towards a set point 3.4 m away), so that both warm starts are
//! of a moving robot.

use criterion::{BatchSize, Criterion};
use nalgebra::Vector2;
use rhcd::config::{Config, raw::Overrides};
use rhcd::control::{FastLoop, Plan, Planner, Reference, Request};
use rhcd::model::{KinematicUnicycle, rk4_step};
use std::path::Path;

type Snapshot = (Box<dyn Planner<3, 2> + Send>, Request<3>);

/// The planner and its request at the start of periods 10 … 29 of a
/// closed loop of `cfg` on its own model.
fn snapshots(cfg: &Config) -> Vec<Snapshot> {
    let parts = rhcd::assemble::named::parts::<KinematicUnicycle, 3, 2, 2>(cfg).unwrap();
    let (mut planner, lc) = (parts.planner, parts.loop_config);
    let f = lc.model.clone().unwrap();
    let grid = lc.grid;
    let mut fast = FastLoop::new(lc);
    let mut x = parts.plant.measure();
    let mut out = Vec::new();
    for k in 0..30u64 {
        let tick = k * grid.ticks_per_interval;
        let req = fast.request(tick, x);
        if k >= 10 {
            out.push((planner.fork().unwrap(), req));
        }
        let mut plan = Box::new(Plan::new(&grid));
        planner.plan(&req, &mut plan, &|| false).unwrap();
        let _ = fast.offer(plan);
        for n in tick..tick + grid.ticks_per_interval {
            let (u, _) = fast.tick(n, &x);
            x = rk4_step(|_, x| f(x, &u), grid.time(n), &x, grid.tick_period);
        }
    }
    out
}

/// A warm step from each snapshot in turn (its copy made untimed).
fn bench(c: &mut Criterion, name: &str, snaps: &[Snapshot]) {
    let grid = snaps[0].0.loop_config().grid;
    let mut plan = Box::new(Plan::new(&grid));
    let mut i = 0;
    c.bench_function(name, |b| {
        b.iter_batched(
            || {
                i = (i + 1) % snaps.len();
                (snaps[i].0.fork().unwrap(), snaps[i].1)
            },
            |(mut p, req): (Box<dyn Planner<3, 2> + Send>, Request<3>)| {
                p.plan(&req, &mut plan, &|| false).unwrap();
                p
            },
            BatchSize::SmallInput,
        )
    });
}

pub fn warm_step(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("config/figure_eight.toml");
    let cfg = Config::load(&path, &Overrides::default()).unwrap();
    let mut held = cfg.clone();
    held.reference = Reference::hold(Vector2::new(3.0, 1.5));
    bench(c, "warm_step_trajectory/figure_eight", &snapshots(&cfg));
    bench(c, "warm_step_set_point/figure_eight", &snapshots(&held));
}
