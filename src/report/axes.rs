//! The ranges of a picture's axes, always finite and of a width its ticks
//! can be computed on: a record's values are within ±[`AXIS_LIMIT`] (the
//! record is refused otherwise, [`super::record`]), and the padding is
//! relative to their magnitude, so that a constant column far from zero
//! (all 1e11) still spans more than the rounding of its own values.

/// Largest magnitude of a value a picture shows: far past any state, input
/// or time of a robot in SI units; beyond it a run has diverged, and an
/// axis of ±1e308 has no ticks to compute (plotters spun on one for good).
pub const AXIS_LIMIT: f64 = 1e12;

/// Lower and upper limits of the finite values, padded by 5 % of their
/// spread, of their magnitude (a millionth) or of 1e-6, whichever is most;
/// (-1, 1) when there are none.
pub fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    match extent(values) {
        Some((lo, hi)) => padded(lo, hi),
        None => (-1.0, 1.0),
    }
}

/// [`range`] of times: from zero when none is negative, as a run starts.
pub fn time_range(t: impl Iterator<Item = f64>) -> (f64, f64) {
    match extent(t) {
        Some((lo, hi)) => {
            let (a, b) = padded(lo, hi);
            (if lo >= 0.0 { a.max(0.0) } else { a }, b)
        }
        None => (0.0, 1.0),
    }
}

/// The smallest and largest of the finite values within ±[`AXIS_LIMIT`].
fn extent(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.abs() <= AXIS_LIMIT)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    (lo <= hi).then_some((lo, hi))
}

fn padded(lo: f64, hi: f64) -> (f64, f64) {
    let magnitude = lo.abs().max(hi.abs());
    let pad = 0.05 * (hi - lo).max(1e-6 * magnitude).max(1e-6);
    (lo - pad, hi + pad)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Finite, increasing, and wider than the rounding at its ends.
    fn drawable((lo, hi): (f64, f64)) -> bool {
        let ulp = |v: f64| (f64::from_bits(v.abs().to_bits() + 1) - v.abs()).abs();
        lo.is_finite() && hi.is_finite() && hi - lo > 1e3 * ulp(lo).max(ulp(hi))
    }

    #[test]
    fn every_axis_is_finite_and_wider_than_its_rounding_whatever_the_values() {
        let hostile: [&[f64]; 9] = [
            &[],
            &[f64::NAN, f64::INFINITY, f64::NEG_INFINITY],
            &[1e308, -1e308],
            &[f64::MAX, 5.0],
            &[1e11; 4],
            &[-1e12, 1e12],
            &[5e-324, 0.0],
            &[7.0],
            &[0.0, f64::NAN, 3.0],
        ];
        for values in hostile {
            let r = range(values.iter().copied());
            assert!(drawable(r), "{values:?} gave {r:?}");
            let t = time_range(values.iter().copied());
            assert!(drawable(t), "{values:?} gave times {t:?}");
        }
        // The values past the limit are not on the axis; the others are.
        let (lo, hi) = range([f64::MAX, 5.0, -3.0].into_iter());
        assert!(lo < -3.0 && hi > 5.0 && hi < 6.0, "{lo} {hi}");
        // 5 % of the spread each side, as before.
        assert_eq!(range([0.0, 10.0].into_iter()), (-0.5, 10.5));
    }

    #[test]
    fn time_starts_at_zero_unless_a_time_is_negative() {
        assert_eq!(time_range([0.0, 10.0].into_iter()), (0.0, 10.5));
        assert_eq!(time_range([-10.0, -5.0].into_iter()), (-10.25, -4.75));
    }
}
