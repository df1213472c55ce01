//! rhcd — receding-horizon control with non-zero computation time.
//!
//! Implements Gholami, Gordon & Rabbath: predict the state one sampling period
//! ahead, solve the optimal control problem from the prediction within the
//! deadline `h`, then correct the precomputed input with neighbouring-extremal
//! (NE) gains once the real state is measured. `docs/design.md` gives the
//! method's discrete formulas, the threads and their rules, the deadline
//! ladder (decided in [`control::ladder`]) and the data flow of one interval.
//!
//! The control logic is free of threads and clocks: components are plain
//! structs with step functions ([`control`]), built from a [`config`] by
//! [`assemble`] and run by one of two drivers that mirror each other: [`sim`]
//! deterministically in virtual time, [`rt`] on four threads in wall-clock
//! time. Both score a run the same way ([`score`]) and record the same
//! columns ([`trace`]). [`solve`] runs one cold solve (`rhcd solve`). With an
//! external plant the daemon talks to a robot over the [`link`]; [`robot`] is
//! a simulated robot on its other end (`rhcd plant`). Both keep wall-clock
//! time and place their threads through [`os`].
//!
//! # A model of your own
//!
//! A robot is one type implementing [`model::ModelSpec`]: its vector field
//! written once over a generic scalar (rhcd differentiates it exactly with
//! dual numbers), an output that the cost weighs, and the equilibrium that
//! holds a set point. Chained onto the built-in models it runs every command
//! (`docs/own-model.md` has the whole story). Here a cart on a rail, pushed
//! by a force, is planned from 1 m away back to the origin:
//!
//! ```
//! use nalgebra::{SVector, Vector2, Vector4};
//! use rhcd::assemble::{Builtin, Models};
//! use rhcd::config::{raw::Overrides, Config};
//! use rhcd::model::{ModelSpec, Parameter, Scalar, Var};
//!
//! /// A cart of mass m: ṗ = v, v̇ = F / m.
//! #[derive(Clone, Debug)]
//! struct Cart {
//!     mass: f64,
//! }
//!
//! const STATES: [Var; 2] = [Var::new("p", "m"), Var::new("v", "m/s")];
//!
//! impl ModelSpec<2, 1, 2> for Cart {
//!     const KIND: &'static str = "cart";
//!     const SUMMARY: &'static str = "a cart on a rail, pushed by a force";
//!     const STATES: [Var; 2] = STATES;
//!     const INPUTS: [Var; 1] = [Var::new("F", "N")];
//!     const OUTPUTS: [Var; 2] = STATES;
//!     const PARAMETERS: &'static [Parameter] = &[Parameter {
//!         name: "mass",
//!         default: 2.0,
//!         unit: "kg",
//!         meaning: "mass m",
//!         range: (0.01, 1000.0),
//!     }];
//!     const SETPOINT: &'static [Var] = &[Var::new("p", "m")];
//!     const DISTURBED: &'static [usize] = &[1];
//!
//!     fn new(p: &[f64]) -> Result<Self, String> {
//!         if p[0] > 0.0 { Ok(Self { mass: p[0] }) } else { Err("must be positive".into()) }
//!     }
//!     fn f<S: Scalar>(&self, x: &SVector<S, 2>, u: &SVector<S, 1>) -> SVector<S, 2> {
//!         SVector::from([x[1], u[0] * (1.0 / self.mass)])
//!     }
//!     fn output<S: Scalar>(&self, x: &SVector<S, 2>) -> SVector<S, 2> {
//!         *x
//!     }
//!     /// At rest at the set point, with no force.
//!     fn equilibrium(&self, r: &Vector2<f64>) -> SVector<f64, 2> {
//!         SVector::from([r[0], 0.0])
//!     }
//!     /// Where the record and the link show the cart: on the x axis.
//!     fn point(&self, x: &SVector<f64, 2>) -> Vector4<f64> {
//!         Vector4::new(x[0], x[1], 0.0, 0.0)
//!     }
//! }
//!
//! let models = Builtin.with::<Cart, 2, 1, 2>();
//! models.register(); // makes `kind = "cart"` known to the config
//! let cfg = Config::parse(
//!     r#"
//!     [model]
//!     kind = "cart"
//!     [plant]
//!     kind = "cart"
//!     initial_state = [1.0, 0.0]
//!     [ocp]
//!     horizon = 2.0
//!     step = 0.05
//!     q = [10.0, 1.0]
//!     r = [0.1]
//!     [ocp.terminal]
//!     kind = "lqr" # the cost-to-go of the LQR law of the linearization at rest
//!     [control]
//!     strategy = "modified" # the paper's: plan from the prediction, correct with NE gains
//!     sampling_period = 0.05
//!     input_min = [-5.0]
//!     input_max = [5.0]
//!     "#,
//!     "the example",
//!     &Overrides::default(),
//! )?;
//! let plan = rhcd::solve::run_with(&models, &cfg)?;
//! assert!(plan.converged);
//! // 1 m to the right of its goal and at rest, the cart first pushes left as
//! // hard as the bound allows.
//! assert_eq!(plan.u0, vec![-5.0]);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Glossary
//!
//! Each word (tick, grid step, interval, plan, ladder, cold solve, …) names
//! one thing throughout the crate; the one glossary is in `docs/design.md`,
//! section "Glossary", with where each lives in the code.
#![deny(missing_docs)]

pub mod assemble;
pub mod cli;
pub mod config;
pub mod control;
pub mod csv;
pub mod link;
pub mod model;
pub mod ne;
pub mod ocp;
pub mod os;
pub mod plant;
pub mod report;
pub mod rng;
pub mod robot;
pub mod ros2;
pub mod rt;
pub mod score;
pub mod service;
pub mod sim;
pub mod solve;
pub mod trace;

/// The linear algebra a model is written in ([`model::ModelSpec`] takes and
/// returns its `SVector`s): a model's crate uses `rhcd::nalgebra`, so that
/// its vectors are the very types rhcd's are, with no nalgebra version of
/// its own to keep in step.
pub use nalgebra;
