//! The rate the plant's states arrive at, and the sample ages it decides:
//! when a sample counts as stale, and `safety.max_sample_age` when the file
//! leaves it out.
//!
//! A robot seldom sends a state every tick (diff_drive_controller's
//! odometry comes at 50 Hz against a 1 ms tick). Ages are therefore counted
//! in periods of the declared rate, not in ticks: a tick without a new
//! state is the normal case between two states, and is not stale while the
//! last state is younger than [`limits::STALE_PERIODS`] periods.

use super::super::raw::{PaperPlant, RawConfig, RawPlant};
use super::super::{ConfigError, limits};
use super::check::{invalid, seconds};
use crate::config::keys::{plant, ros2, safety as s};

/// The declared state rate, Hz: `plant.state_rate` (of a simulated plant
/// or of a robot over `[link]`), or `ros2.state_rate`. A rate under
/// `[plant.robot]` is refused: the robot's rate is the plant's, declared once.
pub(super) fn declared(raw: &RawConfig) -> Result<Option<f64>, ConfigError> {
    let own = |p: &RawPlant| match p {
        RawPlant::Paper(
            PaperPlant::DoubleIntegrator { state_rate, .. }
            | PaperPlant::Unicycle { state_rate, .. }
            | PaperPlant::External { state_rate, .. },
        ) => *state_rate,
        RawPlant::Paper(PaperPlant::Ros2 { .. }) => None,
        RawPlant::Named(n) => n.state_rate,
    };
    let (rate, key) = match &raw.plant {
        RawPlant::Paper(PaperPlant::External { robot, .. } | PaperPlant::Ros2 { robot }) => {
            if let Some(r) = own(robot) {
                return Err(invalid(
                    "plant.robot.state_rate",
                    r,
                    format!(
                        "the robot's rate is declared once, as {}",
                        if super::system::over_ros2(&raw.plant) {
                            ros2::STATE_RATE.name
                        } else {
                            plant::STATE_RATE.name
                        }
                    ),
                ));
            }
            if super::system::over_ros2(&raw.plant) {
                let rate = raw.ros2.as_ref().and_then(|r| r.state_rate);
                (rate, &ros2::STATE_RATE)
            } else {
                (own(&raw.plant), &plant::STATE_RATE)
            }
        }
        p => (own(p), &plant::STATE_RATE),
    };
    rate.map(|r| key.check(r)).transpose()
}

/// The name of the rate key that applies to `raw`'s plant.
fn rate_key(raw: &RawConfig) -> &'static str {
    if super::system::over_ros2(&raw.plant) {
        ros2::STATE_RATE.name
    } else {
        plant::STATE_RATE.name
    }
}

/// The expected time between two states, s: a period of the declared
/// rate, or one tick when none is declared.
fn period(rate: Option<f64>, tick: f64) -> f64 {
    rate.map_or(tick, |r| 1.0 / r)
}

/// Ticks without a new sample after which the sample at hand is stale:
/// [`limits::STALE_PERIODS`] expected periods, in whole ticks (at least one).
pub(super) fn stale_ticks(rate: Option<f64>, tick: f64) -> u64 {
    ((limits::STALE_PERIODS * period(rate, tick) / tick - 1e-9).ceil() as u64).max(1)
}

/// `safety.max_sample_age` in seconds: as written, checked against its
/// range and against the declared rate (no shorter than one period, which
/// would trip between two healthy states); left out, 0.01 s or
/// [`limits::STALE_PERIODS`] periods of the rate when that is longer.
pub(super) fn max_sample_age(
    raw: &RawConfig,
    rate: Option<f64>,
    tick: f64,
) -> Result<f64, ConfigError> {
    let Some(age) = raw.safety.max_sample_age else {
        let default = rate.map_or(DEFAULT_AGE, |r| DEFAULT_AGE.max(limits::STALE_PERIODS / r));
        return s::MAX_SAMPLE_AGE.check_ticks(default.min(limits::MAX_SAFETY_TIME), tick);
    };
    let age = s::MAX_SAMPLE_AGE.check_ticks(age, tick)?;
    if let Some(r) = rate
        && age < 1.0 / r
    {
        return Err(invalid(
            s::MAX_SAMPLE_AGE.name,
            seconds(age),
            format!(
                "shorter than one period of {} = {r} Hz ({}): every gap between two states would trip the safe state; leave the key out for {}",
                rate_key(raw),
                seconds(1.0 / r),
                seconds(DEFAULT_AGE.max(limits::STALE_PERIODS / r)),
            ),
        ));
    }
    Ok(age)
}

/// `safety.max_sample_age` left out, without a declared rate (or with a
/// fast one): ten ticks of the default 1 ms tick.
const DEFAULT_AGE: f64 = 0.01;
