//! The link thread: the daemon's whole conversation with an external robot.
//! It takes state datagrams, keeps the valid, allowed, newest ones of the
//! robot session it is locked onto, unwraps their angles and feeds them to
//! the fast loop through the same triple buffer the in-process plant writes;
//! and a fixed delay after each fast-loop deadline it signs and sends the
//! tick's input, read from the fast loop's triple buffer, to that session.
//! The fast thread itself never touches the socket nor the MAC.

use super::component::{Component, Ended, Ends};
use super::handoff::{LinkCommand, LinkCounters, OWN_MAX, Sample};
use super::timing::Timing;
use crate::config::{RealtimeSpec, Role};
use crate::link::notes::Notes;
use crate::link::protocol::{InputDatagram, MAX_DATAGRAM, StateDatagram, Wire};
use crate::link::session::{Admit, Peer, SessionLock};
use crate::link::setup::Unwrap;
use crate::link::udp::{Received, UdpLink};
use crate::os::clock::{now_ns, sleep_ns};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// The link thread starts looking for each tick's input this long after the
/// fast loop's deadline (its wake-up latency here: median about 30 µs) and
/// sends it as soon as it is there.
const LINK_SEND_DELAY_NS: u64 = 30_000;
/// How long the first-state wait sleeps between looks at the stop flag, ns.
const FIRST_STATE_POLL_NS: u64 = 20_000_000;
/// How often the link thread looks for the fast tick's input, ns.
const LATE_POLL_NS: u64 = 20_000;
/// States timed to find the phase of the robot's ticks.
const PHASE_STATES: usize = 32;
/// At most this long is spent timing them, ns.
const PHASE_WINDOW_NS: u64 = 200_000_000;

/// A sample of the state `d`, taken at tick `tick`.
fn sample<const NX: usize>(d: &StateDatagram<NX>, tick: u64) -> Sample<NX> {
    Sample {
        tick,
        seq: d.seq,
        stamp_ns: d.stamp_ns,
        x: d.x,
        own: [0.0; OWN_MAX],
        own_len: 0,
        max_disturbance: 0.0,
    }
}

/// Everything the link thread owns.
pub struct LinkThread<const NX: usize, const NU: usize> {
    /// The daemon's socket.
    pub link: UdpLink,
    /// The model's identity and the key, for every datagram.
    pub wire: Wire,
    /// The daemon's session id, in every input.
    pub session: u64,
    /// Which robot session holds the link, and which of its states are new;
    /// inputs go to it.
    pub lock: SessionLock,
    /// The robot's angles, made continuous.
    pub unwrap: Unwrap<NX>,
    /// What has been logged.
    pub notes: Notes,
    /// The robot-side timeout sent with every input, ns.
    pub timeout_ns: u64,
    /// Shared with the reporter.
    pub counters: Arc<LinkCounters>,
}

impl<const NX: usize, const NU: usize> LinkThread<NX, NU> {
    /// The link as a component, in the plant's seat (it is the plant, seen
    /// from here): writes `sensor`, reads `commands`, beats `heartbeat`.
    pub fn component(
        self: Box<Self>,
        sensor: triple_buffer::Input<Sample<NX>>,
        commands: triple_buffer::Output<LinkCommand<NU>>,
        timing: Timing,
        heartbeat: Arc<AtomicU64>,
        rt: &RealtimeSpec,
    ) -> Component<NX, NU> {
        Component {
            thread: "rhcd-link",
            seat: rt.seat("plant", Role::Plant),
            vital: true,
            ends: Ends::OnHalt { join: 1 },
            body: Box::new(move |stop| {
                self.run(
                    sensor,
                    commands,
                    timing,
                    LINK_SEND_DELAY_NS,
                    stop,
                    &heartbeat,
                );
                Ended::Nothing
            }),
        }
    }

    /// Takes one waiting datagram; returns the accepted state and its time.
    fn take(&mut self, buf: &mut [u8; MAX_DATAGRAM + 1]) -> Option<(StateDatagram<NX>, u64)> {
        let c = &self.counters;
        match self.link.receive::<NX>(&self.wire, buf) {
            Received::Nothing => None,
            Received::Refused(why, from) => {
                c.rejected.fetch_add(1, Ordering::Relaxed);
                self.notes.refused(&why, from);
                None
            }
            Received::Disallowed(from, n) => {
                c.rejected.fetch_add(n, Ordering::Relaxed);
                self.notes.disallowed(from);
                None
            }
            Received::State(mut d, addr) => {
                let now = now_ns();
                let peer = Peer {
                    addr,
                    session: d.session,
                };
                match self.lock.admit(peer, d.seq, d.stamp_ns, now) {
                    Admit::Fresh => {}
                    Admit::Opened { replaced } => {
                        self.unwrap.reset();
                        self.notes.opened(peer, replaced);
                    }
                    Admit::Stale => {
                        c.out_of_order.fetch_add(1, Ordering::Relaxed);
                        self.notes.stale(peer);
                        return None;
                    }
                    Admit::Foreign | Admit::Retired => {
                        c.rejected.fetch_add(1, Ordering::Relaxed);
                        self.notes.foreign(peer, self.lock.peer());
                        return None;
                    }
                }
                d.x = self.unwrap.apply(d.x);
                if d.rtt_ns > 0 {
                    c.rtt.lock().record(d.rtt_ns);
                }
                Some((d, now))
            }
        }
    }

    /// Waits for the robot's first valid state, until `stop` or `end_ns`,
    /// then times the states that follow for a moment; returns the newest
    /// and the phase (mod `period_ns`) at which states arrive, their
    /// circular mean. The run starts from a real sample, not a stale one,
    /// and its ticks are phased on the robot's.
    pub fn first_state(
        &mut self,
        stop: &AtomicBool,
        end_ns: Option<u64>,
        period_ns: u64,
    ) -> Option<(Sample<NX>, u64)> {
        let mut buf = [0u8; MAX_DATAGRAM + 1];
        let running = || !stop.load(Ordering::Relaxed) && end_ns.is_none_or(|e| now_ns() < e);
        let mut newest = None;
        while running() && newest.is_none() {
            self.link.wait(FIRST_STATE_POLL_NS);
            newest = self.take(&mut buf);
        }
        let (mut d, first_at) = newest?;
        let angle = |at: u64| (at % period_ns) as f64 / period_ns as f64 * std::f64::consts::TAU;
        let (mut sin, mut cos) = angle(first_at).sin_cos();
        let mut timed = 1;
        while running() && timed < PHASE_STATES && now_ns() < first_at + PHASE_WINDOW_NS {
            self.link.wait(period_ns);
            if let Some((next, at)) = self.take(&mut buf) {
                d = next;
                let (s, c) = angle(at).sin_cos();
                (sin, cos, timed) = (sin + s, cos + c, timed + 1);
            }
        }
        let turn = sin.atan2(cos).rem_euclid(std::f64::consts::TAU) / std::f64::consts::TAU;
        Some((sample(&d, 0), (turn * period_ns as f64) as u64 % period_ns))
    }

    /// Sends `c` to the locked session (once per fast-loop tick); a STOP
    /// carries zeros.
    fn send(&self, seq: u64, c: &LinkCommand<NU>, buf: &mut [u8; MAX_DATAGRAM]) {
        let Some(peer) = self.lock.peer() else { return };
        let input = InputDatagram {
            daemon_session: self.session,
            robot_session: peer.session,
            seq,
            answers: c.answers,
            stamp_ns: c.stamp_ns,
            timeout_ns: self.timeout_ns,
            stop: c.stop,
            u: c.u,
        };
        if self
            .link
            .send(self.wire.encode_input(&input, buf), peer.addr)
            .is_err()
        {
            self.counters.send_errors.fetch_add(1, Ordering::Relaxed);
        }
    }

    /// Runs until `stop`: between sends, waits for states and writes each
    /// accepted one to `sensor` (stamped with the nearest tick of its
    /// arrival); from `send_delay_ns` after each fast-loop deadline on, sends
    /// the input the fast loop writes to `commands` as soon as it is new. Beats
    /// `heartbeat` at every send time, so that a silent robot is a lost link
    /// for the fast loop, not a stalled thread for the supervisor.
    pub fn run(
        mut self,
        mut sensor: triple_buffer::Input<Sample<NX>>,
        mut commands: triple_buffer::Output<LinkCommand<NU>>,
        timing: Timing,
        send_delay_ns: u64,
        stop: &AtomicBool,
        heartbeat: &AtomicU64,
    ) {
        let mut rx = [0u8; MAX_DATAGRAM + 1];
        let mut tx = [0u8; MAX_DATAGRAM];
        let mut sent_tick = 0;
        let mut n = 0u64;
        while !stop.load(Ordering::Relaxed) {
            let send_at = timing.fast_deadline(n) + send_delay_ns;
            loop {
                let now = now_ns();
                if now >= send_at {
                    break;
                }
                self.link.wait(send_at - now);
                while let Some((d, at)) = self.take(&mut rx) {
                    let since = at.saturating_sub(timing.epoch_ns) + timing.period_ns / 2;
                    sensor.write(sample(&d, since / timing.period_ns));
                }
            }
            // Send as soon as the fast tick has written (it wakes some tens
            // of µs late, p99 a few hundred on a loaded VM): look every
            // LATE_POLL_NS up to a quarter tick, rather than send its input
            // a whole period late.
            let give_up = send_at + timing.period_ns / 4;
            loop {
                let c = *commands.read();
                if c.tick != sent_tick {
                    sent_tick = c.tick;
                    self.send(c.tick, &c, &mut tx);
                    break;
                }
                if now_ns() >= give_up {
                    break;
                }
                sleep_ns(LATE_POLL_NS);
            }
            heartbeat.store(n, Ordering::Relaxed);
            // The next send time still ahead.
            n = ((now_ns().saturating_sub(timing.epoch_ns + timing.period_ns / 2 + send_delay_ns))
                / timing.period_ns)
                .max(n)
                + 1;
        }
    }
}
