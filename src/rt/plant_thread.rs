//! The plant thread: integrates the uncertain plant in wall-clock time.

use super::component::{Component, Ended, Ends};
use super::faults::LiveFaults;
use super::handoff::{OWN_MAX, Sample};
use super::timing::Timing;
use crate::config::{RealtimeSpec, Role};
use crate::os::clock::{now_ns, sleep_until};
use crate::plant::{Plant, SampleClock};
use nalgebra::SVector;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// Reads the plant's own values into a sample's fixed array.
fn sample<const NX: usize, const NU: usize>(
    plant: &dyn Plant<NX, NU>,
    tick: u64,
    scratch: &mut Vec<f64>,
) -> Sample<NX> {
    scratch.clear();
    plant.write_own_state(scratch);
    plant.write_own_input(scratch);
    let own_len = scratch.len().min(OWN_MAX);
    let mut own = [0.0; OWN_MAX];
    own[..own_len].copy_from_slice(&scratch[..own_len]);
    Sample {
        tick,
        seq: tick,
        stamp_ns: 0,
        x: plant.measure(),
        own,
        own_len,
        max_disturbance: plant.max_disturbance(),
    }
}

/// Everything the plant thread owns.
pub struct PlantThread<const NX: usize, const NU: usize> {
    /// The simulated plant.
    pub plant: Box<dyn Plant<NX, NU> + Send>,
    /// Where its samples go (to the fast loop).
    pub sensor: triple_buffer::Input<Sample<NX>>,
    /// The input the fast loop last wrote.
    pub actuator: triple_buffer::Output<SVector<f64, NU>>,
    /// The time base.
    pub timing: Timing,
    /// Its faults (sensor dropout), reloaded while running.
    pub faults: LiveFaults,
    /// The tick last run, for the supervisor's liveness check.
    pub heartbeat: Arc<AtomicU64>,
    /// Which ticks have a sample: every one, or those of `plant.state_rate`.
    pub clock: SampleClock,
}

impl<const NX: usize, const NU: usize> PlantThread<NX, NU> {
    /// The plant as a component: on its core, at its priority, joined
    /// right after the fast loop.
    pub fn component(self, rt: &RealtimeSpec) -> Component<NX, NU> {
        Component {
            thread: "rhcd-plant",
            seat: rt.seat("plant", Role::Plant),
            vital: true,
            ends: Ends::OnHalt { join: 1 },
            body: Box::new(move |stop| {
                self.run(stop);
                Ended::Nothing
            }),
        }
    }

    /// Runs until `stop`: at each plant tick, integrates over the periods
    /// that have elapsed with the input last written by the fast loop held,
    /// then publishes the sample when its clock has one due (unless a
    /// dropout fault eats it). Faults
    /// reloaded while running arrive through `faults`.
    pub fn run(self, stop: &AtomicBool) {
        let Self {
            mut plant,
            mut sensor,
            mut actuator,
            timing,
            mut faults,
            heartbeat,
            clock,
        } = self;
        let mut scratch = Vec::with_capacity(4 * OWN_MAX);
        sensor.write(sample(plant.as_ref(), 0, &mut scratch));
        let mut n = 0u64;
        while !stop.load(Ordering::Relaxed) {
            sleep_until(timing.plant_deadline(n + 1), 0);
            let due = ((now_ns().saturating_sub(timing.epoch_ns)) / timing.period_ns).max(n + 1);
            let u = *actuator.read();
            let grid = &timing.grid;
            for m in n..due {
                plant.advance(grid.time(m), grid.tick_period, &u);
            }
            let sampled = clock.due(n, due);
            n = due;
            heartbeat.store(n, Ordering::Relaxed);
            if sampled && !faults.current().drops_sample(grid.time(n)) {
                sensor.write(sample(plant.as_ref(), n, &mut scratch));
            }
        }
    }
}
