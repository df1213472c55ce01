//! The models rhcd knows by name beyond the paper's two: the built-in ones
//! (cart-pole, kinematic unicycle) and those a user's program registers
//! before it hands over to rhcd's command line.
//!
//! The config reads a model's description here ([`ModelInfo`]: names,
//! units, parameters, dimensions), so that `model.kind = "<name>"` is
//! validated like any built-in kind; what runs it is the statically typed
//! [`ModelSpec`] the program was compiled with (`assemble::Registered`).

use super::spec::{ModelSpec, Parameter, Var};
use super::{CartPole, DoubleIntegrator, KinematicUnicycle, Unicycle};
use parking_lot::RwLock;
use std::marker::PhantomData;

/// What the config and the docs need to know of a model, without its type.
pub trait ModelInfo: Send + Sync + 'static {
    /// Its `model.kind`.
    fn kind(&self) -> &'static str;
    /// One line saying what it is.
    fn summary(&self) -> &'static str;
    /// Its states.
    fn states(&self) -> Vec<Var>;
    /// Its inputs.
    fn inputs(&self) -> Vec<Var>;
    /// Its outputs (what `ocp.q` weighs).
    fn outputs(&self) -> Vec<Var>;
    /// Its parameters.
    fn parameters(&self) -> &'static [Parameter];
    /// The coordinates of its set point.
    fn setpoint(&self) -> &'static [Var];
    /// The states that are angles, by index.
    fn angles(&self) -> &'static [usize];
    /// Its path constraints g(x, u) ≤ 0, then its terminal ones g_N(x) ≤ 0.
    fn constraints(&self) -> (&'static [Var], &'static [Var]);
    /// Whether the model takes these parameter values (None) or why not.
    fn refuses(&self, parameters: &[f64]) -> Option<String>;
    /// Whether it brings its own terminal law (so no LQR is designed for it).
    fn has_own_law(&self, parameters: &[f64]) -> bool;
}

impl std::fmt::Debug for dyn ModelInfo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "model {:?}", self.kind())
    }
}

impl PartialEq for dyn ModelInfo {
    fn eq(&self, other: &Self) -> bool {
        self.kind() == other.kind()
    }
}

/// The [`ModelInfo`] of a [`ModelSpec`].
pub struct Info<M, const NX: usize, const NU: usize, const NY: usize>(PhantomData<fn() -> M>);

impl<M, const NX: usize, const NU: usize, const NY: usize> Info<M, NX, NU, NY> {
    /// The description of `M`.
    pub const fn new() -> Self {
        Self(PhantomData)
    }
}

impl<M, const NX: usize, const NU: usize, const NY: usize> Default for Info<M, NX, NU, NY> {
    fn default() -> Self {
        Self::new()
    }
}

impl<M: ModelSpec<NX, NU, NY>, const NX: usize, const NU: usize, const NY: usize> ModelInfo
    for Info<M, NX, NU, NY>
{
    fn kind(&self) -> &'static str {
        M::KIND
    }
    fn summary(&self) -> &'static str {
        M::SUMMARY
    }
    fn states(&self) -> Vec<Var> {
        M::STATES.to_vec()
    }
    fn inputs(&self) -> Vec<Var> {
        M::INPUTS.to_vec()
    }
    fn outputs(&self) -> Vec<Var> {
        M::OUTPUTS.to_vec()
    }
    fn parameters(&self) -> &'static [Parameter] {
        M::PARAMETERS
    }
    fn setpoint(&self) -> &'static [Var] {
        M::SETPOINT
    }
    fn angles(&self) -> &'static [usize] {
        M::ANGLES
    }
    fn constraints(&self) -> (&'static [Var], &'static [Var]) {
        (M::CONSTRAINTS, M::TERMINAL_CONSTRAINTS)
    }
    fn refuses(&self, parameters: &[f64]) -> Option<String> {
        M::new(parameters).err()
    }
    fn has_own_law(&self, parameters: &[f64]) -> bool {
        M::new(parameters).is_ok_and(|m| {
            let x = m.equilibrium(&Default::default());
            m.terminal_law(&x, &x).is_some()
        })
    }
}

static CARTPOLE: Info<CartPole, 4, 1, 4> = Info::new();
static KINEMATIC_UNICYCLE: Info<KinematicUnicycle, 3, 2, 2> = Info::new();
static DOUBLE_INTEGRATOR: Info<DoubleIntegrator, 4, 2, 4> = Info::new();
static UNICYCLE: Info<Unicycle, 5, 2, 4> = Info::new();

/// Models registered by the program, after the built-in ones.
static REGISTERED: RwLock<Vec<&'static dyn ModelInfo>> = RwLock::new(Vec::new());

/// The models built into rhcd besides the paper's two.
pub fn builtin() -> [&'static dyn ModelInfo; 2] {
    [&CARTPOLE, &KINEMATIC_UNICYCLE]
}

/// The paper's two models described like the named ones (the double
/// integrator, then the unicycle), for what shows their states and inputs
/// (`rhcd plot`'s units). They are not in [`all`]: the config builds them
/// by their own kinds, with their own controllers.
pub fn paper() -> [&'static dyn ModelInfo; 2] {
    [&DOUBLE_INTEGRATOR, &UNICYCLE]
}

/// Makes `info`'s kind known to the config. A kind registered twice keeps
/// its first description. A model declaring more constraints of a kind than
/// the solver holds ([`crate::ocp::MAX_CONSTRAINTS`]), or an angle that is
/// not one of its states, is a programming error, refused here, before any
/// config names it.
pub fn register(info: &'static dyn ModelInfo) {
    let (path, terminal) = info.constraints();
    assert!(
        path.len().max(terminal.len()) <= crate::ocp::MAX_CONSTRAINTS,
        "model {:?} declares {} path and {} terminal constraints; at most {} of each",
        info.kind(),
        path.len(),
        terminal.len(),
        crate::ocp::MAX_CONSTRAINTS
    );
    let states = info.states().len();
    assert!(
        info.angles().iter().all(|&i| i < states),
        "model {:?} declares angles {:?} among its {states} states",
        info.kind(),
        info.angles()
    );
    let builtin = builtin().iter().any(|m| m.kind() == info.kind());
    let mut all = REGISTERED.write();
    if !builtin && !all.iter().any(|m| m.kind() == info.kind()) {
        all.push(info);
    }
}

/// Every model known by name: the built-in ones, then the registered ones.
pub fn all() -> Vec<&'static dyn ModelInfo> {
    let mut v = builtin().to_vec();
    v.extend(REGISTERED.read().iter().copied());
    v
}

/// The model of kind `kind`, if one is known.
pub fn lookup(kind: &str) -> Option<&'static dyn ModelInfo> {
    builtin()
        .into_iter()
        .find(|m| m.kind() == kind)
        .or_else(|| REGISTERED.read().iter().copied().find(|m| m.kind() == kind))
}
