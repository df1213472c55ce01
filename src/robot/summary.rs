//! What `rhcd plant` tells of its run: its summary, one log event.

/// What the robot side saw.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RobotSummary {
    /// Ticks stepped.
    pub ticks: u64,
    /// Inputs accepted.
    pub inputs: u64,
    /// Datagrams refused: by the protocol's checks (size, magic, version,
    /// flags, model, MAC, non-finite), for another robot session, of a
    /// daemon run other than the one its session follows, or outside the
    /// bounds.
    pub rejected_datagrams: u64,
    /// Robot sessions drawn after the first (inputs stopped for 1 s).
    pub robot_sessions: u64,
    /// Daemon runs followed (a restarted daemon is a new one, followed by
    /// the robot session drawn after it).
    pub daemon_sessions: u64,
    /// Inputs not newer than the newest accepted.
    pub out_of_order: u64,
    /// Inputs refused as late: they answer a state this robot measured
    /// longer ago than their timeout (capped by its own `link.timeout`).
    pub late_inputs: u64,
    /// States not sent because a number in them was not finite.
    pub nonfinite_states: u64,
    /// Ticks with zero input because of a STOP.
    pub stop_ticks: u64,
    /// Ticks with zero input because no input had arrived for the timeout
    /// (or none yet).
    pub timeout_ticks: u64,
    /// State sent → the first input answering it received, median, µs.
    pub rtt_p50_us: f64,
    /// The same, 99th percentile, µs.
    pub rtt_p99_us: f64,
}

impl RobotSummary {
    /// Emits the summary as one `tracing` event (target `rhcd::robot`).
    pub fn emit(&self) {
        tracing::info!(
            target: "rhcd::robot",
            ticks = self.ticks,
            inputs = self.inputs,
            rejected_datagrams = self.rejected_datagrams,
            daemon_sessions = self.daemon_sessions,
            robot_sessions = self.robot_sessions,
            out_of_order = self.out_of_order,
            late_inputs = self.late_inputs,
            nonfinite_states = self.nonfinite_states,
            stop_ticks = self.stop_ticks,
            timeout_ticks = self.timeout_ticks,
            rtt_p50_us = self.rtt_p50_us,
            rtt_p99_us = self.rtt_p99_us,
            "robot summary"
        );
    }
}
