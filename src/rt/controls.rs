//! The daemon's side of the control socket and of reloads: each command or
//! reloaded key is handed to the thread it concerns, through a channel (the
//! optimizer, the reporter) or a triple buffer (the fast and plant threads,
//! which read it without waiting), and takes effect there at the next
//! interval boundary. Nothing here runs on a timed thread.
//!
//! A new reference goes to the optimizer only: it solves for it from the
//! next request on, and the fast loop sees it with the first plan solved for
//! it (the plan carries it, for the terminal law too).

use super::component::{Component, Ended, Ends};
use super::handoff::{Live, OptimizerCommand, ReferenceChange, ReporterCommand};
use crate::config::{Config, FaultSpec, LoadedFile, RealtimeSpec, Role};
use crate::control::tryout::TryReference;
use crate::link::key::KeySlot;
use crate::service::{Command, ControlSocket, Reply, command};
use crossbeam_channel::{Receiver, Sender, TrySendError};
use parking_lot::Mutex;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

mod envelope;
mod reloading;
mod trial;
mod waiting;
pub use waiting::while_waiting;

/// Changes queued for the optimizer before it refuses more.
const QUEUE: usize = 64;
/// How long `stats` waits for the reporter (it drains every 5 ms).
const STATS_WAIT: Duration = Duration::from_secs(2);

/// Sets the log filter (`report.log_level`); the binary owns the subscriber.
pub type LogFilter = Arc<dyn Fn(&str) -> Result<(), String> + Send + Sync>;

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
    /// The file it came from (None: nothing to reload).
    file: Option<LoadedFile>,
    paused: bool,
    /// The points of the last reference `setpoint` or `waypoints` set, in
    /// force until a reload changes `[reference]`: a new envelope must
    /// hold them too.
    commanded: Vec<[f64; 2]>,
}

/// Carries out commands and reloads.
pub struct Controls {
    optimizer: Sender<OptimizerCommand>,
    reporter: Sender<ReporterCommand>,
    fast: Mutex<triple_buffer::Input<Live>>,
    plant: Mutex<triple_buffer::Input<FaultSpec>>,
    running: Mutex<Running>,
    stop: Arc<AtomicBool>,
    log_filter: Option<LogFilter>,
    log_budget: Mutex<LogBudget>,
    /// The threads run (false while the daemon waits for its robot).
    running_threads: AtomicBool,
    /// Where a new reference is tried in full before it goes to the
    /// optimizer (None: the controller cannot be copied).
    tryout: Mutex<Option<Box<dyn TryReference>>>,
    /// The UDP link's key file, read again on reload.
    link_key: std::sync::OnceLock<Arc<KeySlot>>,
}

/// Command lines logged per second at most: a client sending commands at
/// full speed would otherwise flood the lossy log and push out the
/// summaries; the next line logged counts the ones left out (`suppressed`).
const LOG_PER_SECOND: u32 = 20;

/// The command lines left to log this second, and those left out.
#[derive(Default)]
struct LogBudget {
    second: Option<std::time::Instant>,
    logged: u32,
    suppressed: u64,
}

impl LogBudget {
    /// Some(lines left out before this one) when this one may be logged.
    fn take(&mut self) -> Option<u64> {
        let now = std::time::Instant::now();
        if self
            .second
            .is_none_or(|s| now.duration_since(s) >= Duration::from_secs(1))
        {
            self.second = Some(now);
            self.logged = 0;
        }
        if self.logged < LOG_PER_SECOND {
            self.logged += 1;
            Some(std::mem::take(&mut self.suppressed))
        } else {
            self.suppressed += 1;
            None
        }
    }
}

impl Controls {
    /// Controls for a daemon running `cfg` (loaded from `file`, when there
    /// is one to reload), and the inlets its threads read.
    pub fn new(
        cfg: &Config,
        file: Option<LoadedFile>,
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
        let controls = Self {
            optimizer,
            reporter,
            fast: Mutex::new(fast),
            plant: Mutex::new(plant),
            running: Mutex::new(Running {
                cfg: cfg.clone(),
                file,
                paused: false,
                commanded: Vec::new(),
            }),
            stop,
            log_filter,
            log_budget: Mutex::default(),
            running_threads: AtomicBool::new(false),
            tryout: Mutex::new(None),
            link_key: std::sync::OnceLock::new(),
        };
        let inlets = Inlets {
            optimizer: optimizer_rx,
            reporter: reporter_rx,
            fast: fast_rx,
            plant: plant_rx,
        };
        (controls, inlets)
    }

    /// The link's key file, for a reload to read again.
    pub fn set_link_key(&self, key: Arc<KeySlot>) {
        let _ = self.link_key.set(key);
    }

    /// One line from the control socket → one reply line.
    pub fn handle_line(&self, line: &str) -> String {
        let reply = match command::parse(line) {
            Ok(cmd) => self.handle(&cmd),
            Err(e) => {
                tracing::warn!(reason = %e, "ctl: refused a line that is no command: {e}");
                Reply::error(e)
            }
        };
        reply.to_line()
    }

    /// Carries out `cmd`; a refused command changes nothing. Each command
    /// but `stats` is logged with its outcome, so that the log tells what
    /// the daemon was asked and what it did: an accepted one at info with
    /// its arguments, a refused one at warn with the reason (`reload` logs
    /// its own outcome, as for SIGHUP).
    pub fn handle(&self, cmd: &Command) -> Reply {
        let reply = self.carry_out(cmd);
        if !matches!(cmd, Command::Stats | Command::Reload)
            && let Some(suppressed) = self.log_budget.lock().take()
        {
            let what = cmd.describe();
            match &reply.error {
                None => tracing::info!(command = what.as_str(), suppressed, "ctl {what}: accepted"),
                Some(e) => tracing::warn!(
                    command = what.as_str(),
                    reason = e.as_str(),
                    suppressed,
                    "ctl {what}: refused: {e}"
                ),
            }
        }
        reply
    }

    fn carry_out(&self, cmd: &Command) -> Reply {
        match cmd {
            Command::Setpoint { .. } | Command::Waypoints { .. } => {
                // Held while sending: the optimizer's queue is written under it.
                let mut running = self.running.lock();
                let cfg = &running.cfg;
                match command::reference(cmd, &cfg.safety, &cfg.setpoint_names()) {
                    Ok(Some(r)) => {
                        if let Err(e) = self.tried(&r, &cfg.safety, cmd) {
                            return Reply::error(format!("{e}; the reference in force stays"));
                        }
                        let points = r.waypoints().iter().map(|p| [p.x, p.y]).collect();
                        let (trial, verdict) = self.trial(&cfg.safety);
                        let sent = self.to_optimizer(OptimizerCommand::Reference(
                            ReferenceChange::Set(Box::new(r), trial),
                        ));
                        let reply = Self::await_trial(cfg, sent, verdict);
                        if reply.ok {
                            running.commanded = points;
                        }
                        reply
                    }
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

    /// The threads are about to start: `stats` asks the reporter from now on.
    pub fn started(&self) {
        self.running_threads.store(true, Ordering::Release);
    }

    fn stats(&self) -> Reply {
        if !self.running_threads.load(Ordering::Acquire) {
            return Reply::error("no stats yet: waiting for the robot's first state");
        }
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
                stats: Some(
                    serde_json::to_value(super::Stats::of(&summary)).expect("a summary serializes"),
                ),
                ..Reply::done()
            },
            Err(_) => Reply::error("the reporter did not answer"),
        }
    }
}

/// The control socket's thread: serves `socket` with `controls` until the halt.
pub fn component<const NX: usize, const NU: usize>(
    controls: Arc<Controls>,
    socket: ControlSocket,
    rt: &RealtimeSpec,
) -> Component<NX, NU> {
    Component {
        thread: "rhcd-control",
        seat: rt.seat("control socket", Role::Background),
        vital: false,
        ends: Ends::OnHalt { join: 3 },
        body: Box::new(move |stop| {
            socket.serve(&|line| controls.handle_line(line), stop);
            Ended::Nothing
        }),
    }
}
