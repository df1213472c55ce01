//! How a summary is told: its verdict first, in the log (one `tracing`
//! event), in systemd's `STATUS=` and in `ctl stats`. Apart from the
//! summary's data (`stats`) and the rules that judge it (`verdict`), which
//! both sit below it.

use super::stats::{Link, Summary};
use super::verdict::{Verdict, verdict};
use crate::control::TripCause;

/// The link fields of either link.
const EITHER_LINK: [&str; 2] = ["link_losses", "link_send_errors"];
/// The link fields of the UDP link alone.
const UDP_LINK: [&str; 4] = [
    "rejected_datagrams",
    "out_of_order",
    "link_rtt_p50_us",
    "link_rtt_p99_us",
];
/// The link fields of the ROS 2 link alone.
const ROS2_LINK: [&str; 5] = [
    "ros2_messages_in",
    "ros2_rejected",
    "ros2_goals_superseded",
    "ros2_round_trip_p50_us",
    "ros2_round_trip_p99_us",
];

/// What `ctl stats` answers: the verdict, then the summary's fields, those
/// of a link the run does not have left out as in the log.
pub struct Stats<'a> {
    /// The [`verdict`](super::verdict) on the summary, as logged.
    pub verdict: String,
    /// The summary's fields, at the top level.
    pub summary: &'a Summary,
}

impl serde::Serialize for Stats<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::{Error, SerializeMap};
        let fields = serde_json::to_value(self.summary).map_err(S::Error::custom)?;
        let fields = fields.as_object().expect("a struct serializes to a map");
        let mut map = s.serialize_map(None)?;
        map.serialize_entry("verdict", &self.verdict)?;
        for (k, v) in fields.iter().filter(|(k, _)| self.summary.shows(k)) {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

impl<'a> Stats<'a> {
    /// The verdict on `summary`, with it.
    pub fn of(summary: &'a Summary) -> Self {
        Self {
            verdict: summary.verdict().to_string(),
            summary,
        }
    }
}

impl Summary {
    /// Whether `field` is shown: a link field only in a run with that link.
    fn shows(&self, field: &str) -> bool {
        if EITHER_LINK.contains(&field) {
            self.link != Link::None
        } else if UDP_LINK.contains(&field) {
            self.link == Link::Udp
        } else if ROS2_LINK.contains(&field) {
            self.link == Link::Ros2
        } else {
            true
        }
    }

    /// `v` when `field` is shown: `tracing` leaves out a field that is None.
    fn shown<T>(&self, field: &str, v: T) -> Option<T> {
        self.shows(field).then_some(v)
    }

    /// The verdict on this summary (see [`super::verdict`]).
    pub fn verdict(&self) -> Verdict {
        verdict(self)
    }

    /// The verdict and the key counters on one line, for systemd's `STATUS=`.
    pub fn status_line(&self) -> String {
        format!(
            "{} cycles={} deadline_misses={}/{} safety_trips={} last_trip_cause={} link_losses={} loop_latency_p99_us={:.1} rss_kib={}",
            self.verdict(),
            self.cycles,
            self.deadline_misses,
            self.intervals_due,
            self.safety_trips,
            self.last_trip.map_or("none", TripCause::name),
            self.link_losses,
            self.loop_latency_p99_us,
            self.rss_kib
        )
    }

    /// Emits the summary as one `tracing` event (target `rhcd::summary`):
    /// its message is the verdict, so that a log line starts with it; its
    /// first field is `verdict` too, for JSON logs; then the fields by group,
    /// the link's only in a run with that link (`Summary::link`).
    pub fn emit(&self, kind: &'static str) {
        let verdict = self.verdict().to_string();
        tracing::info!(
            target: "rhcd::summary",
            verdict = verdict.as_str(),
            kind,
            elapsed_s = self.elapsed_s,
            cycles = self.cycles,
            t_s = self.t_s,
            tick_period_us = self.tick_period_us,
            deadline_misses = self.deadline_misses,
            safe_state_misses = self.safe_state_misses,
            intervals_due = self.intervals_due,
            max_consecutive_misses = self.max_consecutive_misses,
            late_adoptions = self.late_adoptions,
            fallbacks = self.fallbacks,
            missed_periods = self.missed_periods,
            stale_samples = self.stale_samples,
            state_rate_hz = self.state_rate_hz,
            loop_latency_p50_us = self.loop_latency_p50_us,
            loop_latency_p99_us = self.loop_latency_p99_us,
            loop_latency_p999_us = self.loop_latency_p999_us,
            loop_latency_max_us = self.loop_latency_max_us,
            loop_exec_p99_us = self.loop_exec_p99_us,
            loop_exec_max_us = self.loop_exec_max_us,
            solver_failures = self.solver_failures,
            solve_time_p50_us = self.solve_time_p50_us,
            solve_time_p99_us = self.solve_time_p99_us,
            solve_time_max_us = self.solve_time_max_us,
            first_solve_us = self.first_solve_us,
            first_solve_iterations = self.first_solve_iterations,
            plan_age_p50_us = self.plan_age_p50_us,
            plan_age_max_us = self.plan_age_max_us,
            pred_error_max = self.pred_error_max,
            unconverged_plans = self.unconverged_plans,
            max_kkt_residual = self.max_kkt_residual,
            max_state_crossing = self.max_state_crossing,
            max_constraint_crossing = self.max_constraint_crossing,
            disturbance_estimate_0 = self.disturbance_estimate_0,
            disturbance_estimate_1 = self.disturbance_estimate_1,
            innovation_rms = self.innovation_rms,
            r_x = self.r_x,
            r_y = self.r_y,
            cost = self.cost,
            b_h_squared = self.b_h_squared,
            max_stage_cost = self.max_stage_cost,
            tracking_error_rms = self.tracking_error_rms,
            tracking_error_max = self.tracking_error_max,
            non_finite_inputs = self.non_finite_inputs,
            safety_trips = self.safety_trips,
            last_trip_cause = self.last_trip.map_or("none", TripCause::name),
            safe_ticks = self.safe_ticks,
            link_losses = self.shown("link_losses", self.link_losses),
            rejected_datagrams = self.shown("rejected_datagrams", self.rejected_datagrams),
            out_of_order = self.shown("out_of_order", self.out_of_order),
            link_send_errors = self.shown("link_send_errors", self.link_send_errors),
            link_rtt_p50_us = self.shown("link_rtt_p50_us", self.link_rtt_p50_us),
            link_rtt_p99_us = self.shown("link_rtt_p99_us", self.link_rtt_p99_us),
            ros2_messages_in = self.shown("ros2_messages_in", self.ros2_messages_in),
            ros2_rejected = self.shown("ros2_rejected", self.ros2_rejected),
            ros2_goals_superseded = self.shown("ros2_goals_superseded", self.ros2_goals_superseded),
            ros2_round_trip_p50_us = self.shown("ros2_round_trip_p50_us", self.ros2_round_trip_p50_us),
            ros2_round_trip_p99_us = self.shown("ros2_round_trip_p99_us", self.ros2_round_trip_p99_us),
            rss_kib = self.rss_kib,
            rss_peak_kib = self.rss_peak_kib,
            dropped_reports = self.dropped_reports,
            record_errors = self.record_errors,
            "{verdict}"
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The keys `ctl stats` answers for a summary of a run with `link`.
    fn keys(link: Link) -> Vec<String> {
        let summary = Summary {
            link,
            ..Summary::default()
        };
        let v = serde_json::to_value(Stats::of(&summary)).unwrap();
        v.as_object().unwrap().keys().cloned().collect()
    }

    #[test]
    fn a_run_shows_the_fields_of_its_own_link_alone() {
        let named = [&EITHER_LINK[..], &UDP_LINK, &ROS2_LINK].concat();
        let all = keys(Link::Udp);
        // Every name left out is a field (a misspelt one would never be).
        let fields = serde_json::to_value(Summary::default()).unwrap();
        for f in &named {
            assert!(fields.get(f).is_some(), "{f} is not a field");
        }
        let in_process = keys(Link::None);
        assert!(in_process.contains(&"verdict".to_string()));
        assert!(in_process.contains(&"cycles".to_string()));
        assert!(!in_process.iter().any(|k| named.contains(&k.as_str())));
        // 61 fields (counted by hand in docs/daemon.md's summary table) and
        // the verdict, less 11 in process: 2 of either link, 4 of UDP, 5 of ROS 2.
        assert_eq!(fields.as_object().unwrap().len() + 1, 62);
        assert_eq!(in_process.len(), 51);
        assert!(all.contains(&"link_rtt_p99_us".to_string()));
        assert!(!all.contains(&"ros2_rejected".to_string()));
        let ros2 = keys(Link::Ros2);
        assert!(ros2.contains(&"link_losses".to_string()));
        assert!(ros2.contains(&"ros2_rejected".to_string()));
        assert!(!ros2.contains(&"rejected_datagrams".to_string()));
        assert_eq!((all.len(), ros2.len()), (57, 58));
    }
}
