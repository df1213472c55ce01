//! What the ROS 2 link says in the log: each publisher it adopts, and the
//! first of each kind of refusal, so that a refusal is seen once without a
//! flood at the tick rate. `ros2_rejected` counts every one.

use super::state::Rejected;
use super::tf::TfRefused;

/// Goal frames without a transform logged each once; the ones after are
/// counted only (a stream of goals in new frames writes no more lines).
const UNLINKED_FRAMES_LOGGED: usize = 16;

/// Which refusals have been logged.
#[derive(Clone, Debug, Default)]
pub struct Ros2Notes {
    refused: u32,
    undecodable: bool,
    foreign: bool,
    stale: bool,
    goals: u32,
    unlinked: Vec<String>,
    transforms: u32,
}

/// A writer GUID as text.
fn hex(guid: &[u8; 16]) -> String {
    guid.iter().map(|b| format!("{b:02x}")).collect()
}

const COUNTED: &str = "counted in ros2_rejected; logged once";

impl Ros2Notes {
    /// The publisher with writer GUID `guid` holds the link (`replaced`:
    /// after another fell silent).
    pub fn opened(&mut self, guid: &[u8; 16], replaced: bool) {
        self.foreign = false;
        self.stale = false;
        if replaced {
            tracing::warn!(
                "ros2: states from publisher {} adopted: the one before was silent for twice safety.max_sample_age",
                hex(guid)
            );
        } else {
            tracing::info!("ros2: states from publisher {} adopted", hex(guid));
        }
    }

    /// A state refused (None: it could not be decoded as its type).
    pub fn refused(&mut self, why: Option<&Rejected>) {
        match why {
            None if !self.undecodable => {
                self.undecodable = true;
                tracing::warn!(
                    "ros2: a state refused: it does not decode as ros2.state_type ({COUNTED})"
                );
            }
            Some(w) if self.refused & w.bit() == 0 => {
                self.refused |= w.bit();
                tracing::warn!("ros2: a state refused: {w} ({COUNTED})");
            }
            _ => {}
        }
    }

    /// A state of another publisher than the one that holds the link.
    pub fn foreign(&mut self, guid: &[u8; 16]) {
        if !self.foreign {
            self.foreign = true;
            tracing::warn!(
                "ros2: states from publisher {} refused: another publisher holds the state topic until it is silent for twice safety.max_sample_age ({COUNTED} per publisher)",
                hex(guid)
            );
        }
    }

    /// A state whose stamp is not above the newest, or (`ahead`) runs too
    /// far ahead of the publisher's clock.
    pub fn stale(&mut self, ahead: bool) {
        if !self.stale {
            self.stale = true;
            if ahead {
                tracing::warn!(
                    "ros2: a state refused: its header.stamp runs more than safety.max_sample_age ahead of the publisher's clock as its states have shown it ({COUNTED} per publisher)"
                );
            } else {
                tracing::warn!(
                    "ros2: a state refused: its header.stamp is not above the newest (a duplicate, reordered or replayed state, or stamps that do not grow; {COUNTED} per publisher)"
                );
            }
        }
    }

    /// The publisher taken again after its stamps were refused for twice
    /// the sample age.
    pub fn reanchored(&mut self) {
        tracing::warn!(
            "ros2: the publisher taken again from its newest state: its header.stamp was refused for twice safety.max_sample_age (its clock stepped, or a bad stamp was taken)"
        );
    }

    /// A goal refused before it reached the controls: one line per kind
    /// of refusal, and for a frame with no transform, per frame.
    pub fn goal_refused(&mut self, why: Option<&Rejected>) {
        if let Some(w @ Rejected::NoTransform { from, .. }) = why {
            if self.unlinked.len() < UNLINKED_FRAMES_LOGGED && !self.unlinked.contains(from) {
                self.unlinked.push(from.clone());
                let more = if self.unlinked.len() == UNLINKED_FRAMES_LOGGED {
                    "; no further frame is logged"
                } else {
                    ""
                };
                tracing::warn!("ros2: a goal refused: {w} ({COUNTED} per frame{more})");
            }
            return;
        }
        let bit = why.map_or(1 << 31, Rejected::bit);
        if self.goals & bit == 0 {
            self.goals |= bit;
            match why {
                Some(w) => tracing::warn!("ros2: a goal refused: {w} ({COUNTED})"),
                None => tracing::warn!(
                    "ros2: a goal refused: it does not decode as geometry_msgs/PoseStamped ({COUNTED})"
                ),
            }
        }
    }

    /// A transform of `/tf` or `/tf_static` not kept (None: a message that
    /// does not decode as tf2_msgs/TFMessage).
    pub fn transform_refused(&mut self, why: Option<&TfRefused>) {
        let bit = why.map_or(1 << 31, TfRefused::bit);
        if self.transforms & bit == 0 {
            self.transforms |= bit;
            match why {
                Some(w) => tracing::warn!(
                    "ros2: a transform on /tf or /tf_static refused: {w} (logged once)"
                ),
                None => tracing::warn!(
                    "ros2: a message on /tf or /tf_static refused: it does not decode as tf2_msgs/TFMessage (logged once)"
                ),
            }
        }
    }
}
