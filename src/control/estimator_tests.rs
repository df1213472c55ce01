//! The observer's formulas against what they are derived from.

use super::*;
use crate::model::{DoubleIntegrator, Model, rk4_step};
use nalgebra::{Matrix4, Vector2, Vector4};

/// Γ(Δt) against the integral it stands for, by the midpoint rule on a
/// fine grid of e^{Aτ} (nalgebra's exp), for an A with no zero rows.
#[test]
fn gamma_is_the_integral_of_the_matrix_exponential() {
    let a = Matrix4::new(
        0.0, 1.0, 0.0, 0.0, -2.0, -0.3, 0.5, 0.0, 0.0, 0.0, 0.0, 1.0, 0.4, 0.0, -1.5, -0.2,
    );
    let design = ObserverDesign::new(&[1, 3], a, 0.2);
    let dt = 0.05;
    let n = 4000;
    let h = dt / n as f64;
    let mut integral = Matrix4::zeros();
    for k in 0..n {
        integral += (a * ((k as f64 + 0.5) * h)).exp() * h;
    }
    let gamma = design.gamma(dt);
    // The midpoint rule's error is h²/24 |A² e^{Aτ}| Δt, below 1e-12 here.
    assert!(
        (gamma - integral).amax() < 1e-11,
        "{}",
        (gamma - integral).amax()
    );
}

/// On the double integrator (whose RK4 step with a held input is exact),
/// a constant push is learnt with the error shrinking by e^{−Δt/τ} a
/// sample, to the true push: the observer's error dynamics.
#[test]
fn the_estimate_of_a_constant_push_converges_at_the_time_constant() {
    let m = DoubleIntegrator;
    let tau = 0.2;
    let a = m.f_x(&Vector4::zeros(), &Vector2::zeros());
    let mut obs = Observer::of(&Estimator::Disturbance(ObserverDesign::new(
        &[1, 3],
        a,
        tau,
    )))
    .expect("an observer");
    let push = Vector4::new(0.0, 0.2, 0.0, -0.1);
    let dt = 0.02;
    let mut x = Vector4::new(1.0, 0.5, -2.0, 0.0);
    for k in 1..=100 {
        let u = Vector2::new((k as f64 * 0.3).sin(), 0.7);
        let truth = rk4_step(|_, x| m.f(x, &u) + push, 0.0, &x, dt);
        let d = obs.estimate();
        let predicted = rk4_step(|_, x| m.f(x, &u) + d, 0.0, &x, dt);
        obs.innovate(&(truth - predicted), dt);
        x = truth;
        let expected = push * (-(k as f64) * dt / tau).exp();
        assert!(
            (push - obs.estimate() - expected).amax() < 1e-12,
            "sample {k}: error {} against {}",
            push - obs.estimate(),
            expected
        );
    }
    // 2 s = 10 τ: within e^{−10} of the push.
    assert!((obs.estimate() - push).amax() < 0.2 * 5e-5);
    assert_eq!(obs.stats().innovations, 100);
    assert_eq!(obs.stats().disturbance[1], obs.estimate()[3]);
}

/// Samples spaced unevenly learn the same curve in time: α follows Δt.
#[test]
fn uneven_samples_learn_at_the_same_rate_in_time() {
    let design = ObserverDesign::new(&[1], Matrix4::zeros(), 0.5);
    let d = 1.0;
    let mut est = 0.0;
    let mut t = 0.0;
    for dt in [0.01, 0.05, 0.002, 0.3, 0.1, 0.037] {
        // Γ = Δt on a state with no dynamics: the innovation is Δt (d − d̂).
        let e = Vector4::new(0.0, dt * (d - est), 0.0, 0.0);
        est += design.correction(&e, dt)[1];
        t += dt;
    }
    assert!((d - est - (-t / 0.5f64).exp()).abs() < 1e-12);
}

/// The holding input cancels a push the inputs reach, and leaves what they
/// cannot reach (least squares).
#[test]
fn the_holding_input_cancels_what_the_inputs_reach() {
    let b =
        SMatrix::<f64, 5, 2>::from_row_slice(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.25, 0.0, 0.0, 12.5]);
    let push = SVector::<f64, 5>::from([0.0, 0.0, 0.0, 0.2, -0.1]);
    let u = holding_input(&b, &push);
    // By hand: F = −M a = −4 · 0.2, τ = −J α = −0.08 · (−0.1).
    assert!((u - Vector2::new(-0.8, 0.008)).amax() < 1e-15, "{u}");
    // One input cannot hold two pushes: what is left is the part of the
    // push off B's column.
    let b1 = SMatrix::<f64, 2, 1>::new(1.0, 1.0);
    let u1 = holding_input(&b1, &Vector2::new(1.0, -1.0));
    assert_eq!(u1[0], 0.0);
    assert_eq!(holding_input(&b, &SVector::zeros()), Vector2::zeros());
}

/// The fast loop's predictor with samples every 20 ticks of 1 ms: each
/// sample's innovation is taken over the 20 ms since the one before (the
/// ticks between carried by the model with the estimate), so the error
/// shrinks by e^{−0.02/τ} a sample; and a robot held stopped (`learn`
/// false) teaches it nothing.
#[test]
fn the_predictor_learns_over_the_time_between_samples_and_not_when_told_not_to() {
    use super::super::law::VectorField;
    use super::super::predict::Predictor;
    let m = DoubleIntegrator;
    let f: VectorField<4, 2> = std::sync::Arc::new(move |x, u| m.f(x, u));
    let design = ObserverDesign::new(&[1, 3], m.f_x(&Vector4::zeros(), &Vector2::zeros()), 0.1);
    let push = Vector4::new(0.0, -0.3, 0.0, 0.05);
    let run = |learn: bool| {
        let mut p = Predictor::new(
            Some(f.clone()),
            Observer::of(&Estimator::Disturbance(design)),
        );
        let mut x = Vector4::new(0.5, 0.0, -1.0, 0.2);
        let u = Vector2::new(0.1, -0.2);
        for tick in 0..=2000u64 {
            let new_sample = tick % 20 == 0;
            p.at(tick, &x, (new_sample, learn), 1e-3);
            p.applied(&u);
            x = rk4_step(|_, x| m.f(x, &u) + push, 0.0, &x, 1e-3);
        }
        p
    };
    let held = run(false);
    assert_eq!(held.disturbance(), Vector4::zeros());
    assert_eq!(held.observer_stats().innovations, 0);
    let learnt = run(true);
    // 100 innovations (the first sample has none before it), each taking
    // e^{−0.02/0.1} of the error away: e^{−20} of the push is left.
    assert_eq!(learnt.observer_stats().innovations, 100);
    let left = push - learnt.disturbance();
    let expected = push * (-20.0f64).exp();
    assert!(
        (left - expected).amax() < 1e-12,
        "{left} against {expected}"
    );
}
