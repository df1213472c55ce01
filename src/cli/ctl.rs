//! `rhcd ctl`: one command to a running daemon's control socket.

use super::print;
use crate::service::Command;
use crate::service::client::{self, Unanswered};
use std::path::Path;

/// EX_UNAVAILABLE from sysexits.h: no daemon answered.
pub(super) const EXIT_UNAVAILABLE: u8 = 69;

/// `rhcd ctl`'s outcome, for its exit code.
#[derive(Debug, thiserror::Error)]
pub(super) enum CtlError {
    /// The daemon refused the command (its reply is printed).
    #[error("{0}")]
    Refused(String),
    /// No daemon answered.
    #[error(transparent)]
    Unanswered(#[from] Unanswered),
}

/// Sends `cmd` and prints the reply line.
pub(super) fn ctl(socket: &Path, cmd: &Command) -> anyhow::Result<()> {
    let (line, reply) = client::send(socket, cmd).map_err(CtlError::from)?;
    print(&line)?;
    if reply.ok {
        Ok(())
    } else {
        Err(CtlError::Refused(reply.error.unwrap_or_default()).into())
    }
}
