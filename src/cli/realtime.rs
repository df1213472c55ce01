//! `rhcd run` and `rhcd plant`: the two wall-clock loops, the daemon and the
//! robot on the other end of its link, and the signals that stop them.

use super::source::Source;
use crate::assemble::Models;
use crate::config::{Config, limits};
use crate::control::Strategy;
use crate::robot::{self, RobotOptions};
use crate::rt;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// The flag the stopping signals set: the first SIGINT, SIGTERM, SIGQUIT,
/// SIGUSR2, SIGALRM (or SIGHUP, unless it reloads) stops cleanly, a second
/// one exits at once (exit status 130, the control socket's file removed);
/// none kills the process mid-row.
fn stop_on_signals(hup_stops: bool) -> anyhow::Result<Arc<AtomicBool>> {
    use signal_hook::consts::{SIGALRM, SIGHUP, SIGINT, SIGQUIT, SIGTERM, SIGUSR2};
    let stop = Arc::new(AtomicBool::new(false));
    let hup = hup_stops.then_some(SIGHUP);
    for sig in [SIGINT, SIGTERM, SIGQUIT, SIGUSR2, SIGALRM]
        .into_iter()
        .chain(hup)
    {
        // Registered first, so it sees the flag already set by an earlier
        // signal: then it removes the control socket's file (no destructor
        // runs on this path) and exits.
        let again = Arc::clone(&stop);
        let exit_now = move || {
            if again.load(Ordering::SeqCst) {
                crate::service::last_resort::remove_bound_socket();
                signal_hook::low_level::exit(130);
            }
        };
        // SAFETY: the handler does only async-signal-safe things: an atomic
        // load, lstat, unlink and _exit.
        unsafe { signal_hook::low_level::register(sig, exit_now) }?;
        signal_hook::flag::register(sig, Arc::clone(&stop))?;
    }
    Ok(stop)
}

/// Runs the robot side until a signal or the duration.
pub(super) fn robot(
    models: &impl Models,
    cfg: &Config,
    source: &Source,
    daemon: Option<SocketAddr>,
    duration: Option<f64>,
    record: Option<PathBuf>,
) -> anyhow::Result<()> {
    let duration = limits::run_duration(duration)?;
    let stop = stop_on_signals(true)?;
    tracing::info!("config: {source}");
    let opts = RobotOptions {
        daemon: daemon.unwrap_or(cfg.link.listen),
        duration,
        record,
    };
    tracing::info!(daemon = %opts.daemon, "robot side starting");
    robot::run_with(models, cfg, &opts, &stop)?.emit();
    Ok(())
}

/// Runs the daemon until a signal, a `stop` command or the duration.
pub(super) fn daemon(
    models: &impl Models,
    cfg: &Config,
    mut opts: rt::RunOptions,
    source: &Source,
) -> anyhow::Result<()> {
    use signal_hook::consts::{SIGHUP, SIGUSR1};
    // Said unless rt::run refuses before it starts: a refusal's stderr is
    // its one error line. The parts are built once beforehand, so that a
    // design they refuse (a κ out of range, of any model) is refused here.
    if cfg.control.strategy != Strategy::Ideal && limits::run_duration(opts.duration).is_ok() {
        models.with_parts(cfg, Check)?;
        opts.reference_tried = true;
        match source {
            Source::File(_) => tracing::info!("config: {source}"),
            Source::Shipped(_) => tracing::info!("config: {source} (no file: a reload is refused)"),
        }
    }
    let stop = stop_on_signals(false)?;
    // SIGUSR1: log a summary now; SIGHUP: reload the config file.
    signal_hook::flag::register(SIGUSR1, Arc::clone(&opts.summary_now))?;
    signal_hook::flag::register(SIGHUP, Arc::clone(&opts.reload_now))?;
    // The binary owns its process: this thread (the supervisor), the log
    // writer and every thread made from them run off the fast core, which is
    // for the threads seated there. (A program that calls `rt::run` itself
    // places its own threads.)
    if cfg.realtime.pin
        && let Err(e) = crate::os::keep_threads_off(cfg.realtime.fast_core)
    {
        tracing::warn!("threads left on the fast core: {e}");
    }
    let summary = rt::run_with(models, cfg, &opts, stop)?;
    // Control that never followed a plan is not a run that worked, though
    // no thread failed: a supervisor restarting on failure is told.
    if rt::verdict::every_solve_failed(&summary) {
        anyhow::bail!(
            "every solve failed: {} failures, no plan for any of the {} intervals due",
            summary.solver_failures,
            summary.intervals_due
        );
    }
    Ok(())
}

/// Builds the parts and drops them: whether `with_parts` refuses the config.
struct Check;

impl crate::assemble::Driver for Check {
    type Output = ();
    fn drive_builtin(self, cfg: &Config) -> Result<(), crate::assemble::AssembleError> {
        crate::assemble::builtin_parts(cfg, self)
    }
    fn drive<const NX: usize, const NU: usize>(
        self,
        _: &Config,
        _: crate::assemble::Parts<NX, NU>,
    ) -> Self::Output {
    }
}
