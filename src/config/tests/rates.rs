//! The declared state rate: the ages it sets (when a sample is stale, and
//! `safety.max_sample_age` left out) and the ages it refuses. Each figure
//! below is worked by hand from the default tick of 1 ms.

use super::*;

#[test]
fn a_fifty_hertz_rate_makes_a_sample_stale_after_three_periods_and_trips_after_them() {
    let cfg = edited(
        "initial_state = [6.0, 2.0, 5.0, -4.0]",
        "initial_state = [6.0, 2.0, 5.0, -4.0]\nstate_rate = 50.0",
    )
    .unwrap();
    assert_eq!(cfg.plant.state_rate, Some(50.0));
    // 3 periods of 20 ms = 60 ticks; the default age is 60 ms too (longer than 10 ms).
    assert_eq!(cfg.safety.stale_ticks, 60);
    assert_eq!(cfg.safety.max_sample_age, 60);
}

#[test]
fn without_a_rate_a_sample_is_stale_after_three_ticks_and_trips_after_ten() {
    let cfg = with("").unwrap();
    assert_eq!(cfg.plant.state_rate, None);
    assert_eq!(cfg.safety.stale_ticks, 3);
    assert_eq!(cfg.safety.max_sample_age, 10);
    // A fast robot: 3 periods of 1 ms are 3 ticks, the age stays 10 ms.
    let fast = external("", "").unwrap();
    assert_eq!(fast.safety.max_sample_age, 10);
}

#[test]
fn an_explicit_age_wins_over_the_rate_but_not_one_shorter_than_a_period() {
    let rate = "initial_state = [6.0, 2.0, 5.0, -4.0]\nstate_rate = 50.0";
    let from = "initial_state = [6.0, 2.0, 5.0, -4.0]";
    let cfg = parse(&format!(
        "{}\n[safety]\nmax_sample_age = 0.1",
        MINIMAL.replacen(from, rate, 1)
    ))
    .unwrap();
    assert_eq!(cfg.safety.max_sample_age, 100);
    assert_eq!(cfg.safety.stale_ticks, 60);
    refused(
        parse(&format!(
            "{}\n[safety]\nmax_sample_age = 0.01",
            MINIMAL.replacen(from, rate, 1)
        )),
        &[
            "safety.max_sample_age = 0.01",
            "shorter than one period of plant.state_rate = 50 Hz",
        ],
    );
}

#[test]
fn a_link_robot_declares_its_rate_on_the_plant_and_a_ros2_robot_in_ros2() {
    let text = MINIMAL.replacen(
        "[plant]\nkind = \"double_integrator\"",
        "[plant]\nkind = \"external\"\nstate_rate = 50.0\n\n[plant.robot]\nkind = \"double_integrator\"",
        1,
    );
    let cfg = parse(&text).unwrap();
    assert_eq!(
        (cfg.plant.state_rate, cfg.safety.max_sample_age),
        (Some(50.0), 60)
    );
    // Its inputs answer states up to a period (20 ms) old: the input
    // timeout left out is 3 periods too, 60 ms, not the 20 ms default a
    // robot would refuse many of them by; as written, it stays.
    assert_eq!(cfg.link.timeout_ns, 60_000_000);
    let written = parse(&format!("{text}\n[link]\ntimeout = 0.03\n")).unwrap();
    assert_eq!(written.link.timeout_ns, 30_000_000);
    assert_eq!(external("", "").unwrap().link.timeout_ns, 20_000_000);
    refused(
        external("\nstate_rate = 50.0", ""),
        &[
            "plant.robot.state_rate = 50",
            "declared once, as plant.state_rate",
        ],
    );
    refused(
        edited(
            "initial_state = [6.0, 2.0, 5.0, -4.0]",
            "initial_state = [6.0, 2.0, 5.0, -4.0]\nstate_rate = 0.5",
        ),
        &["plant.state_rate = 0.5", "between 1 and 100000 Hz"],
    );
}

#[test]
fn a_ros2_robot_declares_its_rate_in_ros2() {
    let cfg = super::ros2::with_ros2("ros2", Some("state_rate = 50.0")).unwrap();
    assert_eq!(
        (
            cfg.plant.state_rate,
            cfg.safety.stale_ticks,
            cfg.safety.max_sample_age
        ),
        (Some(50.0), 60, 60)
    );
    // config/ros2.toml has no [safety] table.
    let text = super::ros2::text("ros2").replacen("[ros2]", "[ros2]\nstate_rate = 50.0", 1);
    refused(
        parse(&format!("{text}\n[safety]\nmax_sample_age = 0.015\n")),
        &["safety.max_sample_age = 0.015", "ros2.state_rate = 50 Hz"],
    );
}
