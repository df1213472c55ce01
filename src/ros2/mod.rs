//! rhcd as a ROS 2 participant (`plant.kind = "ros2"`, `docs/ros2.md`):
//! the ROS 2 messages ([`msg`]), how a state is read from one ([`state`])
//! and a command written into one ([`command`]), a goal's pose in the
//! odometry's frame ([`goal`]) through the transforms heard ([`tf`],
//! [`frames`]), and the node that owns the DDS endpoints ([`node`]). The thread that runs it beside the fast
//! loop is the daemon's (`rt`); what counts as a session is the UDP link's
//! ([`crate::link::session`]), keyed by the publisher's writer GUID.

pub mod command;
pub mod frames;
pub mod goal;
pub mod msg;
pub mod node;
pub mod notes;
pub mod state;
pub mod tf;

#[cfg(test)]
mod tf_tests;
