//! The one assertion the real-time tests make on a daemon's summary. On a
//! shared machine a run fails most often because the host kept the daemon
//! off its cores; a failure then says so on its first line, with the
//! summary's own evidence (the worst wake-up, the periods slept through),
//! next names the fields the failed condition reads, with their values,
//! and gives the whole summary last.
//!
//! The evidence is the fast loop's: its work takes microseconds a tick and
//! it sleeps to absolute deadlines, so a wake-up many periods late is the
//! scheduler's doing, not the daemon's. A dead sensor shows as stale
//! samples on ticks that ran on time (`safety::a_machine_stall_is_not_taken_
//! for_a_dead_sensor`), and is not blamed on the host here.

use rhcd::rt::Summary;
use rhcd::rt::verdict::{MAX_LATENCY_TICKS, MAX_SKIP_FRACTION};
use serde_json::Value;

/// A wake-up this many periods late is a stall of the host: on a quiet
/// 2-core VM the worst of a 5 s run is about 1.5 periods at a 1 ms tick.
pub const STALL_PERIODS: f64 = 10.0;

/// A summary as a test holds it: the daemon's own, in process, or its
/// final log line, parsed.
pub trait AsSummary {
    /// The summary's fields by their logged names.
    fn fields(&self) -> Value;
}

impl AsSummary for Summary {
    fn fields(&self) -> Value {
        serde_json::to_value(self).unwrap()
    }
}

impl AsSummary for Value {
    fn fields(&self) -> Value {
        self.clone()
    }
}

/// A summary and the worst wake-up, µs, of a robot a test runs beside the
/// daemon on a thread of its own that sleeps to absolute deadlines: a
/// robot the host held off its core goes silent, and the daemon rightly
/// counts a lost link, which is the host's doing, not the daemon's.
pub struct WithRobot<'a, S>(pub &'a S, pub f64);

impl<S: AsSummary> AsSummary for WithRobot<'_, S> {
    fn fields(&self) -> Value {
        let mut v = self.0.fields();
        v["robot_wake_up_max_us"] = Value::from(self.1);
        v
    }
}

/// `assert_run!(summary, condition)` or `assert_run!(summary, condition,
/// "format", args…)`: asserts the condition; its failure message is
/// [`failure`]'s. The summary is evaluated only on a failure.
macro_rules! assert_run {
    ($s:expr, $cond:expr $(,)?) => {{
        let holds: bool = $cond;
        if !holds {
            panic!(
                "{}",
                crate::run_assert::failure(&$s, stringify!($cond), None)
            );
        }
    }};
    ($s:expr, $cond:expr, $($message:tt)+) => {{
        let holds: bool = $cond;
        if !holds {
            panic!(
                "{}",
                crate::run_assert::failure(&$s, stringify!($cond), Some(format!($($message)+)))
            );
        }
    }};
}
pub(crate) use assert_run;

/// The last summary a daemon logged as JSON on `stderr`, final or
/// periodic; null when it logged none.
pub fn last_summary(stderr: &str) -> Value {
    stderr
        .lines()
        .rfind(|l| l.contains("\"tick_period_us\""))
        .and_then(|l| serde_json::from_str(l).ok())
        .unwrap_or(Value::Null)
}

/// The host's stall in one line, if the summary shows one: a wake-up at
/// least [`STALL_PERIODS`] late, periods skipped above the verdict's share
/// or a wake-up 99th percentile above its half tick, while the fast loop's
/// own work stayed within its period.
pub fn host_stall(s: &Value) -> Option<String> {
    let f = |k: &str| s[k].as_f64();
    let robot = f("robot_wake_up_max_us")
        .zip(f("tick_period_us"))
        .filter(|(late, period)| *late >= STALL_PERIODS * period)
        .map(|(late, _)| {
            format!(
                "the host stalled the robot beside the daemon: its worst wake-up {:.1} ms late; \
                 rerun on a quieter machine",
                late / 1e3
            )
        });
    daemon_stall(s).or(robot)
}

/// [`host_stall`] of the daemon's own fast loop.
fn daemon_stall(s: &Value) -> Option<String> {
    let f = |k: &str| s[k].as_f64();
    let (period, worst, p99, work) = (
        f("tick_period_us")?,
        f("loop_latency_max_us")?,
        f("loop_latency_p99_us")?,
        f("loop_exec_max_us")?,
    );
    let (missed, cycles) = (f("missed_periods")?, f("cycles")?);
    let stale = f("stale_samples").unwrap_or(0.0);
    let stalled = worst >= STALL_PERIODS * period
        || missed > MAX_SKIP_FRACTION * (cycles + missed)
        || p99 > MAX_LATENCY_TICKS * period;
    (stalled && work < period).then(|| {
        format!(
            "the host stalled the daemon: worst wake-up {:.1} ms late at a {:.1} ms tick \
             (its own work at most {:.3} ms a tick), {missed} periods missed, {stale} stale \
             samples; rerun on a quieter machine",
            worst / 1e3,
            period / 1e3,
            work / 1e3,
        )
    })
}

/// The summary's fields `condition` reads (`s.cycles`, `s["cycles"]`),
/// each with its value, in the order it reads them.
fn fields_read(s: &Value, condition: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    let words = condition.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'));
    for w in words.filter(|w| !w.is_empty()) {
        // The in-process summary's `last_trip` is logged by its cause.
        let w = if w == "last_trip" {
            "last_trip_cause"
        } else {
            w
        };
        let shown = format!("{w} = {}", s[w]);
        if s.get(w).is_some() && !out.contains(&shown) {
            out.push(shown);
        }
    }
    out
}

/// The message of a failed `condition` on `summary`: the host's stall if
/// it shows one, the condition with the fields it reads (or `message`,
/// the test's own words, and the fields), then the whole summary.
pub fn failure(summary: &impl AsSummary, condition: &str, message: Option<String>) -> String {
    let s = summary.fields();
    let mut lines: Vec<String> = host_stall(&s).into_iter().collect();
    let fields = fields_read(&s, condition).join(", ");
    let what = message.unwrap_or_else(|| format!("failed: {condition}"));
    lines.push(if fields.is_empty() {
        what
    } else {
        format!("{what} ({fields})")
    });
    lines.push(format!("the whole summary: {s}"));
    lines.join("\n")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::common::repo_file;

    /// A final summary of tests/data/summaries, as `rhcd run --config
    /// config/paper.toml --duration 5 --log-format json` logged it on a
    /// 2-core VM at load 7-9: `clean` ran alone, `stopped` was sent SIGSTOP
    /// 2.5 s in and SIGCONT 0.3 s later.
    fn captured(name: &str) -> Value {
        let path = repo_file(&format!("tests/data/summaries/{name}.json"));
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
    }

    #[test]
    fn a_failure_on_a_stalled_run_blames_the_host_first_with_its_figures() {
        let s = captured("stopped");
        let m = failure(&s, r#"s["missed_periods"] == 0"#, None);
        let lines: Vec<&str> = m.lines().collect();
        assert_eq!(
            lines[0],
            "the host stalled the daemon: worst wake-up 301.7 ms late at a 1.0 ms tick \
             (its own work at most 0.005 ms a tick), 308 periods missed, 7 stale samples; \
             rerun on a quieter machine"
        );
        assert_eq!(
            lines[1],
            r#"failed: s["missed_periods"] == 0 (missed_periods = 308)"#
        );
        assert!(lines[2].starts_with("the whole summary: {"), "{m}");
        assert_eq!(lines.len(), 3);
    }

    #[test]
    fn a_failure_on_a_clean_run_names_the_field_and_not_the_host() {
        let s = captured("clean");
        let m = failure(
            &s,
            "s.deadline_misses <= s.intervals_due / 100 && s.safety_trips == 0",
            None,
        );
        let lines: Vec<&str> = m.lines().collect();
        // Its one missed period and 1.5 ms worst wake-up are no stall.
        assert_eq!(
            lines[0],
            "failed: s.deadline_misses <= s.intervals_due / 100 && s.safety_trips == 0 \
             (deadline_misses = 0, intervals_due = 9, safety_trips = 0)"
        );
        assert_eq!(lines.len(), 2);
        // The test's own words replace the condition; a local is no field.
        let m = failure(&s, "rel < 0.05", Some("cost 1 vs 2".into()));
        assert_eq!(m.lines().next(), Some("cost 1 vs 2"));
    }

    #[test]
    fn an_in_process_summary_is_read_by_the_same_names() {
        let s = Summary {
            tick_period_us: 1000.0,
            cycles: 4644,
            missed_periods: 308,
            loop_latency_max_us: 301_727.743,
            loop_exec_max_us: 5.291,
            ..Default::default()
        };
        let m = failure(&s, "s.cycles > 5000", None);
        assert!(
            m.starts_with("the host stalled the daemon: worst wake-up 301.7 ms"),
            "{m}"
        );
        assert!(m.contains("failed: s.cycles > 5000 (cycles = 4644)"), "{m}");
        // A robot held off its core 25 ms is the host's; 2 ms is no stall.
        let quiet = Summary {
            missed_periods: 0,
            loop_latency_max_us: 1_500.0,
            ..s
        };
        assert!(host_stall(&WithRobot(&quiet, 2_000.0).fields()).is_none());
        let m = failure(&WithRobot(&quiet, 25_000.0), "s.link_losses == 1", None);
        assert!(
            m.starts_with(
                "the host stalled the robot beside the daemon: its worst wake-up 25.0 ms"
            ),
            "{m}"
        );
        // The fast loop's own work past its period is not the host's.
        let s = Summary {
            loop_exec_max_us: 20_000.0,
            ..s
        };
        assert!(host_stall(&s.fields()).is_none());
    }
}
