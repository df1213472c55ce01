//! Where the fast thread's input goes: the in-process plant's triple buffer,
//! or the link to an external robot. The fast thread sees only [`Actuator`],
//! so a new transport adds an implementation here and nothing there.

use super::handoff::{LinkCommand, Sample};
use nalgebra::SVector;

/// Delivers each tick's input. Runs on the fast thread: it must not block,
/// allocate, free, lock or log.
pub trait Actuator<const NX: usize, const NU: usize>: Send {
    /// Delivers `u` (finite, inside U), computed at fast-loop tick `tick`
    /// from `sample`; with `stop` (the safe state, until a plan solved from
    /// fresh samples is adopted) the plant is told to zero its actuators.
    /// Returns the input the plant will apply.
    fn apply(
        &mut self,
        tick: u64,
        u: &SVector<f64, NU>,
        stop: bool,
        sample: &Sample<NX>,
    ) -> SVector<f64, NU>;
}

/// The in-process plant: the input goes to its triple buffer. It has no stop
/// command; the safe state's input (held, then zero) is `u` itself.
impl<const NX: usize, const NU: usize> Actuator<NX, NU> for triple_buffer::Input<SVector<f64, NU>> {
    fn apply(&mut self, _: u64, u: &SVector<f64, NU>, _: bool, _: &Sample<NX>) -> SVector<f64, NU> {
        self.write(*u);
        *u
    }
}

/// The link: the input goes to a triple buffer that the link thread sends
/// from, a fixed delay after each fast-loop deadline. A send on a socket
/// costs tens of µs on a loaded machine (it delivers to the receiver and
/// wakes it); off the fast thread, the fast loop's tick costs the same as
/// with the in-process plant.
pub struct LinkActuator<const NU: usize> {
    /// Read by the link thread.
    pub commands: triple_buffer::Input<LinkCommand<NU>>,
}

impl<const NX: usize, const NU: usize> Actuator<NX, NU> for LinkActuator<NU> {
    fn apply(
        &mut self,
        tick: u64,
        u: &SVector<f64, NU>,
        stop: bool,
        sample: &Sample<NX>,
    ) -> SVector<f64, NU> {
        self.commands.write(LinkCommand {
            tick: tick + 1,
            u: *u,
            stop,
            answers: sample.seq,
            stamp_ns: sample.stamp_ns,
        });
        if stop { SVector::zeros() } else { *u }
    }
}
