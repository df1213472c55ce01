//! The controller of a named model (the cart-pole, the kinematic unicycle,
//! or one a user's program registered): planned on directly, RK4 with
//! automatic derivatives, the output cost, DDP; everything else (the
//! terminal cost, the fallback law) designed from the linearization at the
//! set point's equilibrium.

use super::{AssembleError, Parts, PlantParts, ddp_settings, loop_config};
use crate::config::{Config, ConfigError, ModelKind, NamedSpec, NamedTerminal};
use crate::control::{FallbackLaw, Lift, Optimizer};
use crate::model::auto::{jacobians, seeded_jacobian};
use crate::model::{Auto, Model, ModelSpec};
use crate::ocp::terminal::{self, TerminalError};
use crate::ocp::{DdpSettings, DdpSolver, InputBounds, ModelCost, Problem, Rk4, TailPolicy, TerminalWeight};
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

fn invalid(key: &str, value: impl ToString, reason: impl ToString) -> AssembleError {
    AssembleError::Config(ConfigError::Invalid {
        key: key.into(),
        value: value.to_string(),
        reason: reason.to_string(),
    })
}

/// A static matrix from a validated one of the same size.
fn fixed<const R: usize, const C: usize>(m: &DMatrix<f64>) -> SMatrix<f64, R, C> {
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
    x_ref: &SVector<f64, NX>,
) -> Result<Design<NX, NU, NY>, AssembleError> {
    let u_ref = m.equilibrium_input(x_ref);
    let (_, a, b) = jacobians(m, x_ref, &u_ref);
    let (_, c) = seeded_jacobian(|x| m.output(&x), x_ref);
    let q: SMatrix<f64, NY, NY> = fixed(&ns.q);
    let r: SMatrix<f64, NU, NU> = fixed(&ns.r);
    let q_x = c.tr_mul(&(q * c));
    let not_stabilizable = |e: TerminalError| {
        invalid(
            "ocp.q",
            crate::config::echo(format!("{}", ns.q).replace('\n', " ")),
            format!(
                "the linearization of {} at the set point's equilibrium admits no LQR with these weights ({e})",
                M::KIND
            ),
        )
    };
    let own_law = m.terminal_law(x_ref, x_ref).is_some();
    let terminal = match &ns.terminal {
        NamedTerminal::Matrix(p) => TerminalWeight::Output(fixed(p)),
        NamedTerminal::Lqr => {
            TerminalWeight::State(terminal::care(&a, &b, &q_x, &r).map_err(not_stabilizable)?)
        }
        NamedTerminal::ChenAllgower { kappa } => TerminalWeight::State(
            terminal::chen_allgower(&a, &b, &q_x, &r, *kappa).map_err(|e| match e {
                TerminalError::KappaOutOfRange { bound, .. } => invalid(
                    "ocp.terminal.kappa",
                    kappa,
                    format!("out of range: need 0 <= kappa < -max Re eig(A - BK) = {bound:.6}"),
                ),
                e => not_stabilizable(e),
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
            &terminal::care(&a, &b, &q_x, &r).map_err(not_stabilizable)?,
        );
        let m = m.clone();
        Arc::new(move |x, r| m.equilibrium_input(r) - k * (x - r))
    };
    Ok(Design { terminal, fallback })
}

/// U of a named model, which must hold the equilibrium input.
fn bounds<const NU: usize>(
    ns: &NamedSpec,
    u_ref: &SVector<f64, NU>,
) -> Result<Option<InputBounds<NU>>, AssembleError> {
    let Some((lo, hi)) = &ns.bounds else {
        return Ok(None);
    };
    let b = InputBounds {
        lo: SVector::from_iterator(lo.iter().copied()),
        hi: SVector::from_iterator(hi.iter().copied()),
    };
    if !b.contains(u_ref, 0.0) {
        return Err(invalid(
            "control.input_min",
            format!("{lo:?}"),
            format!(
                "U must contain the set point's equilibrium input {:?} (with control.input_max = {hi:?})",
                u_ref.as_slice()
            ),
        ));
    }
    Ok(Some(b))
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
    let x_ref = lift(&cfg.reference.at(0.0));
    let u_ref = m.equilibrium_input(&x_ref);
    let design = design(&m, ns, &x_ref)?;
    let bounds = bounds(ns, &u_ref)?;
    let loop_config = loop_config(cfg, design.fallback.clone(), lift.clone(), bounds);
    let (step, steps) = (cfg.grid.grid_step, cfg.grid.steps);
    let (q, r): (SMatrix<f64, NY, NY>, SMatrix<f64, NU, NU>) = (fixed(&ns.q), fixed(&ns.r));
    let cost = ModelCost::new(m.clone(), q, r, design.terminal, step, &x_ref);
    let mut dynamics = Rk4::new(Auto::new(m.clone()), step);
    dynamics.model.set_origin(&x_ref);
    let problem: NamedProblem<M, NX, NU, NY> =
        Problem::new(dynamics, cost, steps).with_bounds(bounds);
    // Warm starts end with the fallback law, in the solver's coordinates.
    let law = design.fallback.clone();
    let tail: TailPolicy<NX, NU> = Arc::new(move |x| law(&(x + x_ref), &x_ref));
    // Cold solves also start from rest at the equilibrium input: the fallback
    // law linearized at the set point may diverge from far away.
    let rest: TailPolicy<NX, NU> = Arc::new(move |_| u_ref);
    let settings = DdpSettings {
        gauss_newton: true,
        refine: true,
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
    Ok(Parts {
        planner: Box::new(planner),
        loop_config,
        plant: plant::<M, NX, NU, NY>(cfg),
        cost: Arc::new(move |x, p, u| {
            let x_ref = lift(p);
            let e = m.output(x) - m.output(&x_ref);
            let du = u - m.equilibrium_input(&x_ref);
            e.dot(&(q * e)) + du.dot(&(r * du))
        }),
    })
}

#[cfg(test)]
mod scratch {
    use super::*;
    use crate::config::{NamedSpec, NamedTerminal, PlantKind};
    use crate::model::registry;

    pub(crate) fn cartpole_cfg() -> Config {
        let text = "[plant]\nkind = \"double_integrator\"\ninitial_state = [0.0, 0.0, 0.0, 0.0]\n[ocp]\nhorizon = 0.8\nstep = 0.02\nq = [1.0, 1.0, 1.0, 1.0]\nr = [1.0, 1.0]\n[ocp.terminal]\nkind = \"care\"\n[control]\nstrategy = \"modified\"\nsampling_period = 0.02\ntick = 0.001\n[simulation]\nduration = 2.0\n";
        let mut cfg = Config::parse(text, "t", &Default::default()).unwrap();
        let q = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1e3, 1e3, 1e-2, 1e-2]));
        cfg.model = ModelKind::Named(Box::new(NamedSpec {
            info: registry::lookup("cartpole").unwrap(),
            model: vec![1.0, 0.1, 0.8, 9.81],
            plant: vec![1.0, 0.1, 0.8, 9.81],
            initial_state: vec![0.0, std::f64::consts::PI, 0.0, 0.0],
            q: q.clone(),
            r: DMatrix::from_element(1, 1, 1e-2),
            terminal: NamedTerminal::Matrix(q),
            bounds: Some((vec![-80.0], vec![80.0])),
        }));
        cfg.plant.kind = PlantKind::Named;
        cfg
    }

    #[test]
    fn scratch_cartpole() {
        let mut cfg = cartpole_cfg();
        if std::env::var("HEAVY").is_ok() {
            if let ModelKind::Named(ns) = &mut cfg.model {
                ns.plant[0] = 1.1;
            }
        }
        let t = std::time::Instant::now();
        let s = crate::solve::run(&cfg).unwrap();
        eprintln!(
            "cold solve: cost {} it {} conv {} kkt {:?} in {:?}",
            s.cost,
            s.iterations,
            s.converged,
            s.kkt,
            t.elapsed()
        );
        for strategy in [
            crate::control::Strategy::Ideal,
            crate::control::Strategy::Unmodified,
            crate::control::Strategy::Modified,
            crate::control::Strategy::Feedback,
        ] {
            let mut trace = crate::trace::Trace::expecting(2001);
            let t = std::time::Instant::now();
            let r = crate::sim::run_into(
                &cfg.with_strategy(strategy),
                &Default::default(),
                &mut trace,
            )
            .unwrap();
            // sampled cost at 0.02 s
            let q = [1e3, 1e3, 1e-2, 1e-2];
            let mut c = 0.0;
            for k in 0..100 {
                let row = trace.row(k * 20);
                let x = &row[1..5];
                let u = row[5];
                let xq: f64 = (0..4).map(|i| q[i] * x[i] * x[i]).sum();
                c += 0.02 * (xq + 1e-2 * u * u);
            }
            let xf: Vec<f64> = r.final_state.iter().map(|(_, v)| *v).collect();
            c += (0..4).map(|i| q[i] * xf[i] * xf[i]).sum::<f64>();
            let last: f64 = (1500..trace.len())
                .map(|i| trace.row(i)[2].abs())
                .fold(0.0, f64::max);
            eprintln!("names {:?}", &trace.names()[..7]);
            eprintln!(
                "{strategy:?}: sampled cost {c:.3}, sim cost {:.3}, max|theta| last 0.5 s {last:.4}, final {:?}, failures {} in {:?}",
                r.cost,
                r.final_state,
                r.optimizer_failures,
                t.elapsed()
            );
        }
    }
}
#[cfg(test)]
mod scratch2 {
    #[test]
    fn scratch_warm() {
        use crate::model::{Auto, CartPole};
        use crate::ocp::*;
        use nalgebra::{SMatrix, SVector};
        let q = SMatrix::<f64, 4, 4>::from_diagonal(&SVector::from([1e3, 1e3, 1e-2, 1e-2]));
        let r = SMatrix::<f64, 1, 1>::new(1e-2);
        let cost = ModelCost::new(CartPole::default(), q, r, TerminalWeight::Output(q), 0.02, &SVector::zeros());
        let bounds = InputBounds { lo: SVector::from([-80.0]), hi: SVector::from([80.0]) };
        let prob = Problem::new(Rk4::new(Auto::<CartPole, 4, 4>::new(CartPole::default()), 0.02), cost, 40).with_bounds(Some(bounds));
        let x0 = SVector::from([0.0, std::f64::consts::PI, 0.0, 0.0]);
        let settings = DdpSettings { max_iterations: 200, tolerance: 1e-10, warm_shift: Some(1), gauss_newton: std::env::var("GN").is_ok(), refine: std::env::var("REFINE").is_ok(), ..Default::default() };
        let mut solver = DdpSolver::new(40, 0.02, settings);
        let mut first = Solution::zeros(40, 0.02);
        let rep = solver.solve(&prob, &x0, &mut first, &|| false).unwrap();
        eprintln!("cold {:?} cost {}", rep, first.cost(&prob));
        let x_next = first.x[1] + SVector::from([0.001, -0.01, 0.01, -0.05]);
        let mut out = first.clone();
        for it in [1, 2, 3, 5, 8, 12, 20, 50, 200] {
            let mut s2 = solver.clone();
            s2.settings_mut().max_iterations = it;
            let mut o = first.clone();
            let t = std::time::Instant::now();
            let rep = s2.solve(&prob, &x_next, &mut o, &|| false).unwrap();
            eprintln!("warm {it}: {:?} in {:?} cost {:.12}", rep.kkt, t.elapsed(), o.cost(&prob));
            out = o;
        }
        let u: Vec<f64> = out.u.iter().map(|u| u[0]).collect();
        eprintln!("u {:?}", &u[..12]);
    }
}
