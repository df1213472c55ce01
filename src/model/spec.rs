//! The model interface a user implements in one file.
//!
//! A model is its vector field f(x, u; p), written once over a generic
//! [`Scalar`]; rhcd differentiates it by forward-mode automatic
//! differentiation ([`super::auto`]), so the solver and the NE sweep get
//! exact Jacobians and costate-weighted second derivatives without a line of
//! derivative code. Beside f a model declares what the rest of rhcd shows
//! and configures: its state, input and output names with units, its
//! parameters (the keys of `[model]` and of `[plant]`), the output map y(x)
//! the cost is on, and the equilibrium (x_ref, u_ref) that holds it at a set
//! point.

use nalgebra::{SVector, Vector2, Vector4};

/// The numbers a model's vector field is evaluated in: `f64`, and the dual
/// numbers of `num_dual` that carry derivatives along. Write f with the
/// operations every such number has (`+ − × ÷`, `sin`, `cos`, `powi`,
/// `sqrt`, …) and bring constants in by `S::from(c)`.
pub trait Scalar: num_dual::DualNum<Primitive = f64> + Copy + nalgebra::Scalar {}

impl<T: num_dual::DualNum<Primitive = f64> + Copy + nalgebra::Scalar> Scalar for T {}

/// A named quantity: a state, an input, an output or a set-point coordinate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Var {
    /// Its name, as CSV headers and the docs show it.
    pub name: &'static str,
    /// Its unit (SI).
    pub unit: &'static str,
}

impl Var {
    /// A quantity `name` in `unit`.
    pub const fn new(name: &'static str, unit: &'static str) -> Self {
        Self { name, unit }
    }
}

/// A physical parameter: a key of `[model]` (the controller's value) and of
/// `[plant]` (the true robot's, defaulting to the model's).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Parameter {
    /// The key.
    pub name: &'static str,
    /// Its value when the file does not give one.
    pub default: f64,
    /// Its unit (SI).
    pub unit: &'static str,
    /// What it is, in a few words.
    pub meaning: &'static str,
    /// The values it may take, (lowest, highest), both included: the config
    /// refuses one outside, naming the key and the range. Wide enough for
    /// any robot of the kind, narrow enough that f stays finite over a tick
    /// and the linearization is well posed (a mass of 1e-300 kg passes
    /// every sign check and gives an infinite state 1 ms later).
    pub range: (f64, f64),
}

/// A model ẋ = f(x, u; p) with NX states, NU inputs and an NY-dimensional
/// output y(x) on which the stage cost ‖y(x) − y_ref‖²_Q + ‖u − u_ref‖²_R is.
///
/// Everything else the controller needs is computed from it: the
/// discretization (RK4) and its derivatives, the linearization at the
/// equilibrium (for the terminal cost and the LQR fallback law), the plant
/// (the same f with the plant's parameters, plus the disturbance).
pub trait ModelSpec<const NX: usize, const NU: usize, const NY: usize>:
    Clone + std::fmt::Debug + Send + Sync + 'static
{
    /// Its `model.kind` (and `plant.kind`) in the config file.
    const KIND: &'static str;
    /// One line saying what it is, for `rhcd models` and the docs.
    const SUMMARY: &'static str;
    /// The state components x.
    const STATES: [Var; NX];
    /// The input components u.
    const INPUTS: [Var; NU];
    /// The output components y(x) that `ocp.q` weighs.
    const OUTPUTS: [Var; NY];
    /// The physical parameters, in the order [`ModelSpec::new`] takes them.
    const PARAMETERS: &'static [Parameter];
    /// The coordinates of a set point (one or two: a waypoint of
    /// `reference.waypoints` and `rhcd ctl setpoint` give that many numbers).
    const SETPOINT: &'static [Var];
    /// The states that are angles (rad), by index: θ and θ + 2πk are the
    /// same pose, so f must be 2π-periodic in each. The controller takes
    /// every difference between two states (the OCP's x₀ against its set
    /// point, the NE correction's δx, the terminal law's x − r, the cost)
    /// the short way round: a pole upright at 2π is upright, not a full
    /// turn from it. None by default.
    const ANGLES: &'static [usize] = &[];
    /// The states whose time derivatives the plant's disturbance enters,
    /// as accelerations (its two components, in order; at most two).
    const DISTURBED: &'static [usize];

    /// The model with these parameter values (in [`ModelSpec::PARAMETERS`]'
    /// order, each finite). A value the model cannot take is refused with
    /// the reason, and the config names its key.
    fn new(parameters: &[f64]) -> Result<Self, String>;

    /// The vector field f(x, u).
    fn f<S: Scalar>(&self, x: &SVector<S, NX>, u: &SVector<S, NU>) -> SVector<S, NX>;

    /// The output map y(x).
    fn output<S: Scalar>(&self, x: &SVector<S, NX>) -> SVector<S, NY>;

    /// The state at rest at the set point `r` (its second coordinate is 0
    /// for a model with one set-point coordinate).
    fn equilibrium(&self, r: &Vector2<f64>) -> SVector<f64, NX>;

    /// The input that holds the equilibrium state `x_ref` at rest.
    fn equilibrium_input(&self, _x_ref: &SVector<f64, NX>) -> SVector<f64, NU> {
        SVector::zeros()
    }

    /// The regulated point in the plane and its velocity, (pₓ, ṗₓ, p_y, ṗ_y):
    /// what the set point moves, the record's `x1..x4` and the tracking
    /// error are on.
    fn point(&self, x: &SVector<f64, NX>) -> Vector4<f64>;

    /// The path constraints g(x, u) ≤ 0 every planned stage (xᵢ, uᵢ),
    /// i = 0 … N−1, keeps: one name and unit each, at most
    /// [`crate::ocp::MAX_CONSTRAINTS`]. Hard unless `control.constraint_weight`
    /// softens them. None by default.
    const CONSTRAINTS: &'static [Var] = &[];

    /// The terminal constraints g_N(x) ≤ 0 the last planned state x_N keeps
    /// (at most [`crate::ocp::MAX_CONSTRAINTS`]). None by default.
    const TERMINAL_CONSTRAINTS: &'static [Var] = &[];

    /// g(x, u): writes one value per [`ModelSpec::CONSTRAINTS`] into `g`
    /// (of that length), each met where ≤ 0. Written once over the generic
    /// scalar like f, and differentiated the same way.
    fn constraints<S: Scalar>(&self, _x: &SVector<S, NX>, _u: &SVector<S, NU>, _g: &mut [S]) {}

    /// g_N(x): one value per [`ModelSpec::TERMINAL_CONSTRAINTS`] into `g`.
    fn terminal_constraints<S: Scalar>(&self, _x: &SVector<S, NX>, _g: &mut [S]) {}

    /// Whether every cold solve also starts from every state held at x₀
    /// (multiple shooting), besides the fallback law rolled out from x₀, and
    /// keeps the cheaper. False by default: the held states then run only
    /// when the law's start ends short of a KKT point. A robot whose own law
    /// turns it the long way from some states (a nonholonomic base's
    /// three-point turns) says true: measured on the kinematic unicycle's
    /// stored cases, the law's start alone ended 8, 10 and 17 % above the
    /// peers' best in three of 20, where the held states reached it; on the
    /// cart-pole's and the drone's it reached every best alone, in fewer
    /// iterations (docs/design.md, "Cold and warm solves").
    const BOTH_COLD_STARTS: bool = false;

    /// The model's own terminal law u = κ(x, x_ref), where the LQR of the
    /// linearization at the equilibrium does not do (a nonholonomic robot,
    /// whose linearization at rest is not stabilizable). `None`: the LQR.
    /// Called on the fast thread: it must not allocate or block.
    fn terminal_law(
        &self,
        _x: &SVector<f64, NX>,
        _x_ref: &SVector<f64, NX>,
    ) -> Option<SVector<f64, NU>> {
        None
    }
}
