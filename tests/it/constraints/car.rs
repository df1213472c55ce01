//! A car of the kind a user writes: the kinematic bicycle (x, y, heading
//! psi, speed v; inputs acceleration a and steering angle delta, wheelbase
//! L), regulated at the point `la` ahead of its rear axle, its lateral
//! acceleration v² tan(delta) / L within ±a_lat declared as two path
//! constraints. Its lane is a state bound in the config.

use nalgebra::{SVector, Vector2, Vector4};
use rhcd::assemble::{Builtin, Models};
use rhcd::model::{ModelSpec, Parameter, Scalar, Var};

/// The car's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Car {
    /// Wheelbase L, m.
    pub wheelbase: f64,
    /// Distance of the regulated point ahead of the rear axle, m.
    pub la: f64,
    /// Largest lateral acceleration, m/s².
    pub lateral: f64,
}

impl Car {
    fn ahead<S: Scalar>(&self, x: &SVector<S, 4>) -> SVector<S, 2> {
        SVector::from([x[0] + x[2].cos() * self.la, x[1] + x[2].sin() * self.la])
    }
}

impl ModelSpec<4, 2, 3> for Car {
    const KIND: &'static str = "lane_car";
    const SUMMARY: &'static str = "a kinematic bicycle with a lateral acceleration limit";
    const STATES: [Var; 4] = [
        Var::new("x", "m"),
        Var::new("y", "m"),
        Var::new("psi", "rad"),
        Var::new("v", "m/s"),
    ];
    const INPUTS: [Var; 2] = [Var::new("a", "m/s^2"), Var::new("delta", "rad")];
    const OUTPUTS: [Var; 3] = [
        Var::new("p_x", "m"),
        Var::new("p_y", "m"),
        Var::new("v", "m/s"),
    ];
    const PARAMETERS: &'static [Parameter] = &[
        Parameter {
            name: "wheelbase",
            default: 2.5,
            unit: "m",
            meaning: "wheelbase L",
            range: (0.1, 20.0),
        },
        Parameter {
            name: "la",
            default: 1.0,
            unit: "m",
            meaning: "distance of the regulated point ahead of the rear axle",
            range: (0.01, 20.0),
        },
        Parameter {
            name: "lateral",
            default: 2.0,
            unit: "m/s^2",
            meaning: "largest lateral acceleration",
            range: (0.01, 100.0),
        },
    ];
    const SETPOINT: &'static [Var] = &[Var::new("p_x", "m"), Var::new("p_y", "m")];
    const DISTURBED: &'static [usize] = &[0, 1];
    // Its law's turns are not always the cheapest way round (see
    // `ModelSpec::BOTH_COLD_STARTS`).
    const BOTH_COLD_STARTS: bool = true;
    const CONSTRAINTS: &'static [Var] = &[
        Var::new("left_excess", "m/s^2"),
        Var::new("right_excess", "m/s^2"),
    ];

    fn new(p: &[f64]) -> Result<Self, String> {
        if p.iter().any(|v| *v <= 0.0) {
            return Err("must be positive".into());
        }
        Ok(Self {
            wheelbase: p[0],
            la: p[1],
            lateral: p[2],
        })
    }

    /// ẋ = v cos ψ, ẏ = v sin ψ, ψ̇ = v tan δ / L, v̇ = a.
    fn f<S: Scalar>(&self, x: &SVector<S, 4>, u: &SVector<S, 2>) -> SVector<S, 4> {
        SVector::from([
            x[3] * x[2].cos(),
            x[3] * x[2].sin(),
            x[3] * u[1].tan() / self.wheelbase,
            u[0],
        ])
    }

    fn output<S: Scalar>(&self, x: &SVector<S, 4>) -> SVector<S, 3> {
        let p = self.ahead(x);
        SVector::from([p[0], p[1], x[3]])
    }

    /// At rest, heading along x, the point ahead on the set point.
    fn equilibrium(&self, r: &Vector2<f64>) -> SVector<f64, 4> {
        SVector::from([r[0] - self.la, r[1], 0.0, 0.0])
    }

    fn point(&self, x: &SVector<f64, 4>) -> Vector4<f64> {
        let p = self.ahead(x);
        let (s, c) = x[2].sin_cos();
        Vector4::new(p[0], x[3] * c, p[1], x[3] * s)
    }

    /// The point ahead steered home: its wanted velocity −(p − p_ref) in
    /// the car's frame gives a wanted speed (tracked by a) and yaw rate
    /// (turned into a steering angle at the current speed, within ±0.6).
    fn terminal_law(
        &self,
        x: &SVector<f64, 4>,
        x_ref: &SVector<f64, 4>,
    ) -> Option<SVector<f64, 2>> {
        let e = self.ahead(x) - self.ahead(x_ref);
        let (s, c) = x[2].sin_cos();
        let (forward, sideways) = (-(c * e[0] + s * e[1]), -(-s * e[0] + c * e[1]));
        let yaw_rate = sideways / self.la;
        let delta = match x[3].abs() > 0.1 {
            true => (yaw_rate * self.wheelbase / x[3]).atan(),
            false => 0.0,
        };
        Some(SVector::from([
            2.0 * (forward - x[3]),
            delta.clamp(-0.6, 0.6),
        ]))
    }

    fn constraints<S: Scalar>(&self, x: &SVector<S, 4>, u: &SVector<S, 2>, g: &mut [S]) {
        let lateral = x[3] * x[3] * u[1].tan() / self.wheelbase;
        g[0] = lateral - S::from(self.lateral);
        g[1] = -lateral - S::from(self.lateral);
    }
}

/// The car's config: N = 60 steps of 0.05 s, its lane |y| ≤ 1 as a state
/// bound, from `x0` to the set point `r` (the OCP of
/// `scripts/peer_nmpc.py --set car`).
pub fn config(x0: [f64; 4], r: [f64; 2]) -> rhcd::config::Config {
    let _ = models();
    let text = format!(
        "[model]\nkind = \"lane_car\"\n\
         [plant]\nkind = \"lane_car\"\ninitial_state = {x0:?}\n\
         [ocp]\nhorizon = 3.0\nstep = 0.05\nq = [1.0, 1.0, 0.1]\nr = [0.1, 1.0]\n\
         [ocp.terminal]\nkind = \"matrix\"\np = [5.0, 5.0, 1.0]\n\
         [control]\nstrategy = \"modified\"\nsampling_period = 0.05\ntick = 0.001\n\
         input_min = [-4.0, -0.6]\ninput_max = [2.0, 0.6]\n\
         state_min = [-inf, -1.0, -inf, -inf]\nstate_max = [inf, 1.0, inf, inf]\n\
         [reference]\nwaypoints = [{r:?}]\n[simulation]\nduration = 6.0\n"
    );
    let overrides = rhcd::config::raw::Overrides::default();
    rhcd::config::Config::parse(&text, "lane_car", &overrides).unwrap()
}

/// rhcd's built-in models and the car, made known to the config.
pub fn models() -> impl Models {
    let models = Builtin.with::<Car, 4, 2, 3>();
    models.register();
    models
}

/// A stored case of tests/data/peer_nmpc_car.json: its name, IPOPT's best
/// cost and rhcd's config for it.
pub struct Case {
    /// The case's name.
    pub name: String,
    /// IPOPT's best cost over its 16 guesses.
    pub best: f64,
    /// The lane is active at IPOPT's best (the lateral limit is in all).
    pub lane_active: bool,
    /// rhcd's config of the case.
    pub config: rhcd::config::Config,
}

/// The car's stored cases.
pub fn cases() -> Vec<Case> {
    let text =
        std::fs::read_to_string(crate::common::repo_file("tests/data/peer_nmpc_car.json")).unwrap();
    let data: serde_json::Value = serde_json::from_str(&text).unwrap();
    data["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|case| {
            let x0: [f64; 4] = serde_json::from_value(case["initial_state"].clone()).unwrap();
            let r: [f64; 2] = serde_json::from_value(case["setpoint"].clone()).unwrap();
            Case {
                name: case["name"].as_str().unwrap().to_string(),
                best: case["best_cost"].as_f64().unwrap(),
                lane_active: case["active"]["lane"].as_bool().unwrap(),
                config: config(x0, r),
            }
        })
        .collect()
}
