//! Path and terminal constraints a model declares in its `ModelSpec`,
//! against IPOPT on the same OCPs (made by `scripts/peer_nmpc.sh` from the
//! OCPs' definitions): tests/data/peer_nmpc_obstacle.json, the kinematic
//! unicycle of config/kinematic_unicycle.toml with its base kept out of a
//! disc (IPOPT from 51 initial guesses each, both sides of the disc among
//! them); tests/data/peer_nmpc_car.json, a car with a lateral acceleration
//! limit in a lane (`car.rs`); and in closed loop.

pub mod car;
pub mod obstacle_base;
mod table;

use crate::common::repo_file;
use obstacle_base::{ObstacleBase, models};
use rhcd::config::{Config, raw::Overrides};
use rhcd::model::ModelSpec;

/// A stored case: its name, the peers' best cost, the disc (cx, cy, r) and
/// rhcd's config for it.
struct Case {
    name: String,
    best: f64,
    disc: [f64; 3],
    config: Config,
}

/// config/kinematic_unicycle.toml as the obstacle base's, from `x0` with
/// the disc `disc`, its first waypoint alone (the peers' set point), and
/// `extra` after its input bounds.
fn config(x0: &[f64], disc: [f64; 3], extra: &str) -> Config {
    parsed(x0, disc, extra).unwrap()
}

/// [`config`], or why it is refused.
fn parsed(x0: &[f64], disc: [f64; 3], extra: &str) -> Result<Config, rhcd::config::ConfigError> {
    let _ = models();
    let text = std::fs::read_to_string(repo_file("config/kinematic_unicycle.toml")).unwrap();
    let [cx, cy, r] = disc;
    let edits = [
        (
            "[model]\nkind = \"kinematic_unicycle\"",
            format!("[model]\nkind = \"obstacle_base\"\ncx = {cx:?}\ncy = {cy:?}\nr = {r:?}"),
        ),
        (
            "[plant]\nkind = \"kinematic_unicycle\"",
            "[plant]\nkind = \"obstacle_base\"".to_string(),
        ),
        (
            "waypoints = [[1.0, 1.0], [-1.0, 0.5]]",
            "waypoints = [[1.0, 1.0]]".to_string(),
        ),
        (
            "initial_state = [-2.0, 1.0, 0.5]",
            format!("initial_state = {x0:?}"),
        ),
        (
            "input_max = [1.0, 2.0]",
            format!("input_max = [1.0, 2.0]\n{extra}"),
        ),
    ];
    let mut edited = text.clone();
    for (from, to) in &edits {
        let at = edited.find(from).unwrap_or_else(|| panic!("no {from:?}"));
        edited.replace_range(at..at + from.len(), to);
    }
    Config::parse(&edited, "obstacle", &Overrides::default())
}

fn cases() -> Vec<Case> {
    let text = std::fs::read_to_string(repo_file("tests/data/peer_nmpc_obstacle.json")).unwrap();
    let data: serde_json::Value = serde_json::from_str(&text).unwrap();
    let numbers = |v: &serde_json::Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    data["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            let o = &c["obstacle"];
            let disc = ["cx", "cy", "r"].map(|k| o[k].as_f64().unwrap());
            Case {
                name: c["name"].as_str().unwrap().to_string(),
                best: c["best_cost"].as_f64().unwrap(),
                disc,
                config: config(&numbers(&c["initial_state"]), disc, ""),
            }
        })
        .collect()
}

/// A constraint is met when the plan breaks it by at most this (the KKT
/// tolerance, in its units: m² here).
const MET: f64 = 1e-4;

/// Every stored case: a cold solve at a KKT point outside the disc, at the
/// peers' best within 0.5 %.
#[test]
fn cold_solves_around_an_obstacle_reach_the_peers_best() {
    let models = models();
    let cases = cases();
    assert!(cases.len() >= 8);
    let mut misses = Vec::new();
    for case in &cases {
        let s = rhcd::solve::run_with(&models, &case.config).unwrap();
        eprintln!(
            "{}: {:.6} / {:.6} = {:.6}, converged {}, {} iterations, {:.1} ms, violation {:.1e}",
            case.name,
            s.cost,
            case.best,
            s.cost / case.best,
            s.converged,
            s.iterations,
            s.solve_time_us / 1e3,
            s.constraint_violation
        );
        if !s.converged || s.cost > case.best * 1.005 || s.constraint_violation > MET {
            misses.push(format!(
                "{}: {} against {}, {:?}",
                case.name, s.cost, case.best, s.kkt
            ));
        }
    }
    assert!(misses.is_empty(), "{}", misses.join("\n"));
}

/// The Jacobians rhcd takes of a declared constraint are its central
/// differences.
#[test]
fn declared_constraints_are_differentiated_exactly() {
    use rhcd::ocp::ConstraintFunctions;
    let m = ObstacleBase::new(&[0.25, 1.0, -1.0, 1.0, 0.4]).unwrap();
    let c = rhcd::model::auto_constraints::AutoConstraints::<ObstacleBase, 3, 2, 2>::new(m);
    let (x, u) = (
        nalgebra::Vector3::new(-0.7, 1.3, 0.4),
        nalgebra::Vector2::new(0.5, -1.0),
    );
    let g = c.path(&x, &u);
    let h = 1e-6;
    for j in 0..3 {
        let e = nalgebra::Vector3::from_fn(|i, _| h * (i == j) as u8 as f64);
        let fd = (c.path(&(x + e), &u).value[0] - c.path(&(x - e), &u).value[0]) / (2.0 * h);
        assert!(
            (fd - g.d_x[0][j]).abs() < 1e-7,
            "∂g/∂x{j}: {fd} vs {}",
            g.d_x[0][j]
        );
    }
    assert_eq!(g.d_u[0], nalgebra::Vector2::zeros());
    assert!((g.value[0] - (0.16 - 0.09 - 0.09)).abs() < 1e-12);
    assert_eq!(c.terminal(&x).d_x[0], g.d_x[0]);
}

/// The base's least distance to the disc's centre over a run, less the
/// radius: negative where it entered the disc.
fn clearance(run: &rhcd::sim::SimReport, [cx, cy, r]: [f64; 3]) -> f64 {
    let (x, y) = (
        run.trace.column("x").unwrap(),
        run.trace.column("y").unwrap(),
    );
    x.iter()
        .zip(&y)
        .map(|(x, y)| ((x - cx).powi(2) + (y - cy).powi(2)).sqrt() - r)
        .fold(f64::INFINITY, f64::min)
}

/// In closed loop (one sampling period of computation time, the base's
/// own terminal law) the base goes round the disc of the stored case whose
/// better side is the one fewer of IPOPT's guesses found, and its point
/// reaches the set point; the base keeps out within 1e-3 m (between grid
/// states the path is a chord: 0.4 mm inside measured), and so it does
/// pushed sideways by a constant disturbance of 0.1 m/s (a tenth of its top
/// speed).
#[test]
fn in_closed_loop_the_base_goes_round_the_obstacle() {
    let _lock = crate::daemon::RT_LOCK.lock();
    let models = models();
    let case = cases()
        .into_iter()
        .find(|c| c.name == "obstacle-config")
        .unwrap();
    let opts = rhcd::sim::SimOptions::default();
    for push in [
        "",
        "[disturbance]\nkind = \"constant\"\naccel = [0.0, -0.1]",
    ] {
        let mut cfg = config(&[-2.0, 1.0, 0.5], case.disc, push);
        cfg.simulation.duration = 6.0;
        cfg.simulation.duration_ticks = 6000;
        let run = rhcd::sim::run_with(&models, &cfg, &opts).unwrap();
        let kept = clearance(&run, case.disc);
        let last = |c: &str| *run.trace.column(c).unwrap().last().unwrap();
        let (x, y, th) = (last("x"), last("y"), last("theta"));
        let miss =
            ((x + 0.25 * th.cos() - 1.0).powi(2) + (y + 0.25 * th.sin() - 1.0).powi(2)).sqrt();
        eprintln!("push {push:?}: clearance {kept:.6} m, the point {miss:.4} m from its set point");
        assert!(kept >= -1e-3, "the base entered the disc by {} m", -kept);
        // A constant push leaves a steady offset (8 cm measured): no
        // disturbance is estimated, so only the calm run must arrive.
        if push.is_empty() {
            assert!(miss < 1e-3, "the point ends {miss} m from its set point");
        }
        assert_eq!(run.optimizer_failures, 0);
    }
}

/// The weights are one per constraint the model declares, each positive;
/// a model that declares none refuses them; each fault names the key and
/// the constraint.
#[test]
fn constraint_weights_are_one_per_declared_constraint() {
    let disc = [-1.0, 1.08, 0.3];
    let refused = |extra: &str| {
        parsed(&[-2.0, 1.0, 0.5], disc, extra)
            .unwrap_err()
            .to_string()
    };
    assert_eq!(
        refused("constraint_weight = [1.0, 2.0]"),
        "control.constraint_weight = [1.0, 2.0]: expected 1 number (obstacle): a positive weight each, inf for a hard constraint"
    );
    assert!(
        refused("terminal_constraint_weight = [0.0]")
            .contains("obstacle's weight must be positive")
    );
    let cfg = config(&[-2.0, 1.0, 0.5], disc, "constraint_weight = [50.0]");
    assert_eq!(cfg.constraints.path_weight, [50.0]);
    assert_eq!(
        cfg.constraints.terminal_weight,
        [f64::INFINITY],
        "hard unless weighed"
    );
    let text = std::fs::read_to_string(repo_file("config/cartpole.toml")).unwrap();
    let none = text.replace(
        "input_max = [80.0]",
        "input_max = [80.0]\nconstraint_weight = [1.0]",
    );
    let e = Config::parse(&none, "cartpole", &Overrides::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("control.constraint_weight = [1.0]: the model declares no path constraints"),
        "{e}"
    );
}

/// A start inside the disc: the hard constraint cannot be met at x₁ (the
/// base moves at most 5 cm a step), so no converged plan; soft, the plan
/// converges and says by how much it was inside. A set
/// point inside the disc is refused, naming the terminal constraint.
#[test]
fn a_start_inside_the_obstacle_is_unconverged_hard_and_paid_for_soft() {
    let models = models();
    let disc = [-1.0, 1.0, 0.3];
    let inside = [-1.1, 1.0, 0.0];
    let hard = rhcd::solve::run_with(&models, &config(&inside, disc, ""));
    assert!(
        hard.as_ref().map_or(true, |s| !s.converged),
        "{:?}",
        hard.map(|s| s.kkt)
    );
    // Facing the set point through the disc's centre, a cheap weight is paid
    // to cross it (g = r² there: r² − d² has no slope at the centre, so
    // nothing pushes a plan through it out); 0.1 m off that line a dear one
    // steers out (g = 0.07 at x₀, which is given) and is inside less deep.
    let cases = [
        ([-1.1, 1.0, 0.0], 10.0, 0.09 - 1e-6, 0.09 + 1e-9),
        ([-1.1, 1.1, 0.0], 1e3, 0.0, 0.07),
    ];
    for (x0, w, lo, hi) in cases {
        let weights = format!("constraint_weight = [{w:?}]\nterminal_constraint_weight = [{w:?}]");
        let s = rhcd::solve::run_with(&models, &config(&x0, disc, &weights)).unwrap();
        eprintln!(
            "weight {w}: violation {}, {} iterations",
            s.constraint_violation, s.iterations
        );
        assert!(s.converged, "{:?}", s.kkt);
        let v = s.constraint_violation;
        assert!(v > lo && v <= hi, "weight {w}: {v} not in ({lo}, {hi}]");
    }
    let beyond = parsed(&[-2.0, 1.0, 0.5], [0.9, 1.0, 0.3], "").unwrap();
    let e = rhcd::solve::run_with(&models, &beyond)
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.starts_with("reference.waypoints = [[1.0, 1.0]]: the set point [1, 1] rests at a state that breaks its hard terminal constraint obstacle"),
        "{e}"
    );
}

/// The car's largest |y| over a run, and its largest lateral acceleration
/// |v² tan δ / L| at the grid instants (every 50 ticks) and at any tick.
fn lane_and_lateral(run: &rhcd::sim::SimReport) -> (f64, f64, f64) {
    let col = |c: &str| run.trace.column(c).unwrap();
    let (y, v, delta) = (col("y"), col("v"), col("delta"));
    let lateral: Vec<f64> = (v.iter().zip(&delta))
        .map(|(v, d)| (v * v * d.tan() / 2.5).abs())
        .collect();
    let widest = y.iter().fold(0.0_f64, |m, y| m.max(y.abs()));
    let at_grid = lateral.iter().step_by(50).fold(0.0_f64, |m, l| m.max(*l));
    (widest, at_grid, lateral.iter().fold(0.0, |m, l| m.max(*l)))
}

/// A car changing lanes at 5 m/s to stop 12 m on: its plan turns harder
/// than 2 m/s² laterally without the limit (5.4 measured); in closed loop
/// (one sampling period of computation time) it keeps to its lane at every
/// tick and to the limit at every grid instant, within 1e-3 of their units.
/// Between grid instants the steering is held while the car speeds up, so
/// v² tan δ / L grows with v²: by (5.1 / 5)² at most here (2.079 measured).
#[test]
fn in_closed_loop_the_car_keeps_its_lane_and_its_lateral_limit() {
    let _lock = crate::daemon::RT_LOCK.lock();
    let models = car::models();
    let cfg = car::config([0.0, -0.5, 0.0, 5.0], [12.0, 0.5]);
    let mut free = cfg.clone();
    free.constraints.path_weight = vec![1e-9; 2];
    let plan = rhcd::solve::run_with(&models, &free).unwrap();
    assert!(
        plan.constraint_violation > 1.0,
        "{}",
        plan.constraint_violation
    );
    let run = rhcd::sim::run_with(&models, &cfg, &rhcd::sim::SimOptions::default()).unwrap();
    let (widest, at_grid, lateral) = lane_and_lateral(&run);
    assert!(widest <= 1.0 + 1e-3, "|y| reached {widest}");
    assert!(at_grid <= 2.0 + 1e-3, "at a grid instant {at_grid}");
    let between = 2.0 * (5.1_f64 / 5.0).powi(2);
    assert!(lateral <= between, "between grid instants {lateral}");
    // What `simulate` prints as the largest crossing is the trace's.
    let crossing = run.stats.max_constraint_crossing;
    assert!(
        (crossing - (lateral - 2.0)).abs() <= 1e-9,
        "{crossing} against {lateral}"
    );
    assert_eq!(run.optimizer_failures, 0);
}

/// The car's stored cases (tests/data/peer_nmpc_car.json: IPOPT from 16
/// guesses each, all 16 at its best, the lateral limit active in all 8, the
/// lane too in 5): a cold solve that converges is at IPOPT's best within
/// 0.5 %, in its lane and within its lateral limit to the KKT tolerance; the
/// three with the lateral limit alone active converge. Measured, the five
/// with the lane active as well end unconverged after 600 iterations (four
/// without NE gains: no plan), where IPOPT takes 8 to 34
/// (docs/state-bounds.md says what was tried).
#[test]
fn cold_solves_of_a_car_that_converge_are_at_ipopts_best() {
    let models = car::models();
    let cases = car::cases();
    assert!(cases.len() >= 8);
    let mut unconverged = Vec::new();
    for case in &cases {
        let (name, best) = (&case.name, case.best);
        let Ok(s) = rhcd::solve::run_with(&models, &case.config) else {
            eprintln!("{name}: no plan");
            unconverged.push((name.as_str(), case.lane_active));
            continue;
        };
        eprintln!(
            "{name}: {:.6} / {best:.6} = {:.6}, converged {}, {} iterations, {:.1} ms",
            s.cost,
            s.cost / best,
            s.converged,
            s.iterations,
            s.solve_time_us / 1e3,
        );
        if !s.converged {
            unconverged.push((name.as_str(), case.lane_active));
        } else {
            assert!(
                (s.cost - best).abs() <= 0.005 * best,
                "{name}: {} against {best}",
                s.cost
            );
            assert!(
                s.state_violation <= MET && s.constraint_violation <= MET,
                "{name}"
            );
        }
    }
    let lateral_alone = unconverged.iter().filter(|(_, lane)| !lane);
    assert_eq!(lateral_alone.count(), 0, "unconverged: {unconverged:?}");
    assert_eq!(cases.iter().filter(|c| !c.lane_active).count(), 3);
}
