//! What validation accepts for one key, and how the key table says it.

use super::super::ConfigError;
use super::super::validate::check::{
    finite, invalid, non_negative, plausible_seconds, positive, within,
};

/// The values a key accepts. Ranges that depend on another key are checked
/// where both are known: [`Range::Ticks`] and [`Range::BelowTick`] on the
/// tick period.
#[derive(Clone, Copy, Debug)]
pub enum Range {
    /// Any value of the key's type, or one checked as a whole (a list, an
    /// address, a path) by validation.
    Any,
    /// A finite number.
    Finite,
    /// A finite number above 0; the message says what it counts
    /// (`" of seconds"`, or `""`).
    Positive(&'static str),
    /// Seconds above 0 and at most the bound, the longest plausible value
    /// of the key named (`"horizon"`): a value beyond it is most likely
    /// written in milliseconds, and the message says so.
    Seconds(f64, &'static str),
    /// A finite number of at least 0; the message says what it counts.
    NonNegative(&'static str),
    /// lo ≤ v ≤ hi, in the unit named.
    Between(f64, f64, &'static str),
    /// Seconds between this many ticks and the bound.
    Ticks(f64, f64),
    /// A probability.
    Probability,
    /// 0 (normal scheduling) or a SCHED_FIFO priority.
    Priority,
    /// Microseconds of at least 0 and shorter than a tick.
    BelowTick,
    /// A `kind` (or the strategy): one of these names, which serde checks.
    OneOf(fn() -> &'static [&'static str]),
}

impl Range {
    /// `v` at `key` when the range holds it, else the one-line error;
    /// `tick` is the tick period for the ranges counted in ticks.
    ///
    /// # Panics
    /// For [`Range::Ticks`] and [`Range::BelowTick`] without a tick.
    pub fn check(&self, key: &str, v: f64, tick: Option<f64>) -> Result<f64, ConfigError> {
        let tick = || tick.expect("a range counted in ticks is checked with the tick");
        match *self {
            Range::Any | Range::OneOf(_) => Ok(v),
            Range::Finite => finite(key, v),
            Range::Positive(unit) => positive(key, v, unit),
            Range::Seconds(max, what) => plausible_seconds(key, v, max, what),
            Range::NonNegative(unit) => non_negative(key, v, unit),
            Range::Between(lo, hi, unit) => within(key, v, lo, hi, unit),
            Range::Ticks(min, max) => within(key, v, min * tick(), max, " s"),
            Range::Probability => {
                if (0.0..=1.0).contains(&v) {
                    Ok(v)
                } else {
                    Err(invalid(key, v, "must be a probability in [0, 1]"))
                }
            }
            Range::Priority => {
                if (0.0..=99.0).contains(&v) {
                    Ok(v)
                } else {
                    Err(invalid(
                        key,
                        v,
                        "must be 0 (normal scheduling) or a SCHED_FIFO priority 1..=99",
                    ))
                }
            }
            Range::BelowTick => {
                let v = non_negative(key, v, " of µs")?;
                let tick = tick();
                if v * 1e-6 >= tick {
                    return Err(invalid(
                        key,
                        format!("{v} µs"),
                        format!(
                            "must be shorter than control.tick = {tick} s (the spin would starve the plant thread)"
                        ),
                    ));
                }
                Ok(v)
            }
        }
    }

    /// The range as the key table says it.
    pub fn describe(&self) -> Option<String> {
        Some(match *self {
            Range::Any => return None,
            Range::Finite => "finite".into(),
            Range::Positive(_) => "> 0".into(),
            Range::Seconds(max, _) => format!("> 0 and at most {max} s"),
            Range::NonNegative(_) => "≥ 0".into(),
            Range::Between(lo, hi, unit) => format!("between {lo} and {hi}{unit}"),
            Range::Ticks(0.0, max) => format!("between 0 and {max} s"),
            Range::Ticks(1.0, max) => format!("between one tick and {max} s"),
            Range::Ticks(min, max) => format!("between {min} ticks and {max} s"),
            Range::Probability => "between 0 and 1".into(),
            Range::Priority => "0 to 99".into(),
            Range::BelowTick => "≥ 0 and shorter than `control.tick`".into(),
            Range::OneOf(names) => {
                let names: Vec<String> = names().iter().map(|n| format!("`{n}`")).collect();
                format!("one of {}", names.join(", "))
            }
        })
    }
}
