use super::*;

/// The envelope of radius `max_state` over every state.
fn envelope(max_state: f64) -> SafetyConfig {
    SafetyConfig {
        max_sample_age: 1,
        stale_ticks: 1,
        hold_ticks: 1,
        recovery_ticks: 1,
        max_state,
        envelope: crate::control::Envelope::ALL,
    }
}

#[test]
fn commands_parse_and_bad_ones_are_refused() {
    assert_eq!(
        parse(r#"{"cmd":"setpoint","point":[1.5,-2]}"#),
        Ok(Command::Setpoint {
            point: [1.5, -2.0].into()
        })
    );
    assert_eq!(parse(r#"{"cmd":"stats"}"#), Ok(Command::Stats));
    for bad in [
        "",
        "{}",
        r#"{"cmd":"fly"}"#,
        r#"{"cmd":"setpoint"}"#,
        r#"{"cmd":"setpoint","point":[1]}"#,
        r#"{"cmd":"setpoint","point":[1,2],"speed":3}"#,
        r#"{"cmd":"setpoint","point":[1e999,0]}"#,
        r#"{"cmd":"stats","extra":1}"#,
    ] {
        assert!(parse(bad).is_err(), "{bad}");
    }
    let far = Command::Setpoint {
        point: [3.0, 4.0].into(),
    };
    let plane = ["p_x", "p_y"];
    let e = reference(&far, &envelope(5.0), &plane)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("point") && e.contains("safety.max_state = 5"),
        "{e}"
    );
    // Inside the envelope but within its margin of the edge.
    let e = reference(&far, &envelope(5.5), &plane)
        .unwrap_err()
        .to_string();
    assert!(e.contains("margin of 10%"), "{e}");
    let ok = reference(&far, &envelope(5.6), &plane).unwrap().unwrap();
    assert_eq!(ok.waypoints(), &[Vector2::new(3.0, 4.0)]);
    // A cart's set point is its position alone.
    let e = reference(&far, &envelope(5.6), &["p"])
        .unwrap_err()
        .to_string();
    assert!(e.contains("set point is p alone"), "{e}");
    // A NaN (as a ROS 2 message may carry) is named, not "outside".
    let nan = Command::Setpoint {
        point: [0.5, f64::NAN].into(),
    };
    let e = reference(&nan, &envelope(5.6), &plane)
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "point = [0.5, NaN]: p_y: the set point must be a finite number"
    );
    let cart = Command::Setpoint {
        point: [0.5, 0.0].into(),
    };
    assert!(reference(&cart, &envelope(5.6), &["p"]).unwrap().is_some());
    let zero_dwell = Command::Waypoints {
        waypoints: vec![[0.0, 0.0].into()],
        dwell: 0.0,
    };
    assert!(
        reference(&zero_dwell, &envelope(5.0), &plane)
            .unwrap_err()
            .to_string()
            .contains("dwell")
    );
    let none = Command::Waypoints {
        waypoints: vec![],
        dwell: 1.0,
    };
    assert!(reference(&none, &envelope(5.0), &plane).is_err());
}

/// `rhcd ctl`'s subcommands are the commands: each parses to the very
/// line the protocol page documents.
#[test]
fn the_command_line_and_the_socket_speak_the_same_commands() {
    use clap::Parser;
    #[derive(clap::Parser)]
    struct Ctl {
        #[command(subcommand)]
        command: Command,
    }
    let line = |args: &[&str]| {
        let ctl = Ctl::try_parse_from(std::iter::once("ctl").chain(args.iter().copied()))
            .unwrap_or_else(|e| panic!("{args:?}: {e}"));
        let line = serde_json::to_string(&ctl.command).unwrap();
        assert_eq!(parse(&line), Ok(ctl.command), "{line}");
        line
    };
    assert_eq!(
        line(&["setpoint", "1", "-1"]),
        r#"{"cmd":"setpoint","point":[1.0,-1.0]}"#
    );
    assert_eq!(
        line(&["waypoints", "--dwell", "4", "0,0", "2,-1.5"]),
        r#"{"cmd":"waypoints","waypoints":[[0.0,0.0],[2.0,-1.5]],"dwell":4.0}"#
    );
    // A point with a negative X follows `--`, as the docs say (clap would
    // take `-1,0` for an option, and its error says to use `--`).
    for args in [
        &["waypoints", "--dwell", "2", "--", "-1,0", "0,-1"][..],
        &["waypoints", "0,-1", "--dwell", "2", "--", "-1,0"],
    ] {
        assert_eq!(
            line(args),
            if args[1] == "0,-1" {
                r#"{"cmd":"waypoints","waypoints":[[0.0,-1.0],[-1.0,0.0]],"dwell":2.0}"#
            } else {
                r#"{"cmd":"waypoints","waypoints":[[-1.0,0.0],[0.0,-1.0]],"dwell":2.0}"#
            },
            "{args:?}"
        );
    }
    for bare in ["stats", "pause", "resume", "reload", "stop"] {
        assert_eq!(line(&[bare]), format!(r#"{{"cmd":"{bare}"}}"#));
    }
    for bad in [
        &["setpoint", "1"][..],
        &["setpoint", "1,2"],
        &["waypoints", "--dwell", "4"],
        &["waypoints", "--dwell", "4", "1;2"],
        &["waypoints", "--dwell", "4", "1,y"],
        &["stats", "1"],
    ] {
        assert!(
            Ctl::try_parse_from(std::iter::once("ctl").chain(bad.iter().copied())).is_err(),
            "{bad:?}"
        );
    }
    assert_eq!(Point::parse("1;2").unwrap_err(), "expected X,Y");
    assert_eq!(Point::parse(" 1, y").unwrap_err(), "\" y\" is not a number");
    // Not sent as null (JSON's NaN and infinity): refused, the coordinate named.
    for (args, said) in [
        (&["setpoint", "nan", "0"][..], "for '<X>': "),
        (&["setpoint", "0", "inf"], "for '<Y>': "),
        (&["waypoints", "--dwell", "4", "0,0", "inf,1"], "X = inf: "),
    ] {
        let e = Ctl::try_parse_from(std::iter::once("ctl").chain(args.iter().copied()))
            .err()
            .unwrap_or_else(|| panic!("{args:?} parsed"))
            .to_string();
        assert!(
            e.contains(said) && e.contains("the set point must be a finite number"),
            "{args:?}: {e}"
        );
    }
}
