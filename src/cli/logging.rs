//! Where `rhcd`'s log events go: stderr, through a lossy background writer.

use super::log_limit::Limited;
use crate::rt::LogFilter;
use std::io::IsTerminal;
use std::sync::Arc;
use tracing_appender::non_blocking::WorkerGuard;

/// Log lines queued for stderr before new ones are dropped: minutes of
/// summaries; the default queue (128,000 lines) would take about 4 MB up
/// front.
const LOG_QUEUE_LINES: usize = 4096;

/// Appended to every level the config sets: the DDS stack under the ROS 2
/// link logs each discovery and endpoint at info (about a hundred lines at
/// start) and warns that no ROS distribution is installed (none is needed);
/// its warnings and errors are what an operator needs.
const QUIET_DEPENDENCIES: &str = "rustdds=warn,ros2_client=error";

/// How log events are written.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(super) enum LogFormat {
    /// Human-readable lines.
    Pretty,
    /// One JSON object per line.
    Json,
}

/// Installs the process's logger. Logs go to stderr through a lossy
/// background writer, so that a slow or stalled reader of stderr never
/// blocks the reporter (nor, through it, the fast loop's records or the
/// shutdown); colour only on a terminal. The guard flushes what is queued
/// when dropped (waiting at most about 1 s); the filter (`RUST_LOG`, else
/// `info`) can be replaced while running through the returned setter.
pub(super) fn init(format: LogFormat) -> (WorkerGuard, LogFilter) {
    let (writer, guard) = tracing_appender::non_blocking::NonBlockingBuilder::default()
        .lossy(true)
        .buffered_lines_limit(LOG_QUEUE_LINES)
        .finish(std::io::stderr());
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| format!("info,{QUIET_DEPENDENCIES}").into());
    // Another crate's lines at most 20 a second (a peer can make RustDDS
    // warn once a packet).
    let writer = Limited::new(writer, format == LogFormat::Json);
    let builder = tracing_subscriber::fmt()
        .with_writer(writer)
        .with_ansi(format == LogFormat::Pretty && std::io::stderr().is_terminal())
        .with_env_filter(filter);
    let set = match format {
        LogFormat::Pretty => {
            let builder = builder.with_filter_reloading();
            let set = setter(builder.reload_handle());
            builder.init();
            set
        }
        LogFormat::Json => {
            let builder = builder.json().flatten_event(true).with_filter_reloading();
            let set = setter(builder.reload_handle());
            builder.init();
            set
        }
    };
    (guard, set)
}

/// A [`LogFilter`] that replaces the filter behind `handle` (one generic
/// function for both formats' subscriber types).
fn setter<L, S>(handle: tracing_subscriber::reload::Handle<L, S>) -> LogFilter
where
    L: From<tracing_subscriber::EnvFilter> + Send + Sync + 'static,
    S: Send + Sync + 'static,
{
    Arc::new(move |level: &str| {
        let filter = tracing_subscriber::EnvFilter::builder()
            .parse(format!("{level},{QUIET_DEPENDENCIES}"))
            .map_err(|e| e.to_string())?;
        handle.reload(filter).map_err(|e| e.to_string())
    })
}
