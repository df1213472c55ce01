//! `rhcd ctl`: sends one command to a daemon's control socket and waits for
//! its reply.

use super::command::{Command, Reply};
use std::io::{BufRead, BufReader, Write};
use std::os::unix::net::UnixStream;
use std::path::Path;
use std::time::Duration;

/// How long to wait for the reply (a reload reads and validates a file;
/// `stats` waits for the reporter's next drain).
const REPLY_TIMEOUT: Duration = Duration::from_secs(10);

/// No daemon answered.
#[derive(Debug, thiserror::Error)]
#[error("no daemon answers on {path}: {why}")]
pub struct Unanswered {
    /// The socket path.
    pub path: String,
    /// What happened.
    pub why: String,
}

/// Sends `cmd` to the daemon at `socket`; its reply as received (the line)
/// and parsed.
pub fn send(socket: &Path, cmd: &Command) -> Result<(String, Reply), Unanswered> {
    let fail = |why: String| Unanswered {
        path: socket.display().to_string(),
        why,
    };
    let mut stream = UnixStream::connect(socket).map_err(|e| fail(e.to_string()))?;
    stream
        .set_read_timeout(Some(REPLY_TIMEOUT))
        .map_err(|e| fail(e.to_string()))?;
    let line = serde_json::to_string(cmd).expect("a command serializes") + "\n";
    stream
        .write_all(line.as_bytes())
        .map_err(|e| fail(e.to_string()))?;
    let mut reply = String::new();
    BufReader::new(&stream)
        .read_line(&mut reply)
        .map_err(|e| fail(e.to_string()))?;
    if reply.is_empty() {
        return Err(fail("it closed the connection without a reply".into()));
    }
    let parsed =
        serde_json::from_str(&reply).map_err(|e| fail(format!("unreadable reply: {e}")))?;
    Ok((reply, parsed))
}
