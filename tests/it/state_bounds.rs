//! State bounds (`control.state_min`, `state_max`, `state_weight`) against
//! IPOPT and fatrop on the same OCP, and in closed loop. The stored cases
//! (tests/data/peer_nmpc_corridor.json and peer_nmpc_rail.json, made by
//! `scripts/peer_nmpc.sh` from the OCPs' definitions, each solver from 35 to
//! 49 initial guesses) are the kinematic unicycle between walls on y and the
//! cart-pole's swing-up with its cart held to |p| ≤ 0.5.

use crate::common::{load, repo_file, rhcd};
use crate::peer_nmpc::nmpc_cases;
use rhcd::config::{Config, raw::Overrides};
use rhcd::sim::{self, SimOptions};

/// A bound is met when the plan crosses it by at most this (the KKT
/// tolerance, in the state's units).
const MET: f64 = 1e-4;

/// The kinematic unicycle's cold solve between walls on y reaches the peers'
/// best within 0.5 % in every stored case, at a KKT point, the walls met.
/// Three of the cases' best paths run along a wall.
#[test]
fn cold_solves_in_a_corridor_reach_the_peers_best_between_the_walls() {
    let cases = nmpc_cases::corridor_cases();
    assert!(cases.len() >= 12);
    let mut misses = Vec::new();
    for case in &cases {
        let (name, best) = (&case.name, case.best_cost);
        let s = rhcd::solve::run(&case.config).unwrap();
        eprintln!(
            "{name}: {:.6} / {best:.6} = {:.6}, converged {}, {} iterations, violation {:.1e}",
            s.cost,
            s.cost / best,
            s.converged,
            s.iterations,
            s.state_violation
        );
        if !s.converged || s.cost > best * 1.005 || s.state_violation > MET {
            misses.push(format!("{name}: {} against {best}, {:?}", s.cost, s.kkt));
        }
    }
    assert!(misses.is_empty(), "{}", misses.join("\n"));
}

/// On the cart-pole's rail a cold solve that says it converged is at the
/// peers' best within 0.5 % and on the rail; one that did not, says so.
/// This problem has some 24 local optima per case among the peers' runs
/// (IPOPT reached the best of one case from 2 of its 49 guesses): measured,
/// three of the five cold solves from within half a turn of upright
/// converge (rail05, rail06, rail07), each to the peers' best.
#[test]
fn cold_solves_on_a_rail_that_converge_are_at_the_peers_best_on_the_rail() {
    let cases = nmpc_cases::rail_cases();
    assert!(cases.len() >= 9);
    // The peers solved the problem rhcd solves only from within half a
    // turn of upright (five of the nine cases).
    let cases: Vec<_> = cases
        .into_iter()
        .filter(nmpc_cases::Case::pole_within_half_a_turn_of_upright)
        .collect();
    assert_eq!(cases.len(), 5);
    let mut converged = 0;
    for case in &cases {
        let (name, best) = (&case.name, case.best_cost);
        let Ok(s) = rhcd::solve::run(&case.config) else {
            // No strict minimum along an unconverged plan: the NE sweep
            // refuses it, which is a verdict too.
            eprintln!("{name}: no plan");
            continue;
        };
        eprintln!(
            "{name}: {:.3} / {best:.3}, converged {}, {} iterations, violation {:.1e}",
            s.cost, s.converged, s.iterations, s.state_violation
        );
        if s.converged {
            converged += 1;
            assert!(s.cost <= best * 1.005, "{name}: {} against {best}", s.cost);
            assert!(s.state_violation <= MET, "{name}: {}", s.state_violation);
        }
    }
    assert!(converged >= 3, "{converged} of {} converged", cases.len());
}

/// config/cartpole.toml with `extra` after its input bounds.
fn cartpole_with(extra: &str) -> Config {
    edited("config/cartpole.toml", "input_max = [80.0]", extra)
}

fn edited(file: &str, after: &str, extra: &str) -> Config {
    let text = std::fs::read_to_string(repo_file(file)).unwrap();
    assert!(text.contains(after), "{file} has no {after:?}");
    let text = text.replace(after, &format!("{after}\n{extra}"));
    Config::parse(&text, file, &Overrides::default()).unwrap()
}

/// A waypoint whose state lies beyond a hard state bound is refused when the
/// parts are built, naming the state and the bound (every waypoint, not the
/// first alone; a margin too); a soft bound is only paid for.
#[test]
fn a_set_point_beyond_a_hard_state_bound_is_refused() {
    use rhcd::model::CartPole;
    let refused = |extra: &str| {
        let cfg = cartpole_with(extra);
        rhcd::assemble::named::parts::<CartPole, 4, 1, 4>(&cfg)
            .err()
            .unwrap()
            .to_string()
    };
    assert_eq!(
        refused("state_max = [-0.1, inf, inf, inf]"),
        "reference.waypoints = (none: the origin): the set point [0, 0] rests at p = 0, beyond its hard bound -0.1 (control.state_max): no plan could come to rest there"
    );
    let e = refused(
        "state_max = [0.7, inf, inf, inf]\n[reference]\nwaypoints = [[0.2], [0.9]]\ndwell = 1.0",
    );
    assert!(e.contains("the set point [0.9, 0] rests at p = 0.9"), "{e}");
    let e = refused("state_max = [0.5, inf, inf, inf]\nstate_margin = [0.75, 0.0, 0.0, 0.0]");
    assert!(
        e.contains(
            "beyond its hard bound -0.25 (control.state_max, 0.5 less control.state_margin)"
        ),
        "{e}"
    );
    let soft =
        cartpole_with("state_max = [-0.1, inf, inf, inf]\nstate_weight = [10.0, inf, inf, inf]");
    assert!(rhcd::assemble::named::parts::<CartPole, 4, 1, 4>(&soft).is_ok());
}

/// The largest value of `column` over the run's trace.
fn largest(run: &sim::SimReport, column: &str) -> f64 {
    run.trace
        .column(column)
        .unwrap()
        .into_iter()
        .fold(f64::NEG_INFINITY, f64::max)
}

/// In closed loop, one sampling period of computation time, the cart-pole
/// swings up on a 0.8 m rail (its unbounded swing-up runs the cart to
/// 1.2 m) and the cart stays on it, between the ticks too, within 1e-3 m.
#[test]
fn in_closed_loop_the_cart_pole_swings_up_on_its_rail() {
    let _lock = crate::daemon::RT_LOCK.lock();
    let free = sim::run(&load("config/cartpole.toml"), &SimOptions::default()).unwrap();
    assert!(largest(&free, "p") > 1.0, "{}", largest(&free, "p"));
    let mut cfg =
        cartpole_with("state_min = [-0.8, -inf, -inf, -inf]\nstate_max = [0.8, inf, inf, inf]");
    // A second more than the file's 2 s: the swing-up takes longer on the rail.
    cfg.simulation.duration = 3.0;
    cfg.simulation.duration_ticks = 3000;
    let run = sim::run(&cfg, &SimOptions::default()).unwrap();
    let p = run.trace.column("p").unwrap();
    let reach = p.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(reach <= 0.8 + 1e-3, "|p| reached {reach}");
    // What `simulate` prints as the largest crossing is the trace's.
    assert!((run.stats.max_state_crossing - (reach - 0.8).max(0.0)).abs() <= 1e-12);
    let theta = run.trace.column("theta").unwrap();
    let tail = theta[2500..].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(tail <= 0.01, "|theta| {tail} over the last 0.5 s");
    assert_eq!(run.optimizer_failures, 0);
}

/// A cart 10 % heavier than the model crosses the 0.8 m rail its plans keep
/// to (0.843 m measured); with `control.state_margin` = 0.05 m the plans keep
/// to 0.75 m and the heavier cart stays on the rail, and the crossing
/// `simulate` reports is measured against the rail as written.
#[test]
fn a_margin_keeps_a_heavier_cart_on_its_rail() {
    let _lock = crate::daemon::RT_LOCK.lock();
    let rail = "state_min = [-0.8, -inf, -inf, -inf]\nstate_max = [0.8, inf, inf, inf]";
    let run = |extra: &str| {
        let mut cfg = cartpole_with(&format!("{rail}{extra}"));
        match &mut cfg.model {
            rhcd::config::ModelKind::Named(spec) => spec.plant[0] = 1.1,
            _ => unreachable!("a named model"),
        }
        cfg.simulation.duration = 3.0;
        cfg.simulation.duration_ticks = 3000;
        sim::run(&cfg, &SimOptions::default()).unwrap()
    };
    let reach = |run: &sim::SimReport| {
        let p = run.trace.column("p").unwrap();
        p.iter().fold(0.0_f64, |m, v| m.max(v.abs()))
    };
    let bare = run("");
    assert!(reach(&bare) > 0.8 + 1e-2, "{}", reach(&bare));
    let kept = run("\nstate_margin = [0.05, 0.0, 0.0, 0.0]");
    assert!(reach(&kept) <= 0.8, "|p| reached {}", reach(&kept));
    assert_eq!(kept.stats.max_state_crossing, 0.0);
    let theta = kept.trace.column("theta").unwrap();
    let tail = theta[2500..].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(tail <= 0.01, "|theta| {tail} over the last 0.5 s");
}

/// The kinematic unicycle's config with a wall at y = 1.01 (its path there
/// reaches y = 1.069 without it) keeps to it in closed loop and still
/// reaches both waypoints.
#[test]
fn in_closed_loop_the_unicycle_keeps_to_its_wall_and_reaches_its_waypoints() {
    let _lock = crate::daemon::RT_LOCK.lock();
    let file = "config/kinematic_unicycle.toml";
    let free = sim::run(&load(file), &SimOptions::default()).unwrap();
    assert!(largest(&free, "y") > 1.05, "{}", largest(&free, "y"));
    let cfg = edited(
        file,
        "input_max = [1.0, 2.0]",
        "state_max = [inf, 1.01, inf]",
    );
    let run = sim::run(&cfg, &SimOptions::default()).unwrap();
    assert!(
        largest(&run, "y") <= 1.01 + 1e-3,
        "y reached {}",
        largest(&run, "y")
    );
    assert_eq!(run.optimizer_failures, 0);
    for (walled, free) in run.tracking.ends.iter().zip(&free.tracking.ends) {
        assert!(
            walled.error <= free.error + 1e-3,
            "{} m from {:?}, {} without the wall",
            walled.error,
            walled.set_point,
            free.error
        );
    }
}

/// From y = 1.2 above a wall at y = 1: hard, no plan reaches the wall at
/// once, and the solve says it did not converge; soft (weight 5 per metre),
/// the plan converges, crosses the wall for its first steps, says by how
/// much, and its cost is J plus 5 × the violations, J summed here from the
/// plan the way the model's cost reads (independently of the solver).
#[test]
fn a_start_beyond_a_hard_wall_is_no_converged_plan_and_a_soft_wall_is_paid_for() {
    let dir = std::env::temp_dir().join(format!("rhcd-walls-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(repo_file("config/kinematic_unicycle.toml")).unwrap();
    let text = text
        .replace(
            "initial_state = [-2.0, 1.0, 0.5]",
            "initial_state = [-2.0, 1.2, 0.0]",
        )
        .replace(
            "input_max = [1.0, 2.0]",
            "input_max = [1.0, 2.0]\nstate_max = [inf, 1.0, inf]",
        );
    let solve = |name: &str, text: &str| {
        let (cfg, plan) = (
            dir.join(format!("{name}.toml")),
            dir.join(format!("{name}.csv")),
        );
        std::fs::write(&cfg, text).unwrap();
        let out = rhcd(&[
            "solve",
            "--config",
            cfg.to_str().unwrap(),
            "--format",
            "json",
            "--out",
            plan.to_str().unwrap(),
        ]);
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap_or_default();
        (out, v, std::fs::read_to_string(&plan).unwrap_or_default())
    };
    let (hard, v, _) = solve("hard", &text);
    assert!(
        !hard.status.success() || v["converged"] == false,
        "{hard:?}"
    );
    let soft = text.replace(
        "state_max = [inf, 1.0, inf]",
        "state_max = [inf, 1.0, inf]\nstate_weight = [inf, 5.0, inf]",
    );
    let (out, v, plan) = solve("soft", &soft);
    assert!(out.status.success(), "{out:?}");
    assert_eq!(v["converged"], true, "{v}");
    let violation = v["state_violation"].as_f64().unwrap();
    assert!(violation > 0.01, "{violation}");
    // J of the plan: Σ Δ (|p − p_ref|² Q + |u|² R) + |p_N − p_ref|² P, with
    // Q = I, R = 0.1 I, P = 5 I, Δ = 0.05, p_ref = (1, 1), p the point 0.25 m
    // ahead of the axle (config/kinematic_unicycle.toml).
    let rows: Vec<Vec<f64>> = plan
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    let ahead = |r: &[f64]| {
        (
            r[1] + 0.25 * r[3].cos() - 1.0,
            r[2] + 0.25 * r[3].sin() - 1.0,
        )
    };
    let mut j = 0.0;
    for r in &rows[..rows.len() - 1] {
        let (ex, ey) = ahead(r);
        j += 0.05 * (ex * ex + ey * ey + 0.1 * (r[4] * r[4] + r[5] * r[5]));
    }
    let (ex, ey) = ahead(&rows[rows.len() - 1]);
    j += 5.0 * (ex * ex + ey * ey);
    let paid: f64 = rows[1..].iter().map(|r| 5.0 * (r[2] - 1.0).max(0.0)).sum();
    // At the exact L1 optimum the penalty is 5 × the violations; a
    // multiplier ν short of its weight w by ρ·r (r: the bounds' residual)
    // pays (w − ν)²/2ρ ≤ r·w/2 less at each of the 40 states.
    let cost = v["cost"].as_f64().unwrap();
    let r = v["kkt_state_bounds"].as_f64().unwrap();
    let short = j + paid - cost;
    assert!(
        (-1e-9..=40.0 * r * 5.0 / 2.0 + 1e-9).contains(&short),
        "{cost} against J {j} + {paid}, residual {r}"
    );
    let crossed = rows[1..].iter().map(|r| r[2] - 1.0).fold(0.0, f64::max);
    assert!(
        (crossed - violation).abs() <= 1e-9,
        "{crossed} against {violation}"
    );
    let _ = std::fs::remove_dir_all(dir);
}

/// In the daemon, a set point, a waypoint list or a reloaded file whose
/// state lies beyond a hard bound is refused with the reason, the reference
/// in force staying; one within the bounds is accepted. (Tried, the plan
/// would stop at the rail and converge there, and the fallback law, which
/// knows no bounds, would later run the cart off it.)
#[test]
fn the_daemon_refuses_a_set_point_beyond_a_hard_bound() {
    use crate::service::{Client, stderr_of};
    let _guard = crate::daemon::RT_LOCK
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let dir = std::env::temp_dir().join(format!("rhcd-bounds-ctl-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (socket, config) = (dir.join("ctl.sock"), dir.join("rail.toml"));
    let text = std::fs::read_to_string(repo_file("config/cartpole.toml")).unwrap();
    let rail = "input_max = [80.0]\nstate_min = [-0.7, -inf, -inf, -inf]\nstate_max = [0.7, inf, inf, inf]";
    let text = format!(
        "{}\n[service]\ncontrol_socket = \"{}\"\n",
        text.replace("input_max = [80.0]", rail),
        socket.display()
    );
    std::fs::write(&config, &text).unwrap();
    let mut child = crate::common::spawn_rhcd(&[
        "run",
        "--config",
        config.to_str().unwrap(),
        "--duration",
        "4",
    ]);
    let mut c = Client::connect(&socket);
    std::thread::sleep(std::time::Duration::from_millis(500));
    let beyond = "rests at p = 0.9, beyond its hard bound 0.7 (control.state_max)";
    let r = c.send(r#"{"cmd":"setpoint","point":[0.9,0.0]}"#);
    assert_eq!(r["ok"], false, "{r}");
    assert!(r["error"].as_str().unwrap().contains(beyond), "{r}");
    let r = c.send(r#"{"cmd":"waypoints","waypoints":[[0.2,0.0],[0.9,0.0]],"dwell":1.0}"#);
    assert_eq!(r["ok"], false, "{r}");
    assert!(r["error"].as_str().unwrap().contains(beyond), "{r}");
    let far = format!("{text}\n[reference]\nwaypoints = [[0.2], [0.9]]\ndwell = 1.0\n");
    std::fs::write(&config, far).unwrap();
    let r = c.send(r#"{"cmd":"reload"}"#);
    assert_eq!(r["ok"], false, "{r}");
    let e = r["error"].as_str().unwrap();
    assert!(e.starts_with("reload refused") && e.contains(beyond), "{e}");
    let r = c.send(r#"{"cmd":"setpoint","point":[0.3,0.0]}"#);
    assert_eq!(r, serde_json::json!({"ok": true}));
    let status = crate::lifecycle::wait_with_deadline(&mut child, 10.0).expect("ran its duration");
    let stderr = stderr_of(&mut child);
    assert_eq!(status.code(), Some(0), "{stderr}");
    let _ = std::fs::remove_dir_all(dir);
}
