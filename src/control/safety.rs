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
    /// In the safe state, the last finite input is held this many ticks, then
    /// the input is zero.
    pub hold_ticks: u64,
    /// Consecutive fresh samples needed to leave the safe state.
    pub recovery_ticks: u64,
    /// The envelope: a measured state with a larger norm (in the
    /// controller's coordinates) is out of control, a fatal trip.
    pub max_state: f64,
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
                "the measured state left safety.max_state: zero input, stopping"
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
