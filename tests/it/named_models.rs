//! The kinematic unicycle, a mobile base commanded by (v, ω) as a ROS
//! Twist drives one, through the whole pipeline: config/kinematic_unicycle.toml.

use crate::common::load;
use rhcd::sim::{self, SimOptions};

#[test]
fn the_kinematic_unicycles_point_visits_both_set_points_within_its_bounds() {
    let _lock = crate::daemon::RT_LOCK.lock();
    let cfg = load("config/kinematic_unicycle.toml");
    let run = sim::run(&cfg, &SimOptions::default()).unwrap();
    let t = &run.trace;
    assert_eq!(&t.names()[..6], ["t", "x", "y", "theta", "v", "omega"]);
    let la = 0.25;
    // The point ahead of the axle at the end of each 6 s dwell, against
    // the waypoints (1, 1) and (-1, 0.5).
    for (tick, (px, py)) in [(5_999, (1.0, 1.0)), (11_999, (-1.0, 0.5))] {
        let r = t.row(tick);
        let (x, y) = (r[1] + la * r[3].cos(), r[2] + la * r[3].sin());
        let miss = ((x - px).powi(2) + (y - py).powi(2)).sqrt();
        assert!(
            miss < 0.01,
            "at tick {tick} the point is {miss} m from ({px}, {py})"
        );
    }
    // Every command within |v| <= 1 m/s and |omega| <= 2 rad/s, and the
    // bounds were used (the first leg is 3 m long).
    let v_max = (0..t.len()).map(|i| t.row(i)[4].abs()).fold(0.0, f64::max);
    let w_max = (0..t.len()).map(|i| t.row(i)[5].abs()).fold(0.0, f64::max);
    assert!(
        v_max <= 1.0 + 1e-12 && w_max <= 2.0 + 1e-12,
        "{v_max} {w_max}"
    );
    assert!(v_max > 0.99, "{v_max}");
    assert_eq!(run.optimizer_failures, 0);
}
