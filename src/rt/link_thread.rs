//! The link thread: the daemon's whole conversation with an external robot,
//! whatever carries it ([`Transport`]: the UDP link, ROS 2). It takes the
//! robot's accepted states and feeds them to the fast loop through the same
//! triple buffer the in-process plant writes; and a fixed delay after each
//! fast-loop deadline it sends the tick's input, read from the fast loop's
//! triple buffer. The fast thread itself never touches a socket.

use super::component::{Component, Ended, Ends};
use super::handoff::{LinkCommand, OWN_MAX, Sample};
use super::timing::Timing;
use crate::config::{RealtimeSpec, Role};
use crate::os::clock::{now_ns, sleep_ns, sleep_until};
use nalgebra::SVector;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// On a core of its own, the link thread starts looking for each tick's
/// input this long after the fast loop's deadline (its wake-up latency here:
/// median about 30 µs) and sends it as soon as it is there. On the fast
/// loop's core it wakes at the deadline itself ([`send_delay_ns`]).
const LINK_SEND_DELAY_NS: u64 = 30_000;
/// How long the first-state wait sleeps between looks at the stop flag, ns.
const FIRST_STATE_POLL_NS: u64 = 20_000_000;
/// How often the link thread looks for the fast tick's input, ns.
const LATE_POLL_NS: u64 = 20_000;
/// States timed to find the phase of the robot's ticks.
const PHASE_STATES: usize = 32;
/// At most this long is spent timing them, ns.
const PHASE_WINDOW_NS: u64 = 200_000_000;
/// The share of each tick, in percent, the link thread may spend reading
/// between two sends; the rest of a flood waits in the kernel's buffer (or
/// is dropped there once it is full). Unbounded, a flood at loopback speed
/// kept it reading 95 % of its real-time core, the kernel's real-time
/// throttling (`kernel.sched_rt_runtime_us`, 950 000 of every 1 000 000)
/// then held every real-time thread of that core, the fast loop too, for up
/// to the 50 ms left of the second. Three quarters leave the core's
/// real-time threads (the fast loop and the link's sends beside) some 10 %
/// below that, and read about 180 000 datagrams a second at the 4 µs each
/// they cost on a quiet VM here.
pub const READ_SHARE_PERCENT: u64 = 75;

/// A state the transport accepted: of the session it is locked onto, newer
/// than the one before, its angles unwrapped.
#[derive(Clone, Copy, Debug)]
pub struct Accepted<const NX: usize> {
    /// The state.
    pub x: SVector<f64, NX>,
    /// Its number in the session.
    pub seq: u64,
    /// The robot's stamp, ns.
    pub stamp_ns: u64,
    /// When it arrived (the daemon's clock), ns.
    pub at_ns: u64,
}

/// What carries the conversation: the link thread's only view of it.
pub trait Transport<const NX: usize, const NU: usize>: Send {
    /// Waits at most `timeout_ns` for something to arrive.
    fn wait(&mut self, timeout_ns: u64);
    /// The next accepted state waiting, if any (refused ones are counted
    /// and skipped inside).
    fn take(&mut self) -> Option<Accepted<NX>>;
    /// Sends one tick's input (a STOP as zeros, or as the transport's stop).
    fn send(&mut self, c: &LinkCommand<NU>);
    /// Work of the transport's own between sends (goals, diagnostics).
    fn between(&mut self) {}
    /// The run is over: a last word to the robot, if the transport has one.
    fn finish(&mut self) {}
}

impl<const NX: usize, const NU: usize> Transport<NX, NU> for Box<dyn Transport<NX, NU>> {
    fn wait(&mut self, timeout_ns: u64) {
        (**self).wait(timeout_ns);
    }
    fn take(&mut self) -> Option<Accepted<NX>> {
        (**self).take()
    }
    fn send(&mut self, c: &LinkCommand<NU>) {
        (**self).send(c);
    }
    fn between(&mut self) {
        (**self).between();
    }
    fn finish(&mut self) {
        (**self).finish();
    }
}

/// A sample of the state `d`, taken at tick `tick`.
fn sample<const NX: usize>(d: &Accepted<NX>, tick: u64) -> Sample<NX> {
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

/// The link thread over the transport `T`.
pub struct LinkThread<T> {
    /// What carries it.
    pub transport: T,
}

/// When the link thread looks for a tick's input, after the fast loop's
/// deadline. Pinned to the fast loop's core below its priority, it wakes at
/// the deadline itself: its timer then expires in the same timer interrupt
/// as the fast loop's, and it runs only once the fast tick has written its
/// input. Any later, its own timer interrupt would fall into the fast tick's
/// wake-up or execution (some 8 µs each on this VM, traced in 6 % of ticks
/// at 30 µs) and lengthen both.
fn send_delay_ns(rt: &RealtimeSpec) -> u64 {
    if rt.pin && rt.plant_core == rt.fast_core && rt.plant_priority < rt.fast_priority {
        0
    } else {
        LINK_SEND_DELAY_NS
    }
}

impl<T> LinkThread<T> {
    /// The link as a component, in the plant's seat (it is the plant, seen
    /// from here): writes `sensor`, reads `commands`, beats `heartbeat`.
    pub fn component<const NX: usize, const NU: usize>(
        self: Box<Self>,
        sensor: triple_buffer::Input<Sample<NX>>,
        commands: triple_buffer::Output<LinkCommand<NU>>,
        timing: Timing,
        heartbeat: Arc<AtomicU64>,
        rt: &RealtimeSpec,
    ) -> Component<NX, NU>
    where
        T: Transport<NX, NU> + 'static,
    {
        let send_delay = send_delay_ns(rt);
        Component {
            thread: "rhcd-link",
            seat: rt.seat("plant", Role::Plant),
            vital: true,
            ends: Ends::OnHalt { join: 1 },
            body: Box::new(move |stop| {
                self.run(sensor, commands, timing, send_delay, stop, &heartbeat);
                Ended::Nothing
            }),
        }
    }

    /// Waits for the robot's first valid state, until `stop` or `end_ns`,
    /// then times the states that follow for a moment; returns the newest
    /// and the phase (mod `period_ns`) at which states arrive, their
    /// circular mean. The run starts from a real sample, not a stale one,
    /// and its ticks are phased on the robot's.
    pub fn first_state<const NX: usize, const NU: usize>(
        &mut self,
        stop: &AtomicBool,
        end_ns: Option<u64>,
        period_ns: u64,
    ) -> Option<(Sample<NX>, u64)>
    where
        T: Transport<NX, NU>,
    {
        let running = || !stop.load(Ordering::Relaxed) && end_ns.is_none_or(|e| now_ns() < e);
        let mut newest = None;
        while running() && newest.is_none() {
            self.transport.wait(FIRST_STATE_POLL_NS);
            newest = self.transport.take();
        }
        let mut d = newest?;
        let first_at = d.at_ns;
        let angle = |at: u64| (at % period_ns) as f64 / period_ns as f64 * std::f64::consts::TAU;
        let (mut sin, mut cos) = angle(first_at).sin_cos();
        let mut timed = 1;
        while running() && timed < PHASE_STATES && now_ns() < first_at + PHASE_WINDOW_NS {
            self.transport.wait(period_ns);
            // Every state waiting, not one: a transport whose wait is
            // edge-triggered (DDS) would not wake again for those left.
            while let Some(next) = self.transport.take() {
                d = next;
                let (s, c) = angle(d.at_ns).sin_cos();
                (sin, cos, timed) = (sin + s, cos + c, timed + 1);
            }
        }
        let turn = sin.atan2(cos).rem_euclid(std::f64::consts::TAU) / std::f64::consts::TAU;
        Some((sample(&d, 0), (turn * period_ns as f64) as u64 % period_ns))
    }

    /// Runs until `stop`: between sends, waits for states and writes each
    /// accepted one to `sensor` (stamped with the nearest tick of its
    /// arrival); from `send_delay_ns` after each fast-loop deadline on, sends
    /// the input the fast loop writes to `commands` as soon as it is new. Beats
    /// `heartbeat` at every send time, so that a silent robot is a lost link
    /// for the fast loop, not a stalled thread for the supervisor.
    pub fn run<const NX: usize, const NU: usize>(
        mut self,
        mut sensor: triple_buffer::Input<Sample<NX>>,
        mut commands: triple_buffer::Output<LinkCommand<NU>>,
        timing: Timing,
        send_delay_ns: u64,
        stop: &AtomicBool,
        heartbeat: &AtomicU64,
    ) where
        T: Transport<NX, NU>,
    {
        let mut sent_tick = 0;
        let mut n = 0u64;
        while !stop.load(Ordering::Relaxed) {
            let send_at = timing.fast_deadline(n) + send_delay_ns;
            let budget_ns = timing.period_ns * READ_SHARE_PERCENT / 100;
            let mut reading_ns = 0;
            loop {
                // What is waiting first, then a wait: a transport whose wait
                // is edge-triggered (DDS) does not wake again for states a
                // spent budget left behind.
                let start = now_ns();
                let mut now = start;
                while reading_ns + (now - start) < budget_ns {
                    let Some(d) = self.transport.take() else {
                        break;
                    };
                    let since = d.at_ns.saturating_sub(timing.epoch_ns) + timing.period_ns / 2;
                    sensor.write(sample(&d, since / timing.period_ns));
                    now = now_ns();
                }
                now = now_ns();
                reading_ns += now - start;
                if now >= send_at {
                    break;
                }
                if reading_ns >= budget_ns {
                    sleep_until(send_at, 0);
                    break;
                }
                self.transport.wait(send_at - now);
            }
            // Send as soon as the fast tick has written (it wakes some tens
            // of µs late, p99 a few hundred on a loaded VM): look every
            // LATE_POLL_NS up to a quarter tick, rather than send its input
            // a whole period late.
            // The input of tick n itself: one of an earlier tick, not yet
            // sent, would be sent a tick late, and every one after it too.
            let give_up = send_at + timing.period_ns / 4;
            loop {
                let c = *commands.read();
                let late = now_ns() >= give_up;
                if c.tick != sent_tick && (c.tick > n || late) {
                    sent_tick = c.tick;
                    self.transport.send(&c);
                    break;
                }
                if late {
                    break;
                }
                sleep_ns(LATE_POLL_NS);
            }
            self.transport.between();
            heartbeat.store(n, Ordering::Relaxed);
            // The next send time still ahead.
            n = ((now_ns().saturating_sub(timing.epoch_ns + timing.period_ns / 2 + send_delay_ns))
                / timing.period_ns)
                .max(n)
                + 1;
        }
        self.transport.finish();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shipped configs' placement: link and fast loop on core 1.
    fn realtime(edit: impl FnOnce(&mut RealtimeSpec)) -> RealtimeSpec {
        let mut rt = RealtimeSpec {
            pin: true,
            fast_core: 1,
            plant_core: 1,
            optimizer_core: 0,
            fast_priority: 80,
            plant_priority: 70,
            optimizer_priority: 0,
            mlockall: false,
            spin_ns: 0,
            timer_slack_ns: 50_000,
        };
        edit(&mut rt);
        rt
    }

    #[test]
    fn the_link_wakes_with_the_fast_loop_only_on_its_core_and_below_it() {
        assert_eq!(send_delay_ns(&realtime(|_| {})), 0);
        // Anywhere else the fast tick may not have run at the deadline.
        assert_eq!(
            send_delay_ns(&realtime(|rt| rt.plant_core = 0)),
            LINK_SEND_DELAY_NS
        );
        assert_eq!(
            send_delay_ns(&realtime(|rt| rt.pin = false)),
            LINK_SEND_DELAY_NS
        );
        assert_eq!(
            send_delay_ns(&realtime(|rt| rt.plant_priority = 80)),
            LINK_SEND_DELAY_NS
        );
    }
}
