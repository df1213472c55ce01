//! The control socket while the daemon waits for its robot.

use super::Controls;
use crate::service::ControlSocket;
use std::sync::atomic::{AtomicBool, Ordering};

/// Runs `wait` (the wait for the robot) with `socket` served meanwhile, on
/// a thread of its own that ends with the wait.
pub fn while_waiting<T>(
    controls: &Controls,
    socket: Option<&ControlSocket>,
    wait: impl FnOnce() -> T,
) -> T {
    let Some(socket) = socket else { return wait() };
    let done = AtomicBool::new(false);
    std::thread::scope(|scope| {
        let serving = std::thread::Builder::new()
            .name("rhcd-control".into())
            .spawn_scoped(scope, || {
                socket.serve_until(&|line| controls.handle_line(line), &done)
            });
        if let Err(e) = serving {
            tracing::warn!(error = %e, "control socket: not served while waiting for the robot");
        }
        let out = wait();
        done.store(true, Ordering::Relaxed);
        out
    })
}
