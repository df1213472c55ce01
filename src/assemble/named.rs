//! The controller of a named model (the cart-pole, the kinematic unicycle,
//! or one a user's program registered): planned on directly, RK4 with
//! automatic derivatives, the output cost, DDP; everything else (the
//! terminal cost, the fallback law) designed from the linearization at the
//! set point's equilibrium.

use super::blame::{defaults_hold, parameters_at_fault, plain};
use super::constraints::{Constraints, check_waypoints};
use super::{AssembleError, Parts, PlantParts, ddp_settings, estimator, invalid, loop_config};
use crate::config::{Config, ModelKind, NamedSpec, NamedTerminal};
use crate::control::{Angles, FallbackLaw, Lift, Optimizer, VectorField};
use crate::model::auto::{jacobians, seeded_jacobian};
use crate::model::{Auto, Model, ModelSpec};
use crate::ocp::terminal::{self, TerminalError};
use crate::ocp::{
    ColdStarts, DdpSettings, DdpSolver, ModelCost, Problem, Rk4, TailPolicy, TerminalWeight,
};
use crate::plant::{NamedPlant, Plant};
use nalgebra::{DMatrix, SMatrix, SVector, Vector2};
use std::sync::Arc;

/// The OCP of a named model, relative to the set point's equilibrium.
pub type NamedProblem<M, const NX: usize, const NU: usize, const NY: usize> =
    Problem<Rk4<Auto<M, NX, NY>>, ModelCost<M, NX, NU, NY>, NX, NU>;

/// The named model's section of `cfg`.
pub fn spec(cfg: &Config) -> &NamedSpec {
    match &cfg.model {
        ModelKind::Named(spec) => spec,
        _ => unreachable!("dispatched on a named model"),
    }
}

/// A static matrix from a validated one of the same size.
pub(super) fn fixed<const R: usize, const C: usize>(m: &DMatrix<f64>) -> SMatrix<f64, R, C> {
    assert_eq!(
        m.shape(),
        (R, C),
        "validated against the model's dimensions"
    );
    SMatrix::from_iterator(m.iter().copied())
}

/// The model with `values` (validated: the model takes them).
fn model<M: ModelSpec<NX, NU, NY>, const NX: usize, const NU: usize, const NY: usize>(
    values: &[f64],
) -> M {
    M::new(values).expect("validated: the model takes its parameters")
}

/// The set point's state at rest, from a set point in output coordinates.
fn lift<M: ModelSpec<NX, NU, NY>, const NX: usize, const NU: usize, const NY: usize>(
    m: M,
) -> Lift<NX> {
    Arc::new(move |p| m.equilibrium(&Vector2::new(p[0], p[2])))
}

/// What the linearization at the first set point's equilibrium gives: the
/// terminal weight and the fallback law.
struct Design<const NX: usize, const NU: usize, const NY: usize> {
    terminal: TerminalWeight<NX, NY>,
    fallback: FallbackLaw<NX, NU>,
}

fn design<M: ModelSpec<NX, NU, NY>, const NX: usize, const NU: usize, const NY: usize>(
    m: &M,
    ns: &NamedSpec,
    setpoint: &Vector2<f64>,
    x_ref: &SVector<f64, NX>,
) -> Result<Design<NX, NU, NY>, AssembleError> {
    let u_ref = m.equilibrium_input(x_ref);
    let (_, a, b) = jacobians(m, x_ref, &u_ref);
    let (_, c) = seeded_jacobian(|x| m.output(&x), x_ref);
    let q: SMatrix<f64, NY, NY> = fixed(&ns.q);
    let r: SMatrix<f64, NU, NU> = fixed(&ns.r);
    let q_x = c.tr_mul(&(q * c));
    let not_stabilizable = |what: &str, e: TerminalError| {
        if defaults_hold::<M, NX, NU, NY>(ns, setpoint) {
            return parameters_at_fault::<M, NX, NU, NY>(ns, what, &e);
        }
        invalid(
            "ocp.q",
            plain(&ns.q),
            format!(
                "no LQR stabilizes the linearization of {} at the set point's equilibrium with these weights ({e}), so its {what} cannot be designed; weigh every output it must hold (a 0 in ocp.q leaves that motion free), or, for a model no LQR holds at rest (a car, any nonholonomic base), give it its own fallback law (ModelSpec::terminal_law, docs/own-model.md) and ocp.terminal.kind = \"matrix\"",
                M::KIND
            ),
        )
    };
    let own_law = m.terminal_law(x_ref, x_ref).is_some();
    let terminal = match &ns.terminal {
        NamedTerminal::Matrix(p) => TerminalWeight::Output(fixed(p)),
        NamedTerminal::Lqr => TerminalWeight::State(
            terminal::care(&a, &b, &q_x, &r)
                .map_err(|e| not_stabilizable("LQR terminal cost", e))?,
        ),
        NamedTerminal::ChenAllgower { kappa } => TerminalWeight::State(
            terminal::chen_allgower(&a, &b, &q_x, &r, *kappa).map_err(|e| match e {
                TerminalError::KappaOutOfRange { bound, .. } => invalid(
                    "ocp.terminal.kappa",
                    kappa,
                    format!("out of range: need 0 <= kappa < -max Re eig(A - BK) = {bound:.6}"),
                ),
                e => not_stabilizable("Chen-Allgöwer terminal cost", e),
            })?,
        ),
    };
    let fallback: FallbackLaw<NX, NU> = if own_law {
        let m = m.clone();
        Arc::new(move |x, r| m.terminal_law(x, r).unwrap_or_else(SVector::zeros))
    } else {
        let k = terminal::lqr_gain(
            &b,
            &r,
            &terminal::care(&a, &b, &q_x, &r)
                .map_err(|e| not_stabilizable("LQR fallback law", e))?,
        );
        let m = m.clone();
        Arc::new(move |x, r| m.equilibrium_input(r) - k * (x - r))
    };
    Ok(Design { terminal, fallback })
}

/// The plant of a named model: its vector field with the plant's parameters.
pub fn plant<M: ModelSpec<NX, NU, NY>, const NX: usize, const NU: usize, const NY: usize>(
    cfg: &Config,
) -> Box<dyn Plant<NX, NU> + Send> {
    let ns = spec(cfg);
    let x0 = SVector::from_iterator(ns.initial_state.iter().copied());
    Box::new(NamedPlant::<M, NX, NY>::new(
        model(&ns.plant),
        x0,
        cfg.disturbance,
        cfg.plant.substeps,
    ))
}

/// A named model's plant alone, measured in the model's own coordinates.
pub fn plant_parts<M: ModelSpec<NX, NU, NY>, const NX: usize, const NU: usize, const NY: usize>(
    cfg: &Config,
) -> PlantParts<NX, NU> {
    PlantParts {
        plant: plant::<M, NX, NU, NY>(cfg),
        state_names: M::STATES.map(|v| v.name),
        input_names: M::INPUTS.map(|v| v.name),
    }
}

/// A named model's controller and plant.
pub fn parts<M: ModelSpec<NX, NU, NY>, const NX: usize, const NU: usize, const NY: usize>(
    cfg: &Config,
) -> Result<Parts<NX, NU>, AssembleError> {
    let ns = spec(cfg);
    let m: M = model(&ns.model);
    let lift = lift(m.clone());
    let first = cfg.reference.at(0.0);
    let x_ref = lift(&first);
    let u_ref = m.equilibrium_input(&x_ref);
    let design = design(&m, ns, &Vector2::new(first[0], first[2]), &x_ref)?;
    let constraints = Constraints::holding(cfg, &u_ref)?.declared_by(cfg, &m);
    let angles = Angles(M::ANGLES);
    let f: VectorField<NX, NU> = {
        let m = m.clone();
        Arc::new(move |x, u| m.f(x, u))
    };
    let slopes = {
        let auto = Auto::new(m.clone());
        (auto.f_x(&x_ref, &u_ref), auto.f_u(&x_ref, &u_ref))
    };
    let names = M::STATES.map(|v| v.name);
    let estimator = estimator::estimator(cfg, &names, M::DISTURBED, slopes)?;
    let loop_config = loop_config(
        cfg,
        (design.fallback.clone(), f),
        lift.clone(),
        &constraints,
        (angles, estimator),
    );
    let (step, steps) = (cfg.grid.grid_step, cfg.grid.steps);
    let (q, r): (SMatrix<f64, NY, NY>, SMatrix<f64, NU, NU>) = (fixed(&ns.q), fixed(&ns.r));
    let cost = ModelCost::new(m.clone(), q, r, design.terminal, step, &x_ref);
    let mut dynamics = Rk4::new(Auto::new(m.clone()), step);
    dynamics.model.set_origin(&x_ref);
    let problem: NamedProblem<M, NX, NU, NY> =
        constraints.on(Problem::new(dynamics, cost, steps), &x_ref);
    // Warm starts end with the fallback law, in the solver's coordinates.
    let law = design.fallback.clone();
    let tail: TailPolicy<NX, NU> = Arc::new(move |x| law(&(x + x_ref), &x_ref));
    // Cold solves also start from rest at the equilibrium input: the fallback
    // law linearized at the set point may diverge from far away.
    let rest: TailPolicy<NX, NU> = Arc::new(move |_| u_ref);
    let settings = DdpSettings {
        gauss_newton: true,
        refine: true,
        cold: if M::BOTH_COLD_STARTS {
            ColdStarts::TailAndHeld
        } else {
            ColdStarts::Tail
        },
        ..ddp_settings(cfg)
    };
    let solver = DdpSolver::new(steps, step, settings)
        .with_tail(tail)
        .with_starts(vec![rest])
        .with_held_start(u_ref);
    let planner = Optimizer::new(
        Auto::<M, NX, NY>::new(m.clone()),
        problem,
        solver,
        loop_config.clone(),
        cfg.control.strategy,
    );
    check_waypoints(&planner, cfg)?;
    Ok(Parts {
        planner: Box::new(planner),
        loop_config,
        plant: plant::<M, NX, NU, NY>(cfg),
        cost: Arc::new(move |x, p, u| {
            let x_ref = lift(p);
            let e = m.output(&angles.nearest(x, &x_ref)) - m.output(&x_ref);
            let du = u - m.equilibrium_input(&x_ref);
            e.dot(&(q * e)) + du.dot(&(r * du))
        }),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::raw::Overrides;
    use crate::model::{CartPole, KinematicUnicycle, rk4_step};

    fn config(name: &str, replace: &[(&str, &str)]) -> Config {
        let mut text = crate::config::shipped::get(name)
            .expect("a shipped config")
            .text
            .to_string();
        for (from, to) in replace {
            assert!(text.contains(from), "{name} has no {from:?}");
            text = text.replace(from, to);
        }
        Config::parse(&text, name, &Overrides::default()).unwrap()
    }

    /// `law` alone, held for each 1 ms tick, on the model itself from `x0`
    /// for `seconds`, inputs clamped to `bound`: the final state.
    fn closed_loop<M: ModelSpec<NX, NU, NY>, const NX: usize, const NU: usize, const NY: usize>(
        m: &M,
        law: &FallbackLaw<NX, NU>,
        x_ref: SVector<f64, NX>,
        x0: SVector<f64, NX>,
        seconds: f64,
        bound: f64,
    ) -> SVector<f64, NX> {
        let mut x = x0;
        for _ in 0..(seconds * 1000.0) as usize {
            let u = law(&x, &x_ref).map(|v| v.clamp(-bound, bound));
            x = rk4_step(|_, x| m.f(x, &u), 0.0, &x, 1e-3);
        }
        x
    }

    /// The LQR of the linearization at the upright equilibrium catches the
    /// pole from 0.2 rad and brings the cart to its set point: the fallback
    /// law is a stabilizing design, not just a formula.
    #[test]
    fn the_lqr_fallback_law_balances_the_cart_pole() {
        let cfg = config("cartpole", &[]);
        let parts = parts::<CartPole, 4, 1, 4>(&cfg).unwrap();
        let x_ref = SVector::from([0.5, 0.0, 0.0, 0.0]);
        let x0 = SVector::from([0.0, 0.2, 0.0, 0.0]);
        let x = closed_loop(
            &CartPole::default(),
            &parts.loop_config.fallback,
            x_ref,
            x0,
            6.0,
            80.0,
        );
        assert!((x - x_ref).amax() < 1e-3, "after 6 s: {x}");
    }

    /// The kinematic unicycle's own law steers the point ahead onto the set
    /// point from behind and to the side.
    #[test]
    fn the_kinematic_unicycles_own_law_steers_its_point_home() {
        let cfg = config("kinematic_unicycle", &[]);
        let m = KinematicUnicycle {
            la: 0.25,
            law_gain: 1.0,
        };
        let parts = parts::<KinematicUnicycle, 3, 2, 2>(&cfg).unwrap();
        let x_ref = m.equilibrium(&Vector2::new(1.0, 1.0));
        let x = closed_loop(
            &m,
            &parts.loop_config.fallback,
            x_ref,
            SVector::from([-2.0, 0.0, 2.5]),
            10.0,
            10.0,
        );
        let miss = (m.output(&x) - Vector2::new(1.0, 1.0)).norm();
        assert!(miss < 1e-3, "the point is {miss} m from the set point");
    }

    /// A κ beyond the LQR closed loop's decay rate is refused, naming the
    /// key; one within it is designed.
    #[test]
    fn designs_the_linearization_cannot_give_are_refused_naming_the_key() {
        let cfg = config(
            "cartpole",
            &[
                ("kind = \"matrix\"", "kind = \"chen_allgower\""),
                ("p = [1e3, 1e3, 1e-2, 1e-2]", "kappa = 1000.0"),
            ],
        );
        let e = parts::<CartPole, 4, 1, 4>(&cfg).err().unwrap().to_string();
        assert!(
            e.starts_with("ocp.terminal.kappa = 1000: out of range"),
            "{e}"
        );
        let cfg = config(
            "cartpole",
            &[
                ("kind = \"matrix\"", "kind = \"chen_allgower\""),
                ("p = [1e3, 1e3, 1e-2, 1e-2]", "kappa = 0.5"),
            ],
        );
        let parts = parts::<CartPole, 4, 1, 4>(&cfg).unwrap();
        assert!(matches!(
            parts.planner.loop_config().bounds,
            Some(b) if b.hi[0] == 80.0
        ));
    }

    /// A cart whose position is not weighed cannot be held by an LQR (the
    /// double integrator of its position is left free): refused in one
    /// line naming Q in plain numbers, what failed and what to do.
    #[test]
    fn an_lqr_the_weights_cannot_give_is_refused_in_one_plain_line() {
        let free = "q = [0.0, 1e3, 1e-2, 1e-2]";
        let cfg = config("cartpole", &[("q = [1e3, 1e3, 1e-2, 1e-2]", free)]);
        let e = parts::<CartPole, 4, 1, 4>(&cfg).err().unwrap().to_string();
        assert_eq!(e.lines().count(), 1, "{e}");
        assert!(
            e.starts_with(
                "ocp.q = [0, 1000, 0.01, 0.01]: no LQR stabilizes the linearization of cartpole"
            ),
            "{e}"
        );
        for said in [
            "so its LQR fallback law cannot be designed",
            "ModelSpec::terminal_law, docs/own-model.md",
        ] {
            assert!(e.contains(said), "{said:?} missing: {e}");
        }
        assert!(!e.contains('│'), "{e}");
        let rows = DMatrix::from_row_slice(2, 2, &[1.0, 0.5, 0.5, 2.0]);
        assert_eq!(plain(&rows), "[[1, 0.5], [0.5, 2]]");
    }

    /// Parameters that leave no LQR (a cart of 1e-300 kg, which a model
    /// declaring no narrow range of its own lets through validation) are
    /// blamed, naming them, when the same weights give an LQR with the
    /// model's declared defaults: ocp.q is not what is wrong.
    #[test]
    fn an_lqr_the_parameters_break_is_blamed_on_them_not_on_the_weights() {
        let mut cfg = config("cartpole", &[]);
        let ModelKind::Named(ns) = &mut cfg.model else {
            unreachable!("the cart-pole is a named model")
        };
        ns.model[0] = 1e-300;
        let e = parts::<CartPole, 4, 1, 4>(&cfg).err().unwrap();
        assert!(e.config().is_some(), "a config error: exit 78");
        let e = e.to_string();
        assert!(
            e.starts_with(
                "model = { cart_mass = 1.00000e-300 }: no LQR stabilizes the linearization of cartpole at the set point's equilibrium with these parameters"
            ),
            "{e}"
        );
        assert!(e.contains("the parameters are at fault"), "{e}");
        assert!(!e.contains("ocp.q ="), "{e}");
    }
}
