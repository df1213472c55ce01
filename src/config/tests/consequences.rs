//! Values refused by what they imply, and how errors echo values.

use super::*;

/// Values that parse but would overflow, exhaust memory or hang are refused
/// by what they imply (each of these crashed, aborted or hung before).
#[test]
fn values_are_refused_by_their_consequences() {
    // Horizons past 100 s are refused as a slip of units (see `units`);
    // within it, a fine grid step can still ask for too much memory.
    let grid = |horizon: &str, step: &str| {
        parse(
            &MINIMAL
                .replacen("horizon = 5.0", &format!("horizon = {horizon}"), 1)
                .replacen("step = 0.05", &format!("step = {step}"), 1),
        )
    };
    refused(
        grid("100.0", "1e-12"),
        &["ocp.horizon = 100 s", "MiB of plan buffers"],
    );
    refused(
        grid("100.0", "1e-4"),
        &[
            "ocp.horizon = 100 s",
            "1000000 grid steps of ocp.step = 0.0001 s",
            "at most 256 MiB",
        ],
    );
    // 100 s at 5 ms: 20,000 steps, about 115 MiB: still allowed.
    assert!(grid("100.0", "0.005").is_ok());
    for tick in ["1e-10", "1.4e-15", "1e-300", "10.0"] {
        refused(
            edited("[control]", &format!("[control]\ntick = {tick}")),
            &["control.tick = ", "between 0.00005 and 0.1 s"],
        );
    }
    refused(
        with("[simulation]\nduration = 1e300"),
        &[
            "simulation.duration = 1.00000e300 s",
            "at most 10000000000 ticks of control.tick = 0.001 s",
        ],
    );
    // A long simulation streams its rows: allowed (`figures`, which keeps
    // them, refuses it: see the CLI tests).
    assert!(with("[simulation]\nduration = 1e6").is_ok());
    refused(
        edited("[plant]", "[plant]\nsubsteps = 4294967295"),
        &["plant.substeps = 4294967295", "between 1 and 1000"],
    );
    for interval in ["1e300", "1e-9"] {
        refused(
            with(&format!("[report]\nsummary_interval = {interval}")),
            &["report.summary_interval = ", "between 0.1 and 86400 s"],
        );
    }
    refused(
        with("[faults]\nsolver_delay_ms = 1e14"),
        &[
            "faults.solver_delay_ms = 1.00000e14",
            "between 0 and 3600000 ms",
        ],
    );
    refused(
        with("[realtime]\nspin_us = 1000.0"),
        &[
            "realtime.spin_us = 1000 µs",
            "shorter than control.tick = 0.001 s",
        ],
    );
    assert!(with("[realtime]\nspin_us = 999.0").is_ok());
}

#[test]
fn echoed_values_are_short() {
    assert_eq!(
        echo("1e300".parse::<f64>().unwrap().to_string()),
        "1.00000e300"
    );
    assert_eq!(echo("-5".into()), "-5");
    assert_eq!(echo("0.52".into()), "0.52");
    let long = echo("x".repeat(1000));
    assert_eq!(long.chars().count(), limits::MAX_ECHO_CHARS + 1);
    assert!(long.ends_with('…'));
}
