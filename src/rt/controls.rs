//! The daemon's side of the control socket and of reloads: each command or
//! reloaded key is handed to the thread it concerns, through a channel (the
//! optimizer, the reporter) or a triple buffer (the fast and plant threads,
//! which read it without waiting), and takes effect there at the next
//! interval boundary. Nothing here runs on a timed thread.
//!
//! A new reference goes to the optimizer only: it solves for it from the
//! next request on, and the fast loop sees it with the first plan solved for
//! it (the plan carries it, for the terminal law too).

use super::notify;
use super::stats::Summary;
use crate::config::raw::{Overrides, RawConfig};
use crate::config::{Config, FaultSpec};
use crate::control::{Reference, SafetyConfig};
use crate::service::{Command, Reply, command, reload};
use crossbeam_channel::{Receiver, Sender, TrySendError};
use parking_lot::Mutex;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// Changes queued for the optimizer before it refuses more.
const QUEUE: usize = 64;
/// How long `stats` waits for the reporter (it drains every 5 ms).
const STATS_WAIT: Duration = Duration::from_secs(2);

/// Sets the log filter (`report.log_level`); the binary owns the subscriber.
pub type LogFilter = Arc<dyn Fn(&str) -> Result<(), String> + Send + Sync>;

/// A change of the reference, applied by the optimizer thread to the plans
/// it solves from its next request on.
#[derive(Clone, Debug, PartialEq)]
pub enum ReferenceChange {
    /// This schedule, its first waypoint from the plan's start (boxed: it
    /// is the one large change).
    Set(Box<Reference>),
    /// Hold the position predicted for the plan's start.
    Pause,
    /// Back to the schedule held before the pause (or set during it).
    Resume,
}

/// Control → optimizer thread.
#[derive(Clone, Debug, PartialEq)]
pub enum OptimizerCommand {
    /// The reference.
    Reference(ReferenceChange),
    /// The injected solver faults.
    Faults(FaultSpec),
}

/// Control → reporter.
#[derive(Debug)]
pub enum ReporterCommand {
    /// Send the current summary back.
    Summary(Sender<Summary>),
    /// Seconds between periodic summaries from now on.
    Interval(f64),
}

/// What the fast thread reads at each interval boundary.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Live {
    /// The safe state's limits.
    pub safety: SafetyConfig,
    /// The faults (the fast thread's own: the injected stall).
    pub faults: FaultSpec,
}

/// The receiving ends, one per thread.
pub struct Inlets {
    /// For the optimizer thread.
    pub optimizer: Receiver<OptimizerCommand>,
    /// For the reporter.
    pub reporter: Receiver<ReporterCommand>,
    /// For the fast thread.
    pub fast: triple_buffer::Output<Live>,
    /// For the plant thread (its sensor dropout).
    pub plant: triple_buffer::Output<FaultSpec>,
}

/// The running configuration, as the last successful load left it.
struct Running {
    cfg: Config,
    raw: Option<RawConfig>,
    paused: bool,
}

/// Carries out commands and reloads.
pub struct Controls {
    optimizer: Sender<OptimizerCommand>,
    reporter: Sender<ReporterCommand>,
    fast: Mutex<triple_buffer::Input<Live>>,
    plant: Mutex<triple_buffer::Input<FaultSpec>>,
    running: Mutex<Running>,
    path: Option<PathBuf>,
    stop: Arc<AtomicBool>,
    log_filter: Option<LogFilter>,
}

impl Controls {
    /// Controls for a daemon running `cfg` (read from `path`, with `raw` as
    /// written, when there is a file to reload), and the inlets its threads read.
    pub fn new(
        cfg: &Config,
        file: Option<(PathBuf, RawConfig)>,
        stop: Arc<AtomicBool>,
        log_filter: Option<LogFilter>,
    ) -> (Self, Inlets) {
        let (optimizer, optimizer_rx) = crossbeam_channel::bounded(QUEUE);
        let (reporter, reporter_rx) = crossbeam_channel::bounded(QUEUE);
        let live = Live {
            safety: cfg.safety,
            faults: cfg.faults,
        };
        let (fast, fast_rx) = triple_buffer::triple_buffer(&live);
        let (plant, plant_rx) = triple_buffer::triple_buffer(&cfg.faults);
        let (path, raw) = file.unzip();
        let controls = Self {
            optimizer,
            reporter,
            fast: Mutex::new(fast),
            plant: Mutex::new(plant),
            running: Mutex::new(Running {
                cfg: cfg.clone(),
                raw,
                paused: false,
            }),
            path,
            stop,
            log_filter,
        };
        let inlets = Inlets {
            optimizer: optimizer_rx,
            reporter: reporter_rx,
            fast: fast_rx,
            plant: plant_rx,
        };
        (controls, inlets)
    }

    /// One line from the control socket → one reply line.
    pub fn handle_line(&self, line: &str) -> String {
        let reply = match command::parse(line) {
            Ok(cmd) => self.handle(&cmd),
            Err(e) => Reply::error(e),
        };
        reply.to_line()
    }

    /// Carries out `cmd`; a refused command changes nothing.
    pub fn handle(&self, cmd: &Command) -> Reply {
        match cmd {
            Command::Setpoint { .. } | Command::Waypoints { .. } => {
                // Held while sending: the optimizer's queue is written under it.
                let running = self.running.lock();
                match command::reference(cmd, running.cfg.safety.max_state) {
                    Ok(Some(r)) => self.to_optimizer(OptimizerCommand::Reference(
                        ReferenceChange::Set(Box::new(r)),
                    )),
                    Ok(None) => unreachable!("a reference command"),
                    Err(e) => Reply::error(e),
                }
            }
            Command::Pause | Command::Resume => {
                let pause = *cmd == Command::Pause;
                let mut running = self.running.lock();
                if running.paused == pause {
                    return Reply::error(if pause {
                        "already paused"
                    } else {
                        "not paused"
                    });
                }
                let change = if pause {
                    ReferenceChange::Pause
                } else {
                    ReferenceChange::Resume
                };
                let reply = self.to_optimizer(OptimizerCommand::Reference(change));
                if reply.ok {
                    running.paused = pause;
                }
                reply
            }
            Command::Stats => self.stats(),
            Command::Reload => self.reload(),
            Command::Stop => {
                tracing::info!("stop asked on the control socket");
                self.stop.store(true, Ordering::Relaxed);
                Reply::done()
            }
        }
    }

    fn to_optimizer(&self, c: OptimizerCommand) -> Reply {
        match self.optimizer.try_send(c) {
            Ok(()) => Reply::done(),
            Err(TrySendError::Full(_)) => Reply::error(format!(
                "busy: {QUEUE} changes already wait for the optimizer's next interval"
            )),
            Err(TrySendError::Disconnected(_)) => Reply::error("the optimizer has stopped"),
        }
    }

    fn stats(&self) -> Reply {
        let (tx, rx) = crossbeam_channel::bounded(1);
        if self
            .reporter
            .try_send(ReporterCommand::Summary(tx))
            .is_err()
        {
            return Reply::error("the reporter is busy or stopped");
        }
        match rx.recv_timeout(STATS_WAIT) {
            Ok(summary) => Reply {
                stats: Some(serde_json::to_value(summary).expect("a summary serializes")),
                ..Reply::done()
            },
            Err(_) => Reply::error("the reporter did not answer"),
        }
    }

    /// Re-reads the config file: the reloadable keys it changed take effect
    /// at the next boundary; any other change refuses the whole file, and a
    /// file that does not load keeps the running config.
    pub fn reload(&self) -> Reply {
        notify::reloading();
        let reply = self.try_reload();
        match &reply.error {
            None => tracing::info!(
                changed = reply.changed.as_deref().unwrap_or_default().join(" "),
                "config reloaded"
            ),
            Some(e) => tracing::error!("{e}"),
        }
        notify::reloaded();
        reply
    }

    fn try_reload(&self) -> Reply {
        let mut running = self.running.lock();
        let (Some(path), Some(old_raw)) = (&self.path, &running.raw) else {
            return Reply::error("reload refused: no config file to read");
        };
        let (cfg, raw) = match Config::load_with_raw(path, &Overrides::default()) {
            Ok(loaded) => loaded,
            Err(e) => {
                return Reply::error(format!("reload failed: {e}; the running config is kept"));
            }
        };
        let changed = match reload::check((&running.cfg, old_raw), (&cfg, &raw)) {
            Ok(changed) => changed,
            Err(refused) => return Reply::error(refused),
        };
        let old = &running.cfg;
        let to_optimizer =
            usize::from(cfg.reference != old.reference) + usize::from(cfg.faults != old.faults);
        if self.optimizer.len() + to_optimizer > QUEUE {
            return Reply::error(format!(
                "reload refused: busy: {QUEUE} changes already wait for the optimizer"
            ));
        }
        if cfg.log_level != old.log_level
            && let Some(set) = &self.log_filter
            && let Err(e) = set(&cfg.log_level)
        {
            return Reply::error(format!("reload failed: report.log_level: {e}"));
        }
        // Room checked above, and every sender holds `running`.
        if cfg.reference != old.reference {
            let change = ReferenceChange::Set(Box::new(cfg.reference));
            let _ = self.optimizer.try_send(OptimizerCommand::Reference(change));
        }
        if cfg.faults != old.faults {
            let _ = self
                .optimizer
                .try_send(OptimizerCommand::Faults(cfg.faults));
            self.plant.lock().write(cfg.faults);
        }
        if cfg.summary_interval != old.summary_interval {
            let _ = self
                .reporter
                .try_send(ReporterCommand::Interval(cfg.summary_interval));
        }
        if cfg.safety != old.safety || cfg.faults != old.faults {
            self.fast.lock().write(Live {
                safety: cfg.safety,
                faults: cfg.faults,
            });
        }
        running.cfg = cfg;
        running.raw = Some(raw);
        Reply {
            changed: Some(changed),
            ..Reply::done()
        }
    }
}
