//! The domain: `ros2.domain_id` as written, else `ROS_DOMAIN_ID` as every
//! ROS 2 node reads it, else 0. The environment's value is passed in, so
//! that these tests never set the process's environment, which tests that
//! run beside them read.

use super::super::super::validate::ros2::domain_id;
use std::ffi::OsStr;

fn env(v: &str) -> Option<&OsStr> {
    Some(OsStr::new(v))
}

#[test]
fn the_domain_comes_from_ros_domain_id_when_the_key_is_left_out() {
    assert_eq!(domain_id(None, None).unwrap(), 0);
    assert_eq!(domain_id(None, env("7")).unwrap(), 7);
    assert_eq!(domain_id(None, env("0")).unwrap(), 0);
    assert_eq!(domain_id(None, env("232")).unwrap(), 232);
    // rcl takes an empty variable as unset.
    assert_eq!(domain_id(None, env("")).unwrap(), 0);
}

#[test]
fn a_written_domain_id_wins_over_the_environment() {
    assert_eq!(domain_id(Some(3), env("7")).unwrap(), 3);
    assert_eq!(domain_id(Some(0), env("7")).unwrap(), 0);
    // Even over a value that would be refused: it is not read.
    assert_eq!(domain_id(Some(5), env("banana")).unwrap(), 5);
    let err = domain_id(Some(233), env("7")).unwrap_err().to_string();
    assert!(err.starts_with("ros2.domain_id = 233"), "{err}");
}

#[test]
fn a_bad_ros_domain_id_is_refused_on_one_line_naming_it_and_its_value() {
    let long = "9".repeat(10_000);
    for (value, shown) in [
        ("233", "\"233\""),
        ("-1", "\"-1\""),
        ("banana", "\"banana\""),
        (" 7", "\" 7\""),
        ("7.0", "\"7.0\""),
        ("0x10", "\"0x10\""),
        ("65536", "\"65536\""),
        (long.as_str(), "\"999"),
    ] {
        let err = domain_id(None, env(value)).unwrap_err().to_string();
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.starts_with(&format!("ROS_DOMAIN_ID = {shown}")),
            "{value:?}: {err}"
        );
        assert!(err.contains("between 0 and 232"), "{err}");
        assert!(err.contains("ros2.domain_id"), "{err}");
        assert!(err.len() < 400, "a long value is cut: {} chars", err.len());
    }
}
