//! `Config::parse` on every section's errors: each is one line naming the key
//! (and the value) at fault, and the defaults are the documented ones.

use super::*;

/// The smallest valid file: only the required keys.
const MINIMAL: &str = r#"
[plant]
kind = "double_integrator"
initial_state = [6.0, 2.0, 5.0, -4.0]

[ocp]
horizon = 5.0
step = 0.05
q = [1.0, 1.0, 1.0, 1.0]
r = [1.0, 1.0]

[ocp.terminal]
kind = "care"

[control]
strategy = "modified"
sampling_period = 0.5
"#;

fn parse(text: &str) -> Result<Config, ConfigError> {
    Config::parse(text, "test.toml", &raw::Overrides::default())
}

/// `MINIMAL` with `extra` appended (TOML tables may follow in any order).
fn with(extra: &str) -> Result<Config, ConfigError> {
    parse(&format!("{MINIMAL}\n{extra}"))
}

/// `MINIMAL` with `from` replaced by `to`.
fn edited(from: &str, to: &str) -> Result<Config, ConfigError> {
    assert!(MINIMAL.contains(from), "{from:?}");
    parse(&MINIMAL.replacen(from, to, 1))
}

/// The error's one line, checked to contain every needle.
fn refused(result: Result<Config, ConfigError>, needles: &[&str]) {
    let err = result.expect_err("must be refused").to_string();
    assert_eq!(err.lines().count(), 1, "{err}");
    for n in needles {
        assert!(err.contains(n), "{err:?} lacks {n:?}");
    }
}

#[test]
fn minimal_file_takes_the_documented_defaults() {
    let cfg = parse(MINIMAL).unwrap();
    assert_eq!(cfg.model, ModelKind::DoubleIntegrator);
    assert_eq!(cfg.plant.substeps, defaults::SUBSTEPS);
    assert_eq!(cfg.disturbance, Disturbance::None);
    assert_eq!(cfg.grid.tick_period, defaults::TICK);
    assert_eq!(
        (
            cfg.grid.steps,
            cfg.grid.ticks_per_step,
            cfg.grid.ticks_per_interval
        ),
        (100, 50, 500)
    );
    assert_eq!(
        cfg.control.max_consecutive_misses,
        defaults::MAX_CONSECUTIVE_MISSES
    );
    assert_eq!(cfg.simulation.duration, defaults::DURATION);
    assert_eq!(cfg.simulation.duration_ticks, 20_000);
    assert_eq!(cfg.simulation.plan_delay_ticks, defaults::PLAN_DELAY_TICKS);
    assert!(cfg.reference.waypoints().is_empty() && cfg.bounds.is_none());
    let rt = cfg.realtime;
    assert_eq!(
        (rt.pin, rt.fast_core, rt.plant_core, rt.optimizer_core),
        (
            defaults::PIN,
            defaults::FAST_CORE,
            defaults::PLANT_CORE,
            defaults::OPTIMIZER_CORE
        )
    );
    assert_eq!(
        (rt.fast_priority, rt.plant_priority, rt.optimizer_priority),
        (
            defaults::FAST_PRIORITY,
            defaults::PLANT_PRIORITY,
            defaults::OPTIMIZER_PRIORITY
        )
    );
    assert_eq!(
        (rt.mlockall, rt.spin_ns, rt.timer_slack_ns),
        (defaults::MLOCKALL, 0, defaults::TIMER_SLACK_NS)
    );
    let f = cfg.faults;
    assert_eq!(
        (f.solver_delay, f.failure_rate, f.start, f.seed),
        (0.0, 0.0, 0.0, defaults::FAULTS_SEED)
    );
    assert!(f.stop.is_infinite());
    assert_eq!(cfg.summary_interval, defaults::SUMMARY_INTERVAL);
}

#[test]
fn values_are_kept_as_written_never_coerced() {
    // A timer slack of 0 means "leave the thread's slack as it is".
    let cfg = with("[realtime]\ntimer_slack_ns = 0").unwrap();
    assert_eq!(cfg.realtime.timer_slack_ns, 0);
    let cfg = with("[realtime]\nspin_us = 12.5").unwrap();
    assert_eq!(cfg.realtime.spin_ns, 12_500);
}

#[test]
fn plant_errors() {
    refused(
        edited("kind = \"double_integrator\"", "kind = \"boat\""),
        &["plant.kind = \"boat\"", "unknown plant", "unicycle"],
    );
    refused(
        edited(
            "initial_state = [6.0, 2.0, 5.0, -4.0]",
            "initial_state = [6.0, 2.0]",
        ),
        &["plant.initial_state = [6.0, 2.0]", "4 finite numbers"],
    );
    refused(
        edited("[plant]", "[plant]\nsubsteps = 0"),
        &["plant.substeps = 0", "between 1 and 1000"],
    );
    // A unicycle key on the double integrator is not a key of that kind.
    refused(
        edited("[plant]", "[plant]\nmass = 4.0"),
        &["unknown field `mass`", "plant"],
    );
    let unicycle = "kind = \"unicycle\"\nmass = 4.0\ninertia = 0.08\nla = 0.25\ntheta0 = 0.0";
    assert!(edited("kind = \"double_integrator\"", unicycle).is_ok());
    refused(
        edited(
            "kind = \"double_integrator\"",
            &unicycle.replace("mass = 4.0", "mass = -4.0"),
        ),
        &["plant.mass = -4", "between 0.000001 and 1000000 kg"],
    );
    refused(
        edited(
            "kind = \"double_integrator\"",
            &unicycle.replace("la = 0.25\n", ""),
        ),
        &["missing field `la`"],
    );
}

#[test]
fn model_errors() {
    refused(
        with("[model]\nkind = \"airplane\""),
        &["model.kind = \"airplane\"", "unknown model"],
    );
    refused(
        with("[model]\nkind = \"unicycle\""),
        &[
            "model.kind = \"unicycle\"",
            "needs plant.kind = \"unicycle\"",
        ],
    );
}

#[test]
fn bounds_errors() {
    refused(
        edited("[control]", "[control]\ninput_min = [-1.0, -1.0]"),
        &[
            "control.input_max = (missing)",
            "required with control.input_min",
        ],
    );
    refused(
        edited(
            "[control]",
            "[control]\ninput_min = [-1.0, -1.0]\ninput_max = [1.0, -2.0]",
        ),
        &["control.input_max = [1.0, -2.0]", "must exceed"],
    );
    refused(
        edited(
            "[control]",
            "[control]\ninput_min = [0.5, -1.0]\ninput_max = [1.0, 1.0]",
        ),
        &["control.input_min = [0.5, -1.0]", "contain u = 0"],
    );
    refused(
        edited(
            "[control]",
            "[control]\ninput_min = [-1.0]\ninput_max = [1.0, 1.0]",
        ),
        &["control.input_min = [-1.0]", "2 finite numbers"],
    );
}

#[test]
fn reference_errors() {
    refused(
        with("[reference]\nwaypoints = [[1.0, 2.0]]"),
        &[
            "reference.dwell = (missing)",
            "required with reference.waypoints",
        ],
    );
    refused(
        with("[reference]\nwaypoints = [[1.0, 2.0], [3.0]]\ndwell = 1.0"),
        &["reference.waypoints[1] = [3.0]", "2 finite numbers"],
    );
    refused(
        with("[reference]\ndwell = 1.0"),
        &["reference.dwell = 1", "needs reference.waypoints"],
    );
    refused(
        with("[reference]\nwaypoints = [[1.0, 2.0]]\ndwell = 0.0"),
        &["reference.dwell = 0", "positive"],
    );
}

#[test]
fn disturbance_errors() {
    refused(
        with("[disturbance]\nkind = \"hurricane\""),
        &["disturbance.kind = \"hurricane\"", "unknown disturbance"],
    );
    // A key of another kind is an unknown key of this one.
    refused(
        with("[disturbance]\nkind = \"paper\"\nstd = 1.0"),
        &["unknown field `std`", "disturbance"],
    );
    refused(
        with("[disturbance]\nkind = \"gust\"\nhold = 0.2"),
        &["missing field `std`"],
    );
    refused(
        with("[disturbance]\nkind = \"gust\"\nstd = -1.0\nhold = 0.2"),
        &["disturbance.std = -1", "non-negative"],
    );
    refused(
        with("[disturbance]\nkind = \"sine\"\namplitude = 1.0\nfrequency = 0.0"),
        &["disturbance.frequency = 0", "positive"],
    );
    refused(
        with("[disturbance]\nkind = \"constant\"\naccel = [1.0]"),
        &["disturbance.accel = [1.0]", "2 finite numbers"],
    );
    let cfg = with("[disturbance]\nkind = \"paper\"").unwrap();
    assert_eq!(
        cfg.disturbance,
        Disturbance::Paper {
            amplitude: defaults::PAPER_AMPLITUDE
        }
    );
}

#[test]
fn faults_errors() {
    refused(
        with("[faults]\nfailure_rate = 2.0"),
        &["faults.failure_rate = 2", "probability"],
    );
    refused(
        with("[faults]\nsolver_delay_ms = -1.0"),
        &["faults.solver_delay_ms = -1", "between 0 and 3600000 ms"],
    );
    refused(
        with("[faults]\nstart = 3.0\nstop = 1.0"),
        &["faults.stop = 1", "faults.start = 3"],
    );
    refused(with("[faults]\nspike_every = -1"), &["faults.spike_every"]);
}

#[test]
fn realtime_errors() {
    refused(
        with("[realtime]\nfast_priority = 120"),
        &["realtime.fast_priority = 120", "1..=99"],
    );
    refused(
        with("[realtime]\nspin_us = -3.0"),
        &["realtime.spin_us = -3", "non-negative"],
    );
    refused(with("[realtime]\ncores = 2"), &["unknown field `cores`"]);
}

#[test]
fn grid_and_strategy_errors() {
    refused(
        edited("sampling_period = 0.5", "sampling_period = 0.52"),
        &["control.sampling_period = 0.52", "multiple of ocp.step"],
    );
    refused(
        edited("[control]", "[control]\ntick = 0.003"),
        &["ocp.step = 0.05", "multiple of control.tick"],
    );
    refused(
        edited("strategy = \"modified\"", "strategy = \"fast\""),
        &["control.strategy = \"fast\"", "unknown strategy"],
    );
}

/// Values that parse but would overflow, exhaust memory or hang are refused
/// by what they imply (each of these crashed, aborted or hung before).
#[test]
fn values_are_refused_by_their_consequences() {
    refused(
        edited("horizon = 5.0", "horizon = 1e300"),
        &["ocp.horizon = 1.00000e300", "MiB of plan buffers"],
    );
    refused(
        edited("horizon = 5.0", "horizon = 8e10"),
        &["ocp.horizon = 80000000000", "at most 256 MiB"],
    );
    // 1000 s at 50 ms: 20,000 steps, about 115 MiB: still allowed.
    assert!(edited("horizon = 5.0", "horizon = 1000.0").is_ok());
    for tick in ["1e-10", "1.4e-15", "1e-300", "10.0"] {
        refused(
            edited("[control]", &format!("[control]\ntick = {tick}")),
            &["control.tick = ", "between 0.00005 and 0.1 s"],
        );
    }
    refused(
        with("[simulation]\nduration = 1e300"),
        &[
            "simulation.duration = 1.00000e300",
            "at most 10000000000 ticks",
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
        &["realtime.spin_us = 1000", "shorter than control.tick"],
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

/// `MINIMAL` with its plant as the robot of an external plant.
fn external(robot_extra: &str, extra: &str) -> Result<Config, ConfigError> {
    let text = MINIMAL.replacen(
        "[plant]\nkind = \"double_integrator\"",
        &format!("[plant]\nkind = \"external\"\n\n[plant.robot]\nkind = \"double_integrator\"{robot_extra}"),
        1,
    );
    parse(&format!("{text}\n{extra}"))
}

#[test]
fn external_plant_and_link_errors() {
    let cfg = external("", "").unwrap();
    assert!(cfg.plant.external);
    assert_eq!(cfg.link.listen, defaults::LINK_LISTEN.parse().unwrap());
    assert_eq!(cfg.link.allow.len(), 2);
    assert_eq!(cfg.link.timeout_ns, 20_000_000);
    assert!(!parse(MINIMAL).unwrap().plant.external);
    // The robot's keys are named under plant.robot.
    refused(
        external("\nsubsteps = 0", ""),
        &["plant.robot.substeps = 0", "between 1 and 1000"],
    );
    refused(
        parse(&MINIMAL.replacen(
            "[plant]\nkind = \"double_integrator\"\ninitial_state = [6.0, 2.0, 5.0, -4.0]",
            "[plant]\nkind = \"external\"",
            1,
        )),
        &["missing field `robot`"],
    );
    refused(
        parse(&MINIMAL.replacen(
            "[plant]\nkind = \"double_integrator\"\ninitial_state = [6.0, 2.0, 5.0, -4.0]",
            "[plant]\nkind = \"external\"\n[plant.robot]\nkind = \"external\"\n[plant.robot.robot]\nkind = \"double_integrator\"\ninitial_state = [0.0, 0.0, 0.0, 0.0]",
            1,
        )),
        &["plant.robot.kind = \"external\"", "simulate"],
    );
    // A unicycle model needs a unicycle robot.
    refused(
        external("", "[model]\nkind = \"unicycle\""),
        &["model.kind = \"unicycle\"", "plant.robot"],
    );
    refused(
        external("", "[link]\nlisten = \"localhost:7600\""),
        &["link.listen = \"localhost:7600\"", "numeric host"],
    );
    refused(
        external("", "[link]\nlisten = \"127.0.0.1\""),
        &["link.listen = \"127.0.0.1\"", "host:port"],
    );
    refused(
        external("", "[link]\nallow = []"),
        &["link.allow = []", "at least one"],
    );
    refused(
        external("", "[link]\nallow = [\"127.0.0.1\", \"10.0.0.300\"]"),
        &["link.allow[1] = \"10.0.0.300\"", "IP address"],
    );
    refused(
        external("", "[link]\ntimeout = 0.0005"),
        &["link.timeout = 0.0005", "between 0.001"],
    );
    refused(
        external("", "[link]\nport = 7600"),
        &["unknown field `port`"],
    );
    let cfg = external(
        "",
        "[link]\nlisten = \"[::1]:9000\"\nallow = [\"::1\"]\ntimeout = 0.5",
    )
    .unwrap();
    assert_eq!(cfg.link.listen.port(), 9000);
    assert_eq!(cfg.link.timeout_ns, 500_000_000);
}
