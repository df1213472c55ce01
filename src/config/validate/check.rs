//! The checks validation is made of: each returns the value as written or
//! the one-line error naming its key and echoing the value, so that every
//! section reads as a list of keys and what each must be.

use super::super::{ConfigError, limits};
use std::fmt::Display;

/// The error for `value` at `key`, echoed short.
pub(in crate::config) fn invalid(
    key: &str,
    value: impl Display,
    reason: impl Into<String>,
) -> ConfigError {
    ConfigError::Invalid {
        key: key.into(),
        value: echo(value.to_string()),
        reason: reason.into(),
    }
}

/// A value as an error message shows it: a long number with 6 significant
/// digits, anything else cut at [`limits::MAX_ECHO_CHARS`].
pub fn echo(value: String) -> String {
    let value = match value.parse::<f64>() {
        Ok(v) if value.len() > 12 && v.is_finite() => format!("{v:.5e}"),
        _ => value,
    };
    if value.chars().count() <= limits::MAX_ECHO_CHARS {
        return value;
    }
    let cut: String = value.chars().take(limits::MAX_ECHO_CHARS).collect();
    format!("{cut}…")
}

/// `v` when it lies in [lo, hi], else the one-line error naming the range.
pub(in crate::config) fn within(
    key: &str,
    v: f64,
    lo: f64,
    hi: f64,
    unit: &str,
) -> Result<f64, ConfigError> {
    if v >= lo && v <= hi {
        return Ok(v);
    }
    let hint = if unit == " s" && v > hi {
        milliseconds_hint(v, |s| s >= lo && s <= hi)
    } else {
        String::new()
    };
    Err(invalid(
        key,
        v,
        format!("must be between {lo} and {hi}{unit}{hint}"),
    ))
}

/// `v` when it is a finite number above 0; `unit` ends the message.
pub(in crate::config) fn positive(key: &str, v: f64, unit: &str) -> Result<f64, ConfigError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(invalid(key, v, format!("must be a positive number{unit}")))
    }
}

/// `v` seconds when it is above 0 and at most `max`, the longest plausible
/// `what`; beyond it, the message suspects milliseconds.
pub(in crate::config) fn plausible_seconds(
    key: &str,
    v: f64,
    max: f64,
    what: &str,
) -> Result<f64, ConfigError> {
    let v = positive(key, v, " of seconds")?;
    if v <= max {
        return Ok(v);
    }
    Err(invalid(
        key,
        v,
        format!(
            "{} s is a long {what} (at most {max} s){}",
            echo(v.to_string()),
            milliseconds_hint(v, |s| s <= max)
        ),
    ))
}

/// `; times are in seconds (did you mean v/1000?)` when `v` read as
/// milliseconds would be `fits`, else `; times are in seconds`: the slip a
/// time far too long most likely is.
pub(in crate::config) fn milliseconds_hint(v: f64, fits: impl Fn(f64) -> bool) -> String {
    let s = v / 1e3;
    if fits(s) {
        format!(
            "; times are in seconds (did you mean {}?)",
            echo(s.to_string())
        )
    } else {
        "; times are in seconds".into()
    }
}

/// A time in seconds as messages write it: `5 s`.
pub(in crate::config) fn seconds(v: f64) -> String {
    format!("{} s", echo(v.to_string()))
}

/// `v` when it is a finite number of at least 0; `unit` ends the message.
pub(in crate::config) fn non_negative(key: &str, v: f64, unit: &str) -> Result<f64, ConfigError> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(invalid(
            key,
            v,
            format!("must be a non-negative number{unit}"),
        ))
    }
}

/// `v` when it is finite.
pub(in crate::config) fn finite(key: &str, v: f64) -> Result<f64, ConfigError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(invalid(key, v, "must be finite"))
    }
}

/// `whole / part` (both in seconds) when it is a whole number (to 1e-9
/// relative), else an error naming `key`.
pub(super) fn ratio(key: &str, whole: f64, part: f64, what: &str) -> Result<u64, ConfigError> {
    let n = (whole / part).round();
    if n >= 1.0 && (n * part - whole).abs() <= 1e-9 * whole {
        Ok(n as u64)
    } else {
        Err(invalid(
            key,
            seconds(whole),
            format!("must be a whole multiple of {what} = {}", seconds(part)),
        ))
    }
}

/// `N` finite numbers at `key`, or the one-line error naming `what` they are.
pub(super) fn numbers<const N: usize>(
    key: &str,
    v: &[f64],
    what: &str,
) -> Result<[f64; N], ConfigError> {
    v.try_into()
        .ok()
        .filter(|a: &[f64; N]| a.iter().all(|x| x.is_finite()))
        .ok_or_else(|| {
            invalid(
                key,
                format!("{v:?}"),
                format!("expected {N} finite numbers ({what})"),
            )
        })
}

/// One finite number per name at `key` (a model's states, inputs or set
/// point coordinates), or the one-line error naming them.
pub(super) fn per_name(key: &str, v: &[f64], names: &[&str]) -> Result<Vec<f64>, ConfigError> {
    if v.len() == names.len() && v.iter().all(|x| x.is_finite()) {
        return Ok(v.to_vec());
    }
    let numbers = if names.len() == 1 {
        "number"
    } else {
        "numbers"
    };
    Err(invalid(
        key,
        format!("{v:?}"),
        format!(
            "expected {} finite {numbers} ({})",
            names.len(),
            names.join(", ")
        ),
    ))
}
