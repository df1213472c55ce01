//! What `rhcd solve` prints: one cold solve's verdict, as `key value` lines
//! or as one JSON object with the same keys.

use crate::solve::ColdSolve;

/// `rhcd solve`'s result, as printed (the keys of the JSON object, the first
/// words of the text lines).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SolveSummary {
    /// J of the solution.
    pub cost: f64,
    /// Solver iterations.
    pub iterations: usize,
    /// The solver's verdict.
    pub converged: bool,
    /// The KKT stationarity residual.
    pub kkt_stationarity: f64,
    /// The KKT defect (dynamics) residual.
    pub kkt_defect: f64,
    /// The KKT complementarity residual.
    pub kkt_complementarity: f64,
    /// The state bounds' KKT residual.
    pub kkt_state_bounds: f64,
    /// The largest state bound violation of the plan.
    pub state_violation: f64,
    /// The path and terminal constraints' KKT residual.
    pub kkt_constraints: f64,
    /// The largest constraint value g > 0 along the plan.
    pub constraint_violation: f64,
    /// Wall time of the solve, µs.
    pub solve_time_us: f64,
    /// u*₀.
    pub u0: Vec<f64>,
}

impl SolveSummary {
    /// The summary of `s`.
    pub fn of(s: &ColdSolve) -> Self {
        Self {
            cost: s.cost,
            iterations: s.iterations,
            converged: s.converged,
            kkt_stationarity: s.kkt.stationarity,
            kkt_defect: s.kkt.defect,
            kkt_complementarity: s.kkt.complementarity,
            kkt_state_bounds: s.kkt.state_bounds,
            state_violation: s.state_violation,
            kkt_constraints: s.kkt.constraints,
            constraint_violation: s.constraint_violation,
            solve_time_us: s.solve_time_us,
            u0: s.u0.clone(),
        }
    }

    /// One `key value` line each (u0's components separated by spaces).
    pub fn text(&self) -> String {
        let u0: Vec<String> = self.u0.iter().map(|v| v.to_string()).collect();
        format!(
            "cost {}\niterations {}\nconverged {}\nkkt_stationarity {:e}\nkkt_defect {:e}\nkkt_complementarity {:e}\nkkt_state_bounds {:e}\nstate_violation {:e}\nkkt_constraints {:e}\nconstraint_violation {:e}\nsolve_time_us {:.1}\nu0 {}\n",
            self.cost,
            self.iterations,
            self.converged,
            self.kkt_stationarity,
            self.kkt_defect,
            self.kkt_complementarity,
            self.kkt_state_bounds,
            self.state_violation,
            self.kkt_constraints,
            self.constraint_violation,
            self.solve_time_us,
            u0.join(" ")
        )
    }

    /// One JSON object on one line. A non-finite number (a solve that
    /// diverged) is `null`, as JSON has no NaN.
    pub fn json(&self) -> String {
        serde_json::to_string(self).expect("a summary serializes") + "\n"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_and_json_carry_the_same_keys() {
        let s = SolveSummary {
            cost: 1.5,
            iterations: 7,
            converged: true,
            kkt_stationarity: 2e-9,
            kkt_defect: 0.0,
            kkt_complementarity: 1e-12,
            kkt_state_bounds: 0.0,
            state_violation: 2.5e-3,
            kkt_constraints: 3e-7,
            constraint_violation: 0.0,
            solve_time_us: 123.456,
            u0: vec![0.25, -1.0],
        };
        assert_eq!(
            s.text(),
            "cost 1.5\niterations 7\nconverged true\nkkt_stationarity 2e-9\nkkt_defect 0e0\n\
             kkt_complementarity 1e-12\nkkt_state_bounds 0e0\nstate_violation 2.5e-3\n\
             kkt_constraints 3e-7\nconstraint_violation 0e0\nsolve_time_us 123.5\nu0 0.25 -1\n"
        );
        let json: serde_json::Value = serde_json::from_str(&s.json()).unwrap();
        for line in s.text().lines() {
            let key = line.split(' ').next().unwrap();
            assert!(json.get(key).is_some(), "{key}");
        }
        assert_eq!(json["u0"], serde_json::json!([0.25, -1.0]));
    }
}
