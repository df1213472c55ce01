//! The robot side of the link (`rhcd plant`): one of the built-in simulated
//! plants in wall-clock time, in its own process, talking to the daemon
//! over UDP exactly as an external robot would (`docs/protocol.md`).
//!
//! It runs where the config places the daemon's plant thread (`realtime`'s
//! core, priority and timer slack) and steps on the same absolute deadlines as the daemon's own plant thread
//! (integrate the period just passed with the input held, then send the
//! state), so that a run over the link differs from an in-process run by the
//! link alone; between deadlines it waits for inputs and times each on
//! arrival. Like a real robot it keeps its own watchdog: with no input for
//! the timeout the last input carried (capped by its own `link.timeout`: a
//! daemon cannot keep it pushing longer than its config allows), or on a
//! STOP, its actuators are zero; and it refuses an input outside the
//! model's bounds, and one that answers a state it measured longer ago than
//! that timeout (held on the way and released late). It draws its own session id at start and follows one
//! daemon run per session: the first whose input names it, echoed in every
//! state from then on. An input of any other run is refused, so inputs
//! recorded from an earlier daemon are never applied; a restarted daemon
//! refuses states that name the old run, and is followed with the new
//! session drawn after a second without inputs.

use crate::assemble::{self, Models, PlantDriver, PlantParts};
use crate::config::{Config, Role};
use crate::link::protocol::{InputDatagram, MAX_DATAGRAM, StateDatagram, Wire, new_session_id};
use crate::link::session::{Admit, Peer, SessionLock};
use crate::link::setup::{absurd, input_bounds, inside, wire};
use crate::os::clock::now_ns;
use crate::os::wait_readable;
use crate::rt::Durations;
use nalgebra::SVector;

mod notes;
mod record;
mod summary;
use notes::{Notes, Refusal};
use record::Record;
use std::net::{Ipv4Addr, Ipv6Addr, SocketAddr, UdpSocket};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
pub use summary::RobotSummary;

/// Options of one robot run.
#[derive(Clone, Debug)]
pub struct RobotOptions {
    /// The daemon's `link.listen`.
    pub daemon: SocketAddr,
    /// Stop after this many seconds (None: only on `stop`).
    pub duration: Option<f64>,
    /// Write one CSV row per tick here: t, the state sent, the input applied,
    /// the age of the newest input (s; NaN before the first), its STOP flag.
    pub record: Option<PathBuf>,
}

/// Why the robot side could not run.
#[derive(Debug, thiserror::Error)]
pub enum RobotError {
    /// The socket could not be opened.
    #[error("cannot open a socket to the daemon {addr}: {source}")]
    Socket {
        /// The daemon's address.
        addr: SocketAddr,
        /// What the OS said.
        source: std::io::Error,
    },
    /// The link's key cannot be read.
    #[error(transparent)]
    Key(#[from] crate::link::mac::KeyError),
    /// The config's model cannot be built.
    #[error(transparent)]
    Assemble(#[from] crate::assemble::AssembleError),
    /// The record could not be written.
    #[error("cannot write the record {path}: {source}")]
    Record {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
}

/// Runs `cfg`'s plant (`[plant.robot]` for an external one) against the
/// daemon until `stop` or the duration.
pub fn run(
    cfg: &Config,
    opts: &RobotOptions,
    stop: &AtomicBool,
) -> Result<RobotSummary, RobotError> {
    run_with(&assemble::Builtin, cfg, opts, stop)
}

/// [`run`] for a model of `models`.
pub fn run_with(
    models: &impl Models,
    cfg: &Config,
    opts: &RobotOptions,
    stop: &AtomicBool,
) -> Result<RobotSummary, RobotError> {
    models.with_plant(cfg, Robot { opts, stop })?
}

struct Robot<'a> {
    opts: &'a RobotOptions,
    stop: &'a AtomicBool,
}

impl PlantDriver for Robot<'_> {
    type Output = Result<RobotSummary, RobotError>;
    fn drive_builtin(self, cfg: &Config) -> Result<Self::Output, assemble::AssembleError> {
        crate::assemble::builtin_plant(cfg, self)
    }
    fn drive<const NX: usize, const NU: usize>(
        self,
        cfg: &Config,
        parts: PlantParts<NX, NU>,
    ) -> Self::Output {
        let addr = self.opts.daemon;
        let socket_err = |source| RobotError::Socket { addr, source };
        let any: SocketAddr = if addr.is_ipv4() {
            (Ipv4Addr::UNSPECIFIED, 0).into()
        } else {
            (Ipv6Addr::UNSPECIFIED, 0).into()
        };
        let wire = wire(cfg, NX, NU)?;
        let socket = UdpSocket::bind(any).map_err(socket_err)?;
        // Connected: only the daemon's datagrams are received.
        socket.connect(addr).map_err(socket_err)?;
        socket.set_nonblocking(true).map_err(socket_err)?;
        // Placed like the daemon's own plant thread: a simulated robot must
        // keep its period however busy the machine is.
        let refused = cfg.realtime.seat("robot", Role::Plant).apply();
        if let Some(line) = crate::os::refusal_line(&refused) {
            tracing::warn!("{line}");
        }
        let mut record = match &self.opts.record {
            Some(path) => Some(Record::create(path, &parts)?),
            None => None,
        };
        let link = Link {
            socket: &socket,
            wire,
            session: std::cell::Cell::new(new_session_id()),
        };
        let out = step(cfg, self.opts, self.stop, parts, &link, record.as_mut());
        if let Some(r) = record {
            r.finish()?;
        }
        Ok(out)
    }
}

/// With no input for this long (none since the session was drawn, or
/// since the last), the robot draws a new session id: a daemon that gave its
/// session up after another took the link (and a session given up is never
/// taken back) takes the new one once the link is free.
const NEW_SESSION_NS: u64 = 1_000_000_000;

/// The newest accepted input and when it arrived.
struct Command<const NU: usize> {
    input: InputDatagram<NU>,
    at_ns: u64,
}

/// The robot's end of the link.
struct Link<'a> {
    socket: &'a UdpSocket,
    wire: Wire,
    /// This robot's session id, in every state; drawn again when inputs
    /// stop for [`NEW_SESSION_NS`].
    session: std::cell::Cell<u64>,
}

fn step<const NX: usize, const NU: usize>(
    cfg: &Config,
    opts: &RobotOptions,
    stop: &AtomicBool,
    parts: PlantParts<NX, NU>,
    link: &Link,
    mut record: Option<&mut Record>,
) -> RobotSummary {
    let socket = link.socket;
    let bounds = input_bounds(cfg).filter(|(lo, hi)| lo.len() == NU && hi.len() == NU);
    let mut plant = parts.plant;
    let grid = cfg.grid;
    let period_ns = (grid.tick_period * 1e9).round() as u64;
    // A robot of `plant.state_rate` sends a state only when one is due.
    let clock = crate::plant::SampleClock::new(cfg.plant.state_rate, grid.tick_period);
    let epoch = now_ns();
    let end = opts.duration.map(|d| epoch + (d * 1e9) as u64);
    let mut s = RobotSummary::default();
    let mut rtt = Durations::new();
    let mut last_rtt_ns = 0;
    let mut answered = None;
    // One daemon run per robot session, its numbers only growing: no
    // silence lets another run in (an old run's inputs, replayed, would be
    // taken); a new session follows a new run.
    let own_timeout_ns = cfg.link.timeout_ns;
    let one_run = || SessionLock::new(u64::MAX);
    let mut daemons = one_run();
    let mut command: Option<Command<NU>> = None;
    let mut buf = [0u8; MAX_DATAGRAM + 1];
    let mut n = 0u64;
    let send = |n: u64, x: SVector<f64, NX>, rtt_ns: u64, run: u64, buf: &mut [u8]| {
        let state = StateDatagram {
            session: link.session.get(),
            daemon_session: run,
            seq: n,
            stamp_ns: now_ns(),
            rtt_ns,
            x,
        };
        if !x.iter().all(|v| v.is_finite()) {
            // No robot measures NaN: the daemon would refuse it anyway.
            return false;
        }
        // A daemon that is not there yet (or any more) is not an error here.
        let _ = socket.send(link.wire.encode_state(&state, buf));
        true
    };
    let mut notes = Notes::default();
    let mut drawn_at = epoch;
    if !send(0, plant.measure(), 0, 0, &mut buf) {
        s.nonfinite_states += 1;
        notes.nonfinite_state();
    }
    while !stop.load(Ordering::Relaxed) && end.is_none_or(|e| now_ns() < e) {
        // Until the next deadline, take inputs as they arrive, each timed
        // on arrival: the round trip is the link's, not the step's.
        let deadline = epoch + (n + 1) * period_ns;
        loop {
            let now = now_ns();
            if now >= deadline {
                break;
            }
            wait_readable(socket, deadline - now);
            while let Ok(len) = socket.recv(&mut buf) {
                let at = now_ns();
                let input = match link.wire.decode_input::<NU>(&buf[..len]) {
                    Ok(i) if i.robot_session == link.session.get() => i,
                    refused => {
                        s.rejected_datagrams += 1;
                        notes.refused(match &refused {
                            Ok(i) => Refusal::OtherRobot(i.robot_session),
                            Err(why) => Refusal::Wire(why),
                        });
                        continue;
                    }
                };
                if bounds
                    .as_ref()
                    .is_some_and(|b| !inside(input.u.as_slice(), b))
                {
                    s.rejected_datagrams += 1;
                    notes.refused(Refusal::OutOfBounds);
                    continue;
                }
                if absurd(input.u.as_slice()) {
                    s.rejected_datagrams += 1;
                    notes.refused(Refusal::Absurd);
                    continue;
                }
                // An answer to a state we never sent (numbered beyond our
                // newest, or stamped after now on our clock) answers a
                // forged one: the daemon computed it from a stranger's x.
                if input.answers > n || input.stamp_ns > at {
                    s.rejected_datagrams += 1;
                    notes.refused(Refusal::NotOurs);
                    continue;
                }
                // It echoes the stamp of the state it answers, on our clock:
                // an input held on the way is as stale as no input at all.
                let limit = input.timeout_ns.min(own_timeout_ns);
                let age = at.saturating_sub(input.stamp_ns);
                if age > limit {
                    s.late_inputs += 1;
                    notes.late_input(age, limit);
                    continue;
                }
                let daemon = Peer {
                    addr: opts.daemon,
                    session: input.daemon_session,
                };
                match daemons.admit(daemon, input.seq, input.seq, at) {
                    Admit::Fresh | Admit::Reanchored => {}
                    Admit::Opened { .. } => {
                        s.daemon_sessions += 1;
                        tracing::info!(
                            target: "rhcd::robot",
                            "daemon session {:#018x} followed",
                            input.daemon_session
                        );
                    }
                    Admit::Stale | Admit::Ahead | Admit::Leap => {
                        s.out_of_order += 1;
                        continue;
                    }
                    Admit::Foreign | Admit::Retired => {
                        s.rejected_datagrams += 1;
                        let run = daemons.peer().map_or(0, |p| p.session);
                        notes.refused(Refusal::OtherDaemon(input.daemon_session, run));
                        continue;
                    }
                }
                s.inputs += 1;
                if answered != Some(input.answers) {
                    answered = Some(input.answers);
                    last_rtt_ns = at.saturating_sub(input.stamp_ns).max(1);
                    rtt.record(last_rtt_ns);
                }
                command = Some(Command { input, at_ns: at });
            }
        }
        let now = now_ns();
        if now - command.as_ref().map_or(drawn_at, |c| c.at_ns.max(drawn_at)) > NEW_SESSION_NS {
            link.session.set(new_session_id());
            daemons = one_run();
            drawn_at = now;
            s.robot_sessions += 1;
            tracing::info!(
                target: "rhcd::robot",
                "no input for 1 s: robot session {:#018x} drawn",
                link.session.get()
            );
        }
        let age_ns = command.as_ref().map(|c| now - c.at_ns);
        let u = match &command {
            Some(c) if c.input.stop => {
                s.stop_ticks += 1;
                SVector::zeros()
            }
            Some(c) if now - c.at_ns <= c.input.timeout_ns.min(own_timeout_ns) => c.input.u,
            _ => {
                s.timeout_ticks += 1;
                SVector::zeros()
            }
        };
        let due = (now.saturating_sub(epoch) / period_ns).max(n + 1);
        for m in n..due {
            plant.advance(grid.time(m), grid.tick_period, &u);
        }
        let sampled = clock.due(n, due);
        n = due;
        s.ticks = n;
        let x = plant.measure();
        let run = daemons.peer().map_or(0, |p| p.session);
        if sampled && !send(n, x, last_rtt_ns, run, &mut buf) {
            s.nonfinite_states += 1;
            notes.nonfinite_state();
        }
        if let Some(r) = record.as_deref_mut() {
            let stop = command.as_ref().is_some_and(|c| c.input.stop);
            r.row(
                grid.time(n),
                x.iter().chain(u.iter()).copied(),
                age_ns.map(|a| a as f64 / 1e9),
                stop,
            );
        }
    }
    s.rtt_p50_us = rtt.quantile_us(0.5);
    s.rtt_p99_us = rtt.quantile_us(0.99);
    s
}
