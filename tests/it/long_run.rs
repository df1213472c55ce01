//! A long `simulate` of config/external.toml (the unicycle planned with its
//! heading, under gusts): a warm solve that fails drops the previous
//! solution and the solve starts again cold, so one failure does not seed
//! the next. Kept, the previous solution grew one sampling period staler at
//! each failure while each warm start shifted it by one: 47 failures in
//! 6000 s, 95 in 12 000 s, every one a deadline miss; 8 and 23 now.
//!
//! The run takes some 30 s of CPU here, and over 200 s on a busy 2-core
//! machine, so it is left out of `cargo test --release`: `warm_start`
//! checks the same rule in a fraction of a second, with the failure made on
//! purpose. Run it with `cargo test --release --test it long_run --
//! --ignored`.

use crate::common::*;

#[test]
#[ignore = "a 6000 s simulate; warm_start checks the rule it guards"]
fn a_failed_warm_solve_does_not_seed_the_next_over_a_long_run() {
    let cfg = repo_file("config/external.toml");
    let out = rhcd(&[
        "simulate",
        "--config",
        cfg.to_str().unwrap(),
        "--duration",
        "6000",
    ]);
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert_eq!(out.status.code(), Some(0), "{stdout}");
    let failures: u64 = stdout
        .lines()
        .find_map(|l| l.split("solver failures: ").nth(1))
        .expect("a solver failures line")
        .trim()
        .parse()
        .unwrap();
    eprintln!("solver failures in 6000 s: {failures}");
    assert!(failures <= 12, "{failures} solver failures: {stdout}");
    assert!(stdout.contains("fallbacks: 0"), "{stdout}");
    assert!(stdout.contains("safety trips: 0"), "{stdout}");
}
