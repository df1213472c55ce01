//! What the picture of a record says beside its curves: the title, a note
//! on the model, each column's name and unit, the bounds a panel draws and
//! the set point a state is regulated to. All of it is read from the config
//! the record was made with and from its model's description, the one
//! `rhcd models` prints, so that the picture and the listing cannot
//! disagree on a unit.

use crate::config::{Config, ModelKind, PlantKind};
use crate::model::{ModelInfo, Var, registry};

/// The config a record was made with, as `rhcd plot --config` names it.
#[derive(Clone, Copy, Debug)]
pub struct PlotConfig<'a> {
    /// Its name, the picture's title: the file's stem (`cartpole`).
    pub name: &'a str,
    /// The config.
    pub config: &'a Config,
}

/// The set point's coordinates for the paper's models, and the record's
/// columns of the regulated point they move (its `x1`, `x3`).
const POINT: [(&str, &str); 2] = [("p_x", "x1"), ("p_y", "x3")];
/// The record's set-point columns, one per coordinate.
const SET_POINT_COLUMNS: [&str; 2] = ["r_x", "r_y"];

/// A horizontal line on a panel: a bound of the config.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Bound {
    /// The record's column it bounds.
    pub column: &'static str,
    /// Its value, in the column's unit.
    pub value: f64,
    /// The config's key that sets it (`control.input_max`).
    pub key: &'static str,
}

/// What the picture of one record is labelled with.
#[derive(Debug)]
pub(super) struct Labels {
    /// The picture's title: the config's name, else the record's file name.
    pub title: String,
    /// One line under the title: what the model is (and what its zeros
    /// mean, where its description says), or how to get units.
    pub note: String,
    /// Names and units of every column the model knows.
    vars: Vec<Var>,
    /// The bounds, on the columns they bound.
    bounds: Vec<Bound>,
    /// (state column, the record's set-point column regulating it).
    set_points: Vec<(String, &'static str)>,
}

/// The record lacks a state of the config's model.
#[derive(Debug)]
pub(super) struct OtherModel {
    /// The model's kind.
    pub kind: &'static str,
    /// The first of its states the record lacks.
    pub missing: &'static str,
}

/// The description of the model `cfg`'s controller plans on.
fn controller(cfg: &Config) -> &'static dyn ModelInfo {
    let [double_integrator, unicycle] = registry::paper();
    match &cfg.model {
        ModelKind::Named(spec) => spec.info,
        ModelKind::DoubleIntegrator => double_integrator,
        ModelKind::Unicycle => unicycle,
    }
}

impl Labels {
    /// The labels of a record with columns `names`, at a file named
    /// `file`, made with `config` (None: the record's own names only).
    pub(super) fn new(
        names: &[String],
        file: &str,
        config: Option<PlotConfig<'_>>,
    ) -> Result<Self, OtherModel> {
        let has = |n: &str| names.iter().any(|m| m == n);
        let Some(PlotConfig { name, config: cfg }) = config else {
            return Ok(Self {
                title: file.to_string(),
                note: "columns as recorded: --config names the file the record was made with, \
                       for units, bounds and set points"
                    .into(),
                vars: Vec::new(),
                bounds: Vec::new(),
                set_points: set_points(names, &["p_x", "p_y"]),
            });
        };
        let model = controller(cfg);
        let states = model.states();
        let inputs = model.inputs();
        let mut vars: Vec<Var> = states.iter().chain(&inputs).copied().collect();
        vars.extend(model.outputs());
        // The paper's unicycle plant writes its own states and actuators
        // beside the double integrator's, and alone in `plant --record`.
        let plant = matches!(cfg.plant.kind, PlantKind::Unicycle { .. }).then(|| {
            let unicycle = registry::paper()[1];
            vars.extend(unicycle.states().into_iter().chain(unicycle.inputs()));
            unicycle.states()
        });
        // Every record of a config has all the states of its controller or
        // of its plant: a record without is another model's, whose columns
        // may share a name (theta) and not its meaning.
        let all = |s: &[Var]| s.iter().all(|v| has(v.name));
        if let Some(missing) = states.iter().find(|v| !has(v.name))
            && !plant.is_some_and(|p| all(&p))
        {
            return Err(OtherModel {
                kind: model.kind(),
                missing: missing.name,
            });
        }
        let mut bounds = Vec::new();
        if let Some(u) = &cfg.constraints.input {
            for (i, v) in inputs.iter().enumerate() {
                bounds.push(bound(v, u.lo[i], "control.input_min"));
                bounds.push(bound(v, u.hi[i], "control.input_max"));
            }
        }
        if let Some(x) = &cfg.constraints.state {
            for (i, v) in states.iter().enumerate() {
                bounds.push(bound(v, x.lo[i], "control.state_min"));
                bounds.push(bound(v, x.hi[i], "control.state_max"));
            }
        }
        // A side left free is ±∞, and one set past what an axis shows is as
        // good as free: nothing to draw, and no axis stretched to it.
        bounds.retain(|b| b.value.abs() <= super::axes::AXIS_LIMIT);
        let coordinates: Vec<&str> = model.setpoint().iter().map(|v| v.name).collect();
        Ok(Self {
            title: name.to_string(),
            note: format!("model {}: {}", model.kind(), model.summary()),
            vars,
            bounds,
            set_points: set_points(names, &coordinates),
        })
    }

    /// The name and unit of `column` as an axis shows it, `theta (rad)`;
    /// the bare name where the model does not know the column.
    pub(super) fn label(&self, column: &str) -> String {
        match self.vars.iter().find(|v| v.name == column) {
            Some(v) if !v.unit.is_empty() => format!("{} ({})", v.name, v.unit),
            _ => column.to_string(),
        }
    }

    /// The bounds drawn on `column`'s panel.
    pub(super) fn bounds(&self, column: &str) -> Vec<&Bound> {
        self.bounds.iter().filter(|b| b.column == column).collect()
    }

    /// The record's column (`r_x`, `r_y`) holding the set point `column`
    /// is regulated to, if it is regulated to one.
    pub(super) fn set_point(&self, column: &str) -> Option<&'static str> {
        self.set_points
            .iter()
            .find(|(c, _)| c == column)
            .map(|(_, r)| *r)
    }
}

fn bound(v: &Var, value: f64, key: &'static str) -> Bound {
    Bound {
        column: v.name,
        value,
        key,
    }
}

/// Which state column each set-point coordinate regulates: the column of
/// the coordinate's own name (the cart-pole's `p`), else the regulated
/// point's (`x1` for `p_x`, `x3` for `p_y`); one the record lacks, none.
fn set_points(names: &[String], coordinates: &[&str]) -> Vec<(String, &'static str)> {
    let has = |n: &str| names.iter().any(|m| m == n);
    coordinates
        .iter()
        .zip(SET_POINT_COLUMNS)
        .filter(|(_, r)| has(r))
        .filter_map(|(&c, r)| {
            let point = POINT.iter().find(|(p, _)| *p == c).map(|(_, x)| *x);
            let column = Some(c).filter(|c| has(c)).or(point.filter(|x| has(x)))?;
            Some((column.to_string(), r))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(header: &str) -> Vec<String> {
        header.split(',').map(String::from).collect()
    }

    fn shipped(name: &str) -> Config {
        crate::config::shipped::get(name)
            .unwrap()
            .load(&Default::default())
            .unwrap()
    }

    #[test]
    fn the_cartpole_is_labelled_from_its_description_and_bounded_by_its_config() {
        // The header and the numbers are those of config/cartpole.toml
        // (input_min = [-80.0], input_max = [80.0]) and of `rhcd models`.
        let cfg = shipped("cartpole");
        let header = names("t,p,theta,v,omega,F,r_x,r_y");
        let config = PlotConfig {
            name: "cartpole",
            config: &cfg,
        };
        let l = Labels::new(&header, "run.csv", Some(config)).unwrap();
        assert_eq!(l.title, "cartpole");
        assert!(l.note.contains("theta = 0 upright"), "{}", l.note);
        assert_eq!(l.label("theta"), "theta (rad)");
        assert_eq!(l.label("F"), "F (N)");
        assert_eq!(l.label("r_x"), "r_x");
        let f: Vec<f64> = l.bounds("F").iter().map(|b| b.value).collect();
        assert_eq!(f, [-80.0, 80.0]);
        assert!(l.bounds("p").is_empty());
        assert_eq!(l.set_point("p"), Some("r_x"));
        assert_eq!(l.set_point("theta"), None);
    }

    #[test]
    fn the_paper_unicycle_has_the_point_regulated_and_its_plant_in_units() {
        let cfg = shipped("unicycle");
        let header = names("t,x1,x2,x3,x4,u1,u2,x,y,theta,v,omega,F,tau,r_x,r_y");
        let config = PlotConfig {
            name: "unicycle",
            config: &cfg,
        };
        let l = Labels::new(&header, "run.csv", Some(config)).unwrap();
        assert_eq!(l.label("x2"), "x2 (m/s)");
        assert_eq!(l.label("u1"), "u1 (m/s^2)");
        assert_eq!(l.label("tau"), "tau (N m)");
        assert_eq!(l.set_point("x1"), Some("r_x"));
        assert_eq!(l.set_point("x3"), Some("r_y"));
    }

    #[test]
    fn without_a_config_the_names_are_bare_and_another_models_record_is_refused() {
        let header = names("t,x1,x2,x3,x4,u1,u2,x,y,theta,v,omega,F,tau,r_x,r_y");
        let l = Labels::new(&header, "run.csv", None).unwrap();
        assert_eq!(l.title, "run.csv");
        assert_eq!(l.label("x1"), "x1");
        assert_eq!(l.set_point("x3"), Some("r_y"));
        let cfg = shipped("cartpole");
        let config = PlotConfig {
            name: "cartpole",
            config: &cfg,
        };
        let e = Labels::new(&header, "run.csv", Some(config)).unwrap_err();
        assert_eq!(e.kind, "cartpole");
        assert_eq!(e.missing, "p");
    }
}
