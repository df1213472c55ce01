//! Disturbances g(t, x, u) acting on the output point's acceleration.
//!
//! All kinds are pure functions of time and state (the random gust hashes its
//! time slot), so every run is deterministic and the RK4 stages see one
//! consistent g.

use crate::rng::{splitmix64, unit};
use nalgebra::{Vector2, Vector4};

/// An acceleration disturbance on (p̈ₓ, p̈_y), given the output state
/// (pₓ, ṗₓ, p_y, ṗ_y).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Disturbance {
    /// g = 0.
    None,
    /// The paper's eq. 22: a·(sin(t x1), sin(t x3)).
    Paper {
        /// a (0.5 in the paper).
        amplitude: f64,
    },
    /// A constant push.
    Constant {
        /// The acceleration.
        accel: Vector2<f64>,
    },
    /// a·sin(2πft + φ) on both axes.
    Sine {
        /// a.
        amplitude: f64,
        /// f in Hz.
        frequency: f64,
        /// φ in radians.
        phase: f64,
    },
    /// Gaussian gusts: a fresh N(0, σ²) per axis every `hold` seconds.
    Gust {
        /// σ.
        std: f64,
        /// How long each gust lasts, in seconds.
        hold: f64,
        /// Seed of the sequence.
        seed: u64,
    },
}

impl Disturbance {
    /// g(t, x).
    pub fn accel(&self, t: f64, x: &Vector4<f64>) -> Vector2<f64> {
        match *self {
            Disturbance::None => Vector2::zeros(),
            Disturbance::Paper { amplitude } => {
                Vector2::new((t * x[0]).sin(), (t * x[2]).sin()) * amplitude
            }
            Disturbance::Constant { accel } => accel,
            Disturbance::Sine {
                amplitude,
                frequency,
                phase,
            } => Vector2::repeat(
                amplitude * (2.0 * std::f64::consts::PI * frequency * t + phase).sin(),
            ),
            Disturbance::Gust { std, hold, seed } => {
                let slot = (t / hold).floor().max(0.0) as u64;
                let h1 = splitmix64(seed ^ splitmix64(slot));
                let h2 = splitmix64(h1);
                // Box-Muller: two independent standard normals.
                let radius = (-2.0 * unit(h1).ln()).sqrt();
                let angle = 2.0 * std::f64::consts::PI * unit(h2);
                Vector2::new(radius * angle.cos(), radius * angle.sin()) * std
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_disturbance_is_eq_22() {
        let g =
            Disturbance::Paper { amplitude: 0.5 }.accel(1.5, &Vector4::new(2.0, 9.0, -1.0, 9.0));
        assert!((g[0] - 0.5 * 3f64.sin()).abs() < 1e-15);
        assert!((g[1] - 0.5 * (-1.5f64).sin()).abs() < 1e-15);
    }

    #[test]
    fn gusts_are_held_deterministic_and_have_the_configured_spread() {
        let d = Disturbance::Gust {
            std: 2.0,
            hold: 0.1,
            seed: 7,
        };
        let x = Vector4::zeros();
        assert_eq!(d.accel(0.31, &x), d.accel(0.39, &x));
        assert_ne!(d.accel(0.31, &x), d.accel(0.41, &x));
        let n = 20_000;
        let samples: Vec<f64> = (0..n)
            .map(|i| d.accel(i as f64 * 0.1 + 0.05, &x)[0])
            .collect();
        let mean = samples.iter().sum::<f64>() / n as f64;
        let var = samples.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / n as f64;
        // Standard error of the mean is 2/√n ≈ 0.014; of the std, ≈ 0.01.
        assert!(mean.abs() < 0.06, "mean {mean}");
        assert!((var.sqrt() - 2.0).abs() < 0.05, "std {}", var.sqrt());
    }
}
