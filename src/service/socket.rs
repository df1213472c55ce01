//! The control socket: a Unix stream socket, one JSON command per line, one
//! reply per line.
//!
//! The path is taken only if it is free or holds a stale socket (one nobody
//! listens on, left by a daemon that died); a path held by a live daemon, or
//! by anything that is not a socket, is refused. The socket is made with
//! mode 0660 (owner and group: put the operators in the service's group) and
//! removed when the daemon ends, if it is still ours.

use crate::config::limits::MAX_COMMAND_BYTES;
use std::io::{BufRead, BufReader, ErrorKind, Read, Write};
use std::os::unix::fs::{FileTypeExt, MetadataExt, PermissionsExt};
use std::os::unix::net::{UnixListener, UnixStream};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

/// Clients served at once; more are told so and closed.
const MAX_CLIENTS: usize = 8;
/// Clients beyond [`MAX_CLIENTS`] served for `stop` and `stats` only, so
/// that clients holding every slot cannot lock an operator out.
const URGENT_CLIENTS: usize = 2;
/// How often a waiting accept or read looks at the stop flag.
const POLL: Duration = Duration::from_millis(50);
/// A client that sends no complete line for this long is closed: half a
/// line held open would keep its slot for good.
pub const IDLE_LIMIT: Duration = Duration::from_secs(5);
/// A reply not taken by the client within this time closes it: a client
/// that never reads would otherwise block its thread, and the shutdown.
pub const WRITE_LIMIT: Duration = Duration::from_secs(1);

/// Why the control socket could not be opened.
#[derive(Debug, thiserror::Error)]
pub enum SocketError {
    /// Another daemon answers on the path.
    #[error(
        "service.control_socket = {0}: another rhcd listens there; stop it or choose another path"
    )]
    InUse(PathBuf),
    /// The path holds something that is not a socket.
    #[error("service.control_socket = {0}: the path exists and is not a socket; not touching it")]
    NotASocket(PathBuf),
    /// The OS refused.
    #[error("service.control_socket = {path}: {source}")]
    Io {
        /// The path.
        path: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
}

/// A bound control socket.
pub struct ControlSocket {
    listener: UnixListener,
    path: PathBuf,
    /// (device, inode) of the socket file we made, so that we remove only it.
    id: (u64, u64),
}

impl ControlSocket {
    /// Binds at `path`, taking over a stale socket, with mode 0660.
    pub fn bind(path: &Path) -> Result<Self, SocketError> {
        let io = |source| SocketError::Io {
            path: path.to_path_buf(),
            source,
        };
        match std::fs::symlink_metadata(path) {
            Ok(meta) if !meta.file_type().is_socket() => {
                return Err(SocketError::NotASocket(path.to_path_buf()));
            }
            Ok(_) => match UnixStream::connect(path) {
                Ok(_) => return Err(SocketError::InUse(path.to_path_buf())),
                // Nobody listens: a dead daemon's socket.
                Err(e) if e.kind() == ErrorKind::ConnectionRefused => {
                    std::fs::remove_file(path).map_err(io)?;
                }
                Err(e) => return Err(io(e)),
            },
            Err(e) if e.kind() == ErrorKind::NotFound => {}
            Err(e) => return Err(io(e)),
        }
        let listener = UnixListener::bind(path).map_err(io)?;
        std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o660)).map_err(io)?;
        listener.set_nonblocking(true).map_err(io)?;
        let meta = std::fs::symlink_metadata(path).map_err(io)?;
        super::last_resort::publish(path, (meta.dev(), meta.ino()));
        Ok(Self {
            listener,
            path: path.to_path_buf(),
            id: (meta.dev(), meta.ino()),
        })
    }

    /// Serves clients until `stop`: each line read is handed to `handle`,
    /// whose reply (one line) is written back.
    ///
    /// When `stop` is seen the socket file is removed at once, before the
    /// clients are joined: whatever ends the run after that, the path is free.
    pub fn serve(&self, handle: &(dyn Fn(&str) -> String + Sync), stop: &AtomicBool) {
        self.serve_until(handle, stop);
        if stop.load(Ordering::Relaxed) {
            self.remove();
        }
    }

    /// Serves clients until `stop`, leaving the socket bound (it is served
    /// again, e.g. after the wait for the robot).
    pub fn serve_until(&self, handle: &(dyn Fn(&str) -> String + Sync), stop: &AtomicBool) {
        let clients = AtomicUsize::new(0);
        let urgent = AtomicUsize::new(0);
        std::thread::scope(|scope| {
            while !stop.load(Ordering::Relaxed) {
                let stream = match self.listener.accept() {
                    Ok((s, _)) => s,
                    Err(e) if e.kind() == ErrorKind::WouldBlock => {
                        std::thread::sleep(POLL);
                        continue;
                    }
                    Err(e) => {
                        tracing::warn!(error = %e, "control socket: accept failed");
                        std::thread::sleep(POLL);
                        continue;
                    }
                };
                let _ = stream.set_write_timeout(Some(WRITE_LIMIT));
                let (count, only_urgent) = if clients.load(Ordering::Relaxed) < MAX_CLIENTS {
                    (&clients, false)
                } else if urgent.load(Ordering::Relaxed) < URGENT_CLIENTS {
                    (&urgent, true)
                } else {
                    let _ = (&stream).write_all(b"{\"ok\":false,\"error\":\"too many clients\"}\n");
                    continue;
                };
                count.fetch_add(1, Ordering::Relaxed);
                let spawned = std::thread::Builder::new()
                    .name("rhcd-ctl-client".into())
                    .spawn_scoped(scope, move || {
                        if only_urgent {
                            client(stream, &|line| urgent_only(line, handle), stop);
                        } else {
                            client(stream, handle, stop);
                        }
                        count.fetch_sub(1, Ordering::Relaxed);
                    });
                if let Err(e) = spawned {
                    tracing::warn!(error = %e, "control socket: cannot serve a client");
                    count.fetch_sub(1, Ordering::Relaxed);
                }
            }
        });
    }
}

impl ControlSocket {
    /// Removes the socket file if it is still ours (idempotent).
    fn remove(&self) {
        super::last_resort::withdraw();
        let ours =
            std::fs::symlink_metadata(&self.path).is_ok_and(|m| (m.dev(), m.ino()) == self.id);
        if ours {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

impl Drop for ControlSocket {
    fn drop(&mut self) {
        self.remove();
    }
}

/// A client served beyond [`MAX_CLIENTS`]: `stop` and `stats` only.
fn urgent_only(line: &str, handle: &(dyn Fn(&str) -> String + Sync)) -> String {
    use super::command::{Command, parse};
    match parse(line) {
        Ok(Command::Stop | Command::Stats) => handle(line),
        _ => "{\"ok\":false,\"error\":\"too many clients: only stop and stats are served now\"}\n"
            .into(),
    }
}

/// One client: lines in, replies out, until it hangs up, sends a line longer
/// than [`MAX_COMMAND_BYTES`] or bytes that are not UTF-8, or `stop`.
fn client(stream: UnixStream, handle: &(dyn Fn(&str) -> String + Sync), stop: &AtomicBool) {
    if stream.set_nonblocking(false).is_err() || stream.set_read_timeout(Some(POLL)).is_err() {
        return;
    }
    let mut out = &stream;
    let mut reader = BufReader::new(&stream);
    let mut line = Vec::new();
    let mut since = std::time::Instant::now();
    while !stop.load(Ordering::Relaxed) {
        if since.elapsed() > IDLE_LIMIT {
            let _ = out.write_all(b"{\"ok\":false,\"error\":\"idle: no complete line in time\"}\n");
            return;
        }
        let room = (MAX_COMMAND_BYTES + 1).saturating_sub(line.len()) as u64;
        match (&mut reader).take(room).read_until(b'\n', &mut line) {
            Ok(0) if line.is_empty() => return, // hung up
            Ok(_) if line.ends_with(b"\n") || line.len() > MAX_COMMAND_BYTES => {
                let reply = if line.len() > MAX_COMMAND_BYTES {
                    format!(
                        "{{\"ok\":false,\"error\":\"line longer than {MAX_COMMAND_BYTES} bytes\"}}\n"
                    )
                } else {
                    match std::str::from_utf8(&line) {
                        Ok(text) => handle(text),
                        Err(_) => "{\"ok\":false,\"error\":\"line is not UTF-8\"}\n".into(),
                    }
                };
                let fatal = !line.ends_with(b"\n") || std::str::from_utf8(&line).is_err();
                if out.write_all(reply.as_bytes()).is_err() || fatal {
                    return;
                }
                line.clear();
                since = std::time::Instant::now();
            }
            Ok(0) => return, // hung up mid-line
            Ok(_) => {}
            Err(e)
                if matches!(
                    e.kind(),
                    ErrorKind::WouldBlock | ErrorKind::TimedOut | ErrorKind::Interrupted
                ) => {}
            Err(_) => return,
        }
    }
}
