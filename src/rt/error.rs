//! Why the daemon could not run, or stopped with an error.

use crate::assemble::AssembleError;
use crate::config::ConfigError;
use crate::control::TripCause;
use std::path::PathBuf;

/// Why the daemon could not run.
#[derive(Debug, thiserror::Error)]
pub enum RtError {
    /// The config (or an option) cannot run in real time: `ideal`, or a
    /// duration that is not a positive number of seconds.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The record file could not be created or written.
    #[error("cannot write the record {path}")]
    Record {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
    /// The parts could not be built.
    #[error(transparent)]
    Build(#[from] AssembleError),
    /// The link's address could not be bound.
    #[error("cannot listen on link.listen = {addr}: {source}")]
    Link {
        /// `link.listen`.
        addr: std::net::SocketAddr,
        /// What the OS said.
        source: std::io::Error,
    },
    /// The link's key could not be read.
    #[error(transparent)]
    Key(#[from] crate::link::mac::KeyError),
    /// The ROS 2 node could not be made.
    #[error(transparent)]
    Ros2(#[from] crate::ros2::node::NodeError),
    /// The control socket could not be opened.
    #[error(transparent)]
    Control(#[from] crate::service::SocketError),
    /// A thread could not be started.
    #[error("cannot start a thread: {0}")]
    Spawn(std::io::Error),
    /// A thread panicked (the final summary was written).
    #[error("the {0} thread panicked; stopped after writing the final summary")]
    Panicked(&'static str),
    /// The external robot's first state is one the config's reference
    /// cannot be followed from (its first leg's tryout failed): nothing
    /// was sent to it.
    #[error(
        "the robot's first state {state} is refused, no input was sent: from it {target}, {why}"
    )]
    FirstState {
        /// The state, as the robot sent it.
        state: String,
        /// Where the leg goes: the first waypoint, or the origin.
        target: String,
        /// Why the leg failed.
        why: String,
    },
    /// A fatal safety trip stopped the run (the final summary was written).
    #[error("safety trip: {}: {}", .0, .0.explanation())]
    Tripped(TripCause),
}

impl RtError {
    /// The configuration error, when that is what it is.
    pub fn config(&self) -> Option<&ConfigError> {
        match self {
            RtError::Config(c) => Some(c),
            RtError::Build(b) => b.config(),
            _ => None,
        }
    }
}
