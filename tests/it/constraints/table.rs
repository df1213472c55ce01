//! Not a test but a measurement: every stored constrained case of each set
//! (the car, the obstacle base, the corridor, the cart-pole on its rail)
//! solved cold as `rhcd solve` does, one line each with its iterations, its
//! cost over the peers' best and whether it converged. What
//! docs/state-bounds.md quotes; run with
//! `cargo test --release --test it constraint_table -- --ignored --nocapture`.

use crate::peer_nmpc::nmpc_cases;
use rhcd::assemble::Models;
use rhcd::config::Config;

/// One set's cases solved with `models`: a line each, and the set's count
/// of converged cases and its range of cost ratios.
fn table(set: &str, models: &impl Models, cases: &[(String, f64, Config)]) {
    let (mut converged, mut worst, mut most) = (0, 0.0_f64, 0);
    for (name, best, config) in cases {
        match rhcd::solve::run_with(models, config) {
            Ok(s) => {
                let ratio = s.cost / best;
                println!(
                    "{set:9} {name:18} {:4} iterations  {ratio:.5} ×  converged {}  violation {:.1e}",
                    s.iterations,
                    s.converged,
                    s.state_violation.max(s.constraint_violation)
                );
                converged += s.converged as usize;
                worst = worst.max(ratio);
                most = most.max(s.iterations);
            }
            Err(e) => println!("{set:9} {name:18} no plan: {e}"),
        }
    }
    println!(
        "{set:9} {converged} of {} converged, worst {worst:.5} ×, at most {most} iterations\n",
        cases.len()
    );
}

#[test]
#[ignore = "a measurement: prints the table docs/state-bounds.md quotes"]
fn constraint_table() {
    let car: Vec<_> = super::car::cases()
        .into_iter()
        .map(|c| (c.name, c.best, c.config))
        .collect();
    table("car", &super::car::models(), &car);
    let obstacle: Vec<_> = super::cases()
        .into_iter()
        .map(|c| (c.name, c.best, c.config))
        .collect();
    table("obstacle", &super::obstacle_base::models(), &obstacle);
    let peers = |cases: Vec<nmpc_cases::Case>| -> Vec<_> {
        cases
            .into_iter()
            .map(|c| (c.name, c.best_cost, c.config))
            .collect()
    };
    let builtin = rhcd::assemble::Builtin;
    table("corridor", &builtin, &peers(nmpc_cases::corridor_cases()));
    let rail = nmpc_cases::rail_cases()
        .into_iter()
        .filter(nmpc_cases::Case::pole_within_half_a_turn_of_upright)
        .collect();
    table("rail", &builtin, &peers(rail));
}
