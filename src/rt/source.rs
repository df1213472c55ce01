//! Where samples come from and inputs go: the in-process plant on the plant
//! thread, or an external robot over the link (whose first state is waited
//! for before anything starts, and whose phase sets tick 0).

use super::actuator::{Actuator, LinkActuator};
use super::component::Component;
use super::controls::Controls;
use super::error::RtError;
use super::faults::LiveFaults;
use super::goals::GoalPost;
use super::handoff::{LinkCommand, LinkCounters, OWN_MAX, Progress, Sample};
use super::link_thread::{LinkThread, Transport};
use super::plant_thread::PlantThread;
use super::ros2_transport::Ros2Transport;
use super::stats::Summary;
use super::timing::Timing;
use super::udp_transport::UdpTransport;
use crate::config::ros2::Ros2Spec;
use crate::config::{Config, FaultSpec, RealtimeSpec, Role};
use crate::link::notes::Notes;
use crate::link::protocol::new_session_id;
use crate::link::run::RunBinding;
use crate::link::session::SessionLock;
use crate::link::setup::{Unwrap, angle_mask, wire_reloadable};
use crate::link::udp::UdpLink;
use crate::os::Placement;
use crate::os::clock;
use crate::plant::{Plant, SampleClock};
use crate::ros2::node::Ros2Node;
use nalgebra::SVector;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64};

/// Delay from start-up to tick 0, so that every thread is waiting by then.
const START_DELAY_NS: u64 = 50_000_000;

/// The plant side of the fast loop, wired: the thread that feeds it, the
/// samples it reads and where its input goes.
pub struct Wired<const NX: usize, const NU: usize> {
    /// The plant or link thread.
    pub component: Component<NX, NU>,
    /// Newest sample, for the fast loop.
    pub sensor: triple_buffer::Output<Sample<NX>>,
    /// Where the fast loop's input goes.
    pub actuator: Box<dyn Actuator<NX, NU>>,
}

/// What a ROS 2 link takes from the rest of the daemon: where goals go,
/// the summaries its diagnostics report, and whether the fast loop is in
/// its safe state.
pub struct Outside {
    /// Goals go here, as `ctl setpoint`.
    pub controls: Arc<Controls>,
    /// The reporter's periodic summaries.
    pub summaries: crossbeam_channel::Receiver<Summary>,
    /// The fast loop's progress.
    pub progress: Arc<Progress>,
}

/// Where samples come from and inputs go.
pub enum Source<const NX: usize, const NU: usize> {
    /// The in-process plant, on the plant thread, with the clock of the
    /// samples it delivers (`plant.state_rate`).
    Plant(Box<dyn Plant<NX, NU> + Send>, SampleClock),
    /// An external robot, over the link.
    Link {
        /// The link thread, not yet started.
        thread: Box<LinkThread<Box<dyn Transport<NX, NU>>>>,
        /// The robot's first state.
        first: Sample<NX>,
        /// When the robot's states arrive, modulo the tick period (ns).
        phase_ns: u64,
        /// The counters, for the reporter.
        counters: Arc<LinkCounters>,
    },
}

impl<const NX: usize, const NU: usize> Source<NX, NU> {
    /// The plant, or, for an external plant, the link bound and its first
    /// state received (None: `stop` or the end came first). A ROS 2 link
    /// takes what it needs beside the fast loop from `outside`.
    pub fn open(
        cfg: &Config,
        plant: Box<dyn Plant<NX, NU> + Send>,
        stop: &AtomicBool,
        end_ns: Option<u64>,
        outside: Outside,
    ) -> Result<Option<Self>, RtError> {
        if !cfg.plant.external {
            let clock = SampleClock::new(cfg.plant.state_rate, cfg.grid.tick_period);
            return Ok(Some(Source::Plant(plant, clock)));
        }
        let counters = Arc::new(LinkCounters {
            ros2: cfg.ros2.is_some(),
            ..LinkCounters::default()
        });
        // A robot silent for the safe state's sample age has been lost;
        // another session may take the link after twice that: the fast loop
        // has tripped by then, so a new robot starts under STOP and is
        // controlled only from a plan solved from its own states.
        let gap_ns = 2 * cfg.safety.max_sample_age * (cfg.grid.tick_period * 1e9).round() as u64;
        // A stamp may run ahead of the robot's clock, as its states have
        // shown it, by the sample age: one stamped further ahead is refused.
        // Its seq may grow by eight a tick, and a little more: one state
        // numbered far above may not make every real one after it look old.
        let tick_ns = (cfg.grid.tick_period * 1e9).round() as u64;
        let lock = SessionLock::clocked(gap_ns, gap_ns / 2).with_seq_bound(tick_ns);
        let unwrap = Unwrap::new(angle_mask(cfg));
        let transport: Box<dyn Transport<NX, NU>> = match &cfg.ros2 {
            Some(spec) => {
                let node = open_placed(spec, &cfg.realtime)?;
                tracing::info!(
                    "ros2: node {} on domain {}, states from {} ({})",
                    node.name(),
                    spec.domain_id,
                    spec.state_topic,
                    spec.state.type_name()
                );
                // One goal tried per sampling period at most.
                let gap = std::time::Duration::from_secs_f64(cfg.grid.sampling_period);
                let seat = cfg.realtime.seat("ros2 goals", Role::Background);
                let goals = GoalPost::start(outside.controls, counters.clone(), gap, seat)
                    .map_err(RtError::Spawn)?;
                Box::new(Ros2Transport::new(
                    node,
                    lock,
                    unwrap,
                    counters.clone(),
                    goals,
                    outside.summaries,
                    outside.progress,
                ))
            }
            None => {
                let link = UdpLink::bind(cfg.link.listen, &cfg.link.allow).map_err(|source| {
                    RtError::Link {
                        addr: cfg.link.listen,
                        source,
                    }
                })?;
                let session = new_session_id();
                tracing::info!("link session {session:#018x} on {}", cfg.link.listen);
                let (wire, key) = wire_reloadable(cfg, NX, NU)?;
                let key = key.map(Arc::new);
                if let Some(k) = &key {
                    outside.controls.set_link_key(k.clone());
                }
                // A state echoing 0 starts a session; on a signed link it
                // counts only until inputs have gone to that session for as
                // long as another may take a silent one's link.
                let run = RunBinding::new(session, gap_ns, key.is_some());
                Box::new(UdpTransport {
                    link,
                    wire,
                    key,
                    run,
                    lock,
                    unwrap,
                    notes: Notes::default(),
                    timeout_ns: cfg.link.timeout_ns,
                    counters: counters.clone(),
                    stalled_ns: gap_ns / 2,
                    read_ns: 0,
                })
            }
        };
        let mut thread = LinkThread { transport };
        let period_ns = (cfg.grid.tick_period * 1e9).round() as u64;
        let Some((first, phase_ns)) = thread.first_state(stop, end_ns, period_ns) else {
            return Ok(None);
        };
        Ok(Some(Source::Link {
            thread: Box::new(thread),
            first,
            phase_ns,
            counters,
        }))
    }

    /// Tick 0, [`START_DELAY_NS`] or a little more from now: for the link,
    /// on the phase at which the robot's states arrive, so that each arrives
    /// at a plant deadline and is used at the fast-loop tick half a period
    /// later (the most jitter either way it can take).
    pub fn epoch_ns(&self, period_ns: u64) -> u64 {
        let earliest = clock::now_ns() + START_DELAY_NS;
        match self {
            Source::Plant(..) => earliest,
            Source::Link { phase_ns, .. } => {
                earliest + (phase_ns + period_ns - earliest % period_ns) % period_ns
            }
        }
    }

    /// The state the first plan is solved from: the plant's at rest before
    /// its thread starts, or the robot's first.
    pub fn first_state(&self) -> nalgebra::SVector<f64, NX> {
        match self {
            Source::Plant(plant, _) => plant.measure(),
            Source::Link { first, .. } => first.x,
        }
    }

    /// The link's counters, for the reporter (None: the in-process plant).
    pub fn link_counters(&self) -> Option<Arc<LinkCounters>> {
        match self {
            Source::Plant(..) => None,
            Source::Link { counters, .. } => Some(counters.clone()),
        }
    }

    /// The plant or link thread with the triple buffers between it and the
    /// fast loop; the plant reads its reloaded faults from `faults`, and
    /// either beats `heartbeat`.
    pub fn wire(
        self,
        timing: Timing,
        faults: triple_buffer::Output<FaultSpec>,
        heartbeat: Arc<AtomicU64>,
        rt: &RealtimeSpec,
    ) -> Wired<NX, NU> {
        match self {
            Source::Plant(plant, clock) => {
                let (sensor_in, sensor) =
                    triple_buffer::triple_buffer(&first_sample(plant.as_ref()));
                let (actuator_in, actuator_out) =
                    triple_buffer::triple_buffer(&SVector::<f64, NU>::zeros());
                let thread = PlantThread {
                    plant,
                    sensor: sensor_in,
                    actuator: actuator_out,
                    timing,
                    faults: LiveFaults::new(faults, 2),
                    heartbeat,
                    clock,
                };
                Wired {
                    component: thread.component(rt),
                    sensor,
                    actuator: Box::new(actuator_in),
                }
            }
            Source::Link { thread, first, .. } => {
                let (sensor_in, sensor) = triple_buffer::triple_buffer(&first);
                let (commands_in, commands_out) =
                    triple_buffer::triple_buffer(&LinkCommand::default());
                Wired {
                    component: thread.component(sensor_in, commands_out, timing, heartbeat, rt),
                    sensor,
                    actuator: Box::new(LinkActuator {
                        commands: commands_in,
                    }),
                }
            }
        }
    }
}

/// The ROS 2 node, made on a thread in the link's seat: the DDS stack's
/// own threads (its event loop receives the states) are started from it and
/// inherit its core and SCHED_FIFO priority, so that a busy host delays them
/// no more than the link thread; the fast thread's higher priority still
/// comes first.
fn open_placed<const NX: usize>(
    spec: &Ros2Spec,
    rt: &RealtimeSpec,
) -> Result<Ros2Node<NX>, RtError> {
    let seat = Placement {
        name: "rhcd-dds",
        ..rt.seat("plant", Role::Plant)
    };
    let (refused, node) =
        std::thread::scope(|s| s.spawn(|| (seat.apply(), Ros2Node::open(spec))).join())
            .map_err(|_| RtError::Panicked("rhcd-dds"))?;
    if let Some(line) = crate::os::refusal_line(&refused) {
        tracing::warn!("{line}");
    }
    Ok(node?)
}

/// The first sample of the in-process plant: its initial state.
fn first_sample<const NX: usize, const NU: usize>(plant: &dyn Plant<NX, NU>) -> Sample<NX> {
    Sample {
        tick: 0,
        seq: 0,
        stamp_ns: 0,
        x: plant.measure(),
        own: [0.0; OWN_MAX],
        own_len: 0,
        max_disturbance: 0.0,
    }
}
