use super::*;
use crate::control::TripCause;

/// A clean 10 s run at 1 kHz with h = 0.5 s.
fn clean() -> Summary {
    Summary {
        cycles: 10_000,
        intervals_due: 20,
        tick_period_us: 1000.0,
        loop_latency_p99_us: 80.0,
        loop_latency_max_us: 40_000.0,
        ..Summary::default()
    }
}

fn degraded_by(s: Summary, word: &str) {
    match verdict(&s) {
        Verdict::Degraded(why) => assert!(why.iter().any(|w| w.contains(word)), "{why:?}"),
        v => panic!("{v} for {s:?}"),
    }
}

#[test]
fn a_clean_run_is_healthy() {
    assert_eq!(verdict(&clean()), Verdict::Healthy);
    assert_eq!(verdict(&clean()).to_string(), "healthy");
    // An empty summary (nothing run yet) breaks no rule.
    assert_eq!(verdict(&Summary::default()), Verdict::Healthy);
}

#[test]
fn a_run_where_every_solve_failed_has_failed() {
    let s = Summary {
        deadline_misses: 20,
        solver_failures: 21,
        ..clean()
    };
    assert_eq!(
        verdict(&s).to_string(),
        "failed: every solve failed (21 failures, no plan for any of the 20 intervals due); deadline misses 20/20 intervals (> 1 %)"
    );
    // One plan adopted, however late, is a run that followed a plan.
    let late = Summary {
        late_adoptions: 1,
        ..s
    };
    assert!(
        matches!(verdict(&late), Verdict::Degraded(_)),
        "{}",
        verdict(&late)
    );
    // Misses without failed solves (slow solves) only degrade.
    let slow = Summary {
        solver_failures: 0,
        ..s
    };
    assert!(
        matches!(verdict(&slow), Verdict::Degraded(_)),
        "{}",
        verdict(&slow)
    );
}

#[test]
fn deadline_misses_above_one_percent_degrade() {
    let s = Summary {
        intervals_due: 200,
        deadline_misses: 2,
        ..clean()
    };
    assert_eq!(verdict(&s), Verdict::Healthy, "1 % is tolerated");
    degraded_by(
        Summary {
            deadline_misses: 3,
            ..s
        },
        "deadline misses 3/200",
    );
}

#[test]
fn skipped_periods_above_one_percent_degrade() {
    // 1 % of the 10,000 ticks run plus the ones skipped.
    let s = Summary {
        missed_periods: 103,
        ..clean()
    };
    assert_eq!(
        verdict(&Summary {
            missed_periods: 101,
            ..s
        }),
        Verdict::Healthy
    );
    degraded_by(s, "missed periods 103/10103");
}

#[test]
fn stale_samples_above_one_percent_degrade() {
    assert_eq!(
        verdict(&Summary {
            stale_samples: 100,
            ..clean()
        }),
        Verdict::Healthy
    );
    degraded_by(
        Summary {
            stale_samples: 101,
            ..clean()
        },
        "stale samples",
    );
}

#[test]
fn latency_p99_above_half_a_tick_degrades() {
    // The largest latency (40 ms here) is not judged, the 99th percentile is.
    let s = Summary {
        loop_latency_p99_us: 500.0,
        ..clean()
    };
    assert_eq!(verdict(&s), Verdict::Healthy);
    degraded_by(
        Summary {
            loop_latency_p99_us: 501.0,
            ..s
        },
        "half a tick (500 us)",
    );
}

#[test]
fn a_recovered_trip_degrades_and_a_fatal_one_fails() {
    let recovered = Summary {
        safety_trips: 1,
        recovered_trips: 1,
        last_trip: Some(TripCause::StaleSample),
        ..clean()
    };
    assert_eq!(
        verdict(&recovered).to_string(),
        "degraded: 1 safety trip recovered (the last for stale_sample)"
    );
    assert_eq!(
        verdict(&Summary {
            safety_trips: 3,
            recovered_trips: 3,
            ..recovered
        })
        .to_string(),
        "degraded: 3 safety trips recovered (the last for stale_sample)"
    );
    for cause in [
        TripCause::StateOutOfEnvelope,
        TripCause::NonFiniteState,
        TripCause::DeadThread,
        TripCause::StalledThread,
    ] {
        let s = Summary {
            safety_trips: 1,
            last_trip: Some(cause),
            ..clean()
        };
        assert_eq!(
            verdict(&s).to_string(),
            format!("failed: fatal trip {}", cause.name())
        );
    }
    // A recovered trip before the fatal one is reported after it.
    let s = Summary {
        safety_trips: 2,
        recovered_trips: 1,
        last_trip: Some(TripCause::StateOutOfEnvelope),
        safe_since_s: Some(7.25),
        ..clean()
    };
    assert_eq!(
        verdict(&s).to_string(),
        "failed: fatal trip state_out_of_envelope; 1 safety trip recovered"
    );
    // A fatal cause on top of a stale trip that never recovered: two
    // trips, none recovered.
    let s = Summary {
        recovered_trips: 0,
        ..s
    };
    assert_eq!(
        verdict(&s).to_string(),
        "failed: fatal trip state_out_of_envelope"
    );
}

#[test]
fn a_trip_that_still_holds_is_told_as_held_not_as_recovered() {
    // The sensor died at t = 4.2 s and has not come back.
    let held = Summary {
        safety_trips: 1,
        last_trip: Some(TripCause::StaleSample),
        safe_since_s: Some(4.2),
        ..clean()
    };
    assert_eq!(
        verdict(&held).to_string(),
        "degraded: in the safe state since t = 4.200 s (stale_sample)"
    );
    // Two earlier trips recovered; their cause is not the one held.
    let s = Summary {
        safety_trips: 3,
        recovered_trips: 2,
        ..held
    };
    assert_eq!(
        verdict(&s).to_string(),
        "degraded: in the safe state since t = 4.200 s (stale_sample); 2 safety trips recovered"
    );
}

#[test]
fn a_non_finite_input_fails() {
    let s = Summary {
        non_finite_inputs: 1,
        ..clean()
    };
    assert_eq!(verdict(&s).word(), "failed");
}

#[test]
fn unconverged_plans_dropped_reports_and_record_errors_degrade() {
    degraded_by(
        Summary {
            unconverged_plans: 1,
            ..clean()
        },
        "unconverged",
    );
    degraded_by(
        Summary {
            dropped_reports: 1,
            ..clean()
        },
        "dropped reports",
    );
    degraded_by(
        Summary {
            record_errors: 1,
            ..clean()
        },
        "record errors",
    );
}

#[test]
fn an_undeclared_slow_robot_is_told_which_rate_to_declare() {
    // A 50 Hz robot over the link against the 1 ms tick, its rate not
    // declared: every gap between two states outlasts the 10 ms sample age.
    let slow = Summary {
        safety_trips: 150,
        recovered_trips: 150,
        last_trip: Some(TripCause::StaleSample),
        state_rate_hz: 49.9,
        rate_key: Some("plant.state_rate"),
        ..clean()
    };
    assert_eq!(
        verdict(&slow).to_string(),
        "degraded: 150 safety trips recovered (the last for stale_sample); samples arrive at 49.9 Hz and no state rate is declared: set plant.state_rate = 50"
    );
    // Declared (or in process): nothing to suggest.
    let declared = Summary {
        rate_key: None,
        ..slow
    };
    assert_eq!(
        verdict(&declared).to_string(),
        "degraded: 150 safety trips recovered (the last for stale_sample)"
    );
    // A sensor that died: its trip holds, and its falling average is no rate.
    let dead = Summary {
        recovered_trips: 0,
        safety_trips: 1,
        safe_since_s: Some(2.0),
        state_rate_hz: 20.0,
        ..slow
    };
    assert!(
        !verdict(&dead).to_string().contains("declare"),
        "{}",
        verdict(&dead)
    );
    // A 200 Hz ROS 2 robot: no trip, but stale between two states.
    let ros2 = Summary {
        safety_trips: 0,
        recovered_trips: 0,
        last_trip: None,
        stale_samples: clean().cycles / 2,
        state_rate_hz: 200.0,
        rate_key: Some("ros2.state_rate"),
        ..clean()
    };
    assert!(
        verdict(&ros2).to_string().ends_with(
            "; samples arrive at 200.0 Hz and no state rate is declared: set ros2.state_rate = 200"
        ),
        "{}",
        verdict(&ros2)
    );
}
