//! Fault injection for tests and soak: a slow, failing or corrupting solver,
//! and a sensor that drops samples.

use crate::config::FaultSpec;
use crate::rng::SplitMix;

/// Seeded fault draws.
#[derive(Clone, Copy, Debug)]
pub struct Faults {
    spec: FaultSpec,
    rng: SplitMix,
}

/// Faults a reload may replace: each look takes the newest spec from a
/// triple buffer, without waiting (the plant thread's).
pub struct LiveFaults {
    faults: Faults,
    inlet: triple_buffer::Output<FaultSpec>,
    stream: u64,
}

impl LiveFaults {
    /// Draws for the spec in `inlet`, and for each one written there later.
    pub fn new(inlet: triple_buffer::Output<FaultSpec>, stream: u64) -> Self {
        Self {
            faults: Faults::new(*inlet.output_buffer(), stream),
            inlet,
            stream,
        }
    }

    /// The faults now in force.
    pub fn current(&mut self) -> &mut Faults {
        if self.inlet.update() {
            self.faults = Faults::new(*self.inlet.output_buffer(), self.stream);
        }
        &mut self.faults
    }
}

impl Faults {
    /// Draws for `spec`, offset by `stream` so that each thread has its own.
    pub fn new(spec: FaultSpec, stream: u64) -> Self {
        Self {
            spec,
            rng: SplitMix::new(spec.seed ^ stream.wrapping_mul(0xA24B_AED4_963E_E407)),
        }
    }

    fn chance(&mut self, t: f64, p: f64) -> bool {
        p > 0.0 && self.spec.active(t) && self.rng.next_unit() < p
    }

    /// Extra solver time, seconds, for interval `k` starting at time `t`.
    pub fn solver_delay(&mut self, t: f64, k: u64) -> f64 {
        if !self.spec.active(t) {
            return 0.0;
        }
        let s = self.spec;
        let spike = s.spike_every > 0 && k.is_multiple_of(s.spike_every);
        let jitter = if s.solver_jitter > 0.0 {
            s.solver_jitter * self.rng.next_unit()
        } else {
            0.0
        };
        s.solver_delay + jitter + if spike { s.spike } else { 0.0 }
    }

    /// True when this solve is to fail.
    pub fn solver_fails(&mut self, t: f64) -> bool {
        self.chance(t, self.spec.failure_rate)
    }

    /// True when this plan is to carry a NaN.
    pub fn corrupts_plan(&mut self, t: f64) -> bool {
        self.chance(t, self.spec.nan_rate)
    }

    /// True when this sample is to be lost.
    pub fn drops_sample(&mut self, t: f64) -> bool {
        self.chance(t, self.spec.sensor_dropout_rate)
    }
}
