//! serde's "expected f64" at a key that holds a time: times are plain numbers
//! of seconds (a few keys say `_ms`), and a time typed with its unit
//! (`"20ms"`) is answered with the number meant.

use super::catalogue;
use super::keys::{Declared, Fill, Range};
use super::validate::echo;

/// The unit of `key`'s number, when it is a time.
fn unit(key: &dyn Declared) -> Option<(&'static str, f64)> {
    match key.range() {
        Range::Seconds(..)
        | Range::Ticks(..)
        | Range::Positive(" of seconds")
        | Range::NonNegative(" of seconds")
        | Range::Between(_, _, " s") => Some(("seconds", 1.0)),
        Range::Between(_, _, " ms") => Some(("milliseconds", 1e-3)),
        Range::BelowTick => Some(("microseconds", 1e-6)),
        // `faults.stop`, whose range (after `faults.start`, or inf) is
        // checked by validation.
        _ if key.doc().starts_with("seconds") => Some(("seconds", 1.0)),
        _ => None,
    }
}

/// `text` read as a time with its unit (`20ms`, `0.5 s`, `2min`), in seconds.
fn with_unit(text: &str) -> Option<f64> {
    let text = text.trim();
    let split = text
        .find(|c: char| !(c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E')))
        .filter(|&i| i > 0)?;
    let (number, unit) = text.split_at(split);
    let seconds = match unit.trim() {
        "s" | "sec" | "secs" | "second" | "seconds" => 1.0,
        "ms" | "msec" => 1e-3,
        "us" | "µs" | "μs" => 1e-6,
        "ns" => 1e-9,
        "min" => 60.0,
        "h" => 3600.0,
        _ => return None,
    };
    number.parse::<f64>().ok().map(|v| v * seconds)
}

/// serde's `message` at `path`, its "expected f64" saying what the key
/// counts when it is a time: `expected a number of seconds (did you mean
/// 0.02?)` for `"20ms"`, else an example (the key's default, or 0.5).
pub(super) fn rewrite(path: &str, message: &str) -> Option<String> {
    let head = message.strip_suffix(", expected f64")?;
    let key = catalogue::find(path)?;
    let (unit, scale) = unit(key)?;
    let typed = head
        .strip_prefix("invalid type: string \"")
        .and_then(|t| t.strip_suffix('"'));
    let meant = match typed.and_then(with_unit) {
        Some(s) => format!(" (did you mean {}?)", echo((s / scale).to_string())),
        None => {
            let example = match key.fill() {
                Fill::Value(_, toml::Value::Float(v)) if v.is_finite() && v > 0.0 => v,
                _ => 0.5,
            };
            format!(", e.g. {}", echo(example.to_string()))
        }
    };
    Some(format!("{head}, expected a number of {unit}{meant}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_time_with_its_unit_is_answered_in_the_keys_unit() {
        let at = |path: &str, typed: &str| {
            rewrite(
                path,
                &format!("invalid type: string \"{typed}\", expected f64"),
            )
        };
        // 20 ms = 0.02 s, 1.5 min = 90 s, 2 s = 2000 ms (by hand).
        assert_eq!(
            at("control.sampling_period", "20ms").as_deref(),
            Some(
                "invalid type: string \"20ms\", expected a number of seconds (did you mean 0.02?)"
            )
        );
        assert!(
            at("ocp.horizon", "1.5 min")
                .unwrap()
                .ends_with("(did you mean 90?)")
        );
        assert!(
            at("faults.spike_ms", "2s")
                .unwrap()
                .ends_with("expected a number of milliseconds (did you mean 2000?)")
        );
        // Not a time with a unit: an example, the key's default (1 ms).
        assert!(
            at("control.tick", "fast")
                .unwrap()
                .ends_with("seconds, e.g. 0.001")
        );
        // Not a time: serde's message stays.
        assert_eq!(at("plant.mass", "4kg"), None);
        assert_eq!(rewrite("ocp.horizon", "missing field `horizon`"), None);
    }

    /// Every key whose README line speaks of seconds takes the hint.
    #[test]
    fn every_key_in_seconds_is_known_as_one() {
        for key in catalogue::all() {
            let doc = key.doc();
            let says = doc.starts_with("seconds")
                || doc.contains(" in s,")
                || doc.contains(" in s;")
                || doc.contains(" in s ");
            if says {
                assert_eq!(unit(key).map(|u| u.0), Some("seconds"), "{}", key.name());
            }
        }
        let timed: Vec<&str> = catalogue::all()
            .filter(|k| unit(*k).is_some())
            .map(|k| k.name())
            .collect();
        // By the key table: 15 in seconds, 4 in ms, 1 in µs.
        assert_eq!(timed.len(), 20, "{timed:?}");
    }
}
