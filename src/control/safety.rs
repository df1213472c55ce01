//! The fast loop's safety limits and the causes of a trip.
//!
//! The checks that must act within a tick (a stale or non-finite sample, a
//! non-finite input) run in the fast loop itself, on numbers it already has:
//! no thread has to notice them first. What they trip into is the safe state
//! ([`super::Mode::Safe`]); a driver's supervisor reads the trip counters and
//! stops the run on a fatal cause.

use std::fmt;

/// Limits of the safe state: its times in ticks, and the state envelope.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SafetyConfig {
    /// More ticks than this run without a new sample trip the safe state.
    pub max_sample_age: u64,
    /// More ticks than this run without a new sample make the sample at
    /// hand stale (counted, and judged by the verdict): a few periods of
    /// the plant's state rate, however many ticks that is.
    pub stale_ticks: u64,
    /// In the safe state, the last finite input is held this many ticks, then
    /// the input is zero.
    pub hold_ticks: u64,
    /// Consecutive fresh samples needed to leave the safe state.
    pub recovery_ticks: u64,
    /// The envelope: a measured state whose covered components (see
    /// [`SafetyConfig::envelope`]) have a larger norm is out of control, a
    /// fatal trip.
    pub max_state: f64,
    /// Which states of the controller's the envelope covers, bit i for
    /// state i: its positions and speeds. An angle is left out: a heading
    /// that has turned many times is as much under control as one that has
    /// not, and counting it stopped a unicycle circling 2 m from its origin.
    pub envelope: Envelope,
}

impl SafetyConfig {
    /// The norm of `x`'s covered components, the envelope compares with
    /// `max_state`. It allocates nothing (the fast loop calls it every tick).
    pub fn envelope_norm(&self, x: &[f64]) -> f64 {
        x.iter()
            .enumerate()
            .filter(|&(i, _)| self.envelope.covers(i))
            .map(|(_, v)| v * v)
            .sum::<f64>()
            .sqrt()
    }

    /// The largest norm a set point may have: a margin
    /// ([`SETPOINT_MARGIN`] of `max_state`) inside the envelope, which the
    /// robot's overshoot and its offset from the regulated point take.
    pub fn setpoint_limit(&self) -> f64 {
        self.max_state * (1.0 - SETPOINT_MARGIN)
    }

    /// Whether a set point (or a state) of norm `norm` is inside the
    /// envelope by its margin (a NaN is not).
    pub fn holds_setpoint(&self, norm: f64) -> bool {
        norm <= self.setpoint_limit()
    }

    /// Why a set point is refused: it is not inside the envelope by its margin.
    pub fn outside_margin(&self) -> String {
        format!(
            "outside safety.max_state = {} less its margin of {}% (a set point's norm is at most {})",
            self.max_state,
            SETPOINT_MARGIN * 100.0,
            self.setpoint_limit()
        )
    }
}

/// The share of `safety.max_state` a set point must keep from the
/// envelope's edge: one just inside it is reached with an overshoot that
/// trips the envelope.
pub const SETPOINT_MARGIN: f64 = 0.1;

/// The unit of an angle among a model's states: the one the envelope leaves out.
pub const ANGLE_UNIT: &str = "rad";

/// The states the envelope covers, as a bit set (a model has at most 64).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Envelope(pub u64);

impl Envelope {
    /// Every state.
    pub const ALL: Envelope = Envelope(u64::MAX);

    /// The states whose units are not an angle's ([`ANGLE_UNIT`]).
    pub fn of_units<'a>(units: impl IntoIterator<Item = &'a str>) -> Self {
        Envelope(
            units
                .into_iter()
                .enumerate()
                .filter(|&(i, u)| i < 64 && u != ANGLE_UNIT)
                .fold(0, |bits, (i, _)| bits | 1 << i),
        )
    }

    /// Whether state `i` is covered.
    pub fn covers(self, i: usize) -> bool {
        i < 64 && self.0 >> i & 1 == 1
    }
}

/// Why the fast loop entered the safe state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TripCause {
    /// No fresh sample for longer than `max_sample_age`.
    StaleSample,
    /// The measured state has a non-finite number.
    NonFiniteState,
    /// The measured state left the envelope `safety.max_state`.
    StateOutOfEnvelope,
    /// Neither the plan nor the terminal law gave a finite input.
    NonFiniteInput,
    /// A thread of the daemon died.
    DeadThread,
    /// A timed thread (fast loop, plant) stopped ticking.
    StalledThread,
}

impl TripCause {
    /// The name used in logs and summaries.
    pub fn name(self) -> &'static str {
        match self {
            TripCause::StaleSample => "stale_sample",
            TripCause::NonFiniteState => "non_finite_state",
            TripCause::StateOutOfEnvelope => "state_out_of_envelope",
            TripCause::NonFiniteInput => "non_finite_input",
            TripCause::DeadThread => "dead_thread",
            TripCause::StalledThread => "stalled_thread",
        }
    }

    /// True when the run cannot go on: the daemon stops, with an error, after
    /// writing its final summary and flushing its record.
    pub fn is_fatal(self) -> bool {
        matches!(
            self,
            TripCause::NonFiniteState
                | TripCause::StateOutOfEnvelope
                | TripCause::DeadThread
                | TripCause::StalledThread
        )
    }

    /// What an operator reads in the log.
    pub fn explanation(self) -> &'static str {
        match self {
            TripCause::StaleSample => {
                "no fresh plant sample within safety.max_sample_age: holding the last input, then zero, until samples return"
            }
            TripCause::NonFiniteState => "the measured state is not finite: zero input, stopping",
            TripCause::StateOutOfEnvelope => {
                "the measured state (its positions and speeds) left safety.max_state: zero input, stopping"
            }
            TripCause::NonFiniteInput => {
                "no finite input from the plan or the terminal law: holding the last finite input, then zero"
            }
            TripCause::DeadThread => "a daemon thread died: stopping",
            TripCause::StalledThread => {
                "the fast loop or the plant thread stopped ticking for over a second: stopping"
            }
        }
    }
}

impl fmt::Display for TripCause {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_envelope_leaves_angles_out() {
        // The paper's unicycle: x, y, theta, v, omega.
        let envelope = Envelope::of_units(["m", "m", "rad", "m/s", "rad/s"]);
        assert_eq!(envelope, Envelope(0b11011));
        let cfg = SafetyConfig {
            max_sample_age: 1,
            stale_ticks: 1,
            hold_ticks: 1,
            recovery_ticks: 1,
            max_state: 20.0,
            envelope,
        };
        // theta = 10 000 rad with the robot 2 m from the origin.
        assert_eq!(cfg.envelope_norm(&[2.0, 0.0, 1e4, 0.0, 0.0]), 2.0);
        assert_eq!(cfg.envelope_norm(&[3.0, 0.0, 1e4, 4.0, 0.0]), 5.0);
        let all = SafetyConfig {
            envelope: Envelope::ALL,
            ..cfg
        };
        assert_eq!(all.envelope_norm(&[3.0, 4.0]), 5.0);
        assert!((cfg.setpoint_limit() - 18.0).abs() < 1e-12);
        assert!(cfg.outside_margin().contains("margin of 10%"));
    }
}
