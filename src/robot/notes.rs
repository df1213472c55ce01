//! What `rhcd plant` says in its log about the inputs it refuses: the first
//! of each reason, once, as the daemon's link notes do for states
//! (`link::notes`), so that a refusal is seen without a flood at the tick
//! rate. `rejected_datagrams` counts every one.

use crate::link::notes::{REFUSED_BITS, bit};
use crate::link::protocol::Refused;

/// Why an input was refused, beyond the protocol's own checks.
#[derive(Clone, Copy, Debug)]
pub enum Refusal<'a> {
    /// The protocol's checks (size, magic, version, flags, model, MAC, …).
    Wire(&'a Refused),
    /// Addressed to another robot session.
    OtherRobot(u64),
    /// A number outside the actuators' limits.
    OutOfBounds,
    /// A number beyond any actuator's (the config sets no bounds).
    Absurd,
    /// From a daemon run (the first) other than the one this robot session
    /// follows (the second).
    OtherDaemon(u64, u64),
    /// An answer to a state this robot never sent (a forged one's).
    NotOurs,
}

/// Which reasons have been logged, one bit each.
#[derive(Clone, Copy, Debug, Default)]
pub struct Notes(u32);

impl Notes {
    /// Logs `why` if it is the first of its kind.
    pub fn refused(&mut self, why: Refusal) {
        let mask = match why {
            Refusal::Wire(r) => bit(r),
            Refusal::OtherRobot(_) => 1 << REFUSED_BITS,
            Refusal::OutOfBounds => 1 << (REFUSED_BITS + 1),
            Refusal::OtherDaemon(..) => 1 << (REFUSED_BITS + 2),
            Refusal::Absurd => 1 << (REFUSED_BITS + 3),
            Refusal::NotOurs => 1 << (REFUSED_BITS + 6),
        };
        if self.0 & mask != 0 {
            return;
        }
        self.0 |= mask;
        let why = match why {
            Refusal::Wire(r) => r.to_string(),
            Refusal::OtherRobot(s) => format!("addressed to robot session {s:#018x}, not ours"),
            Refusal::OutOfBounds => "an input outside the model's bounds".into(),
            Refusal::Absurd => format!(
                "an input of magnitude above {:e} (no actuator's; set control.input_min/input_max for tighter bounds)",
                crate::link::setup::MAX_INPUT
            ),
            Refusal::NotOurs => "it answers a state this robot never sent (numbered beyond its newest, or stamped after now: a state forged in its name)".into(),
            Refusal::OtherDaemon(s, ours) => format!(
                "from daemon run {s:#018x}, not {ours:#018x}, the one this robot session follows (an earlier run's input, replayed; a new daemon run is followed with a new session)"
            ),
        };
        tracing::warn!(
            target: "rhcd::robot",
            "an input refused: {why} (counted in rejected_datagrams; logged once)"
        );
    }

    /// An input refused as late: it answers a state measured `age_ns` ago,
    /// more than `limit_ns` (logged once).
    pub fn late_input(&mut self, age_ns: u64, limit_ns: u64) {
        let mask = 1 << (REFUSED_BITS + 5);
        if self.0 & mask == 0 {
            self.0 |= mask;
            tracing::warn!(
                target: "rhcd::robot",
                "an input refused: it answers a state measured {:.3} s ago, more than its timeout of {:.3} s (held on the way, or replayed) (counted in late_inputs; logged once)",
                age_ns as f64 / 1e9,
                limit_ns as f64 / 1e9
            );
        }
    }

    /// A state not sent because it is not finite (logged once).
    pub fn nonfinite_state(&mut self) {
        let mask = 1 << (REFUSED_BITS + 4);
        if self.0 & mask == 0 {
            self.0 |= mask;
            tracing::warn!(
                target: "rhcd::robot",
                "a state not sent: a number in it is not finite (counted in nonfinite_states; logged once)"
            );
        }
    }
}
