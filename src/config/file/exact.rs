//! A parsed config as one TOML value, every whole number exact.
//!
//! TOML's integers are i64, and `toml::Value::try_from` refuses a u64 above
//! 2⁶³ − 1 that the file's reader accepted (a seed of 12345678901234567890).
//! Those keys are few and known: each is taken out before the config is
//! turned into a value, and put back as its decimal text, which compares
//! and shows exactly.

use crate::config::raw::{RawConfig, RawDisturbance};

/// A whole number a TOML integer holds, as one; any other as its digits.
fn whole(v: u64) -> toml::Value {
    i64::try_from(v).map_or_else(|_| toml::Value::String(v.to_string()), toml::Value::Integer)
}

/// The config's u64 and usize keys: where each is, and a place to zero it.
fn whole_keys(raw: &mut RawConfig) -> Vec<(&'static str, &'static str, &mut u64)> {
    let mut keys: Vec<(&str, &str, &mut u64)> = vec![
        (
            "simulation",
            "plan_delay_ticks",
            &mut raw.simulation.plan_delay_ticks,
        ),
        (
            "realtime",
            "timer_slack_ns",
            &mut raw.realtime.timer_slack_ns,
        ),
        ("faults", "spike_every", &mut raw.faults.spike_every),
        ("faults", "seed", &mut raw.faults.seed),
    ];
    if let RawDisturbance::Gust { seed, .. } = &mut raw.disturbance {
        keys.push(("disturbance", "seed", seed));
    }
    keys
}

/// The cores are usize: the same, on a 64-bit target.
fn core_keys(raw: &mut RawConfig) -> [(&'static str, &mut usize); 3] {
    let r = &mut raw.realtime;
    [
        ("fast_core", &mut r.fast_core),
        ("plant_core", &mut r.plant_core),
        ("optimizer_core", &mut r.optimizer_core),
    ]
}

/// `raw` as a TOML value (a table), whole numbers exact.
pub(super) fn to_value(raw: &RawConfig) -> toml::Value {
    let mut plain = raw.clone();
    let mut kept: Vec<(&str, &str, toml::Value)> = Vec::new();
    for (table, key, v) in whole_keys(&mut plain) {
        kept.push((table, key, whole(std::mem::take(v))));
    }
    for (key, v) in core_keys(&mut plain) {
        kept.push(("realtime", key, whole(std::mem::take(v) as u64)));
    }
    // Every other number of a parsed config is a float, a u32 or smaller,
    // or a string: nothing a TOML value cannot hold.
    let mut value =
        toml::Value::try_from(&plain).unwrap_or_else(|_| toml::Value::Table(toml::Table::new()));
    if let toml::Value::Table(root) = &mut value {
        for (table, key, v) in kept {
            if let Some(toml::Value::Table(t)) = root.get_mut(table)
                && t.contains_key(key)
            {
                t.insert(key.to_string(), v);
            }
        }
    }
    value
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every whole-number key above 2⁶³ − 1 is kept exactly, and two values
    /// past it that differ by one still differ.
    #[test]
    fn whole_numbers_past_i64_are_kept_exactly() {
        let text = "[plant]\nkind = \"double_integrator\"\ninitial_state = [1.0, 0.0, 0.0, 0.0]\n\n[ocp]\nhorizon = 2.0\nstep = 0.05\nq = [1.0, 1.0, 1.0, 1.0]\nr = [1.0, 1.0]\n\n[ocp.terminal]\nkind = \"care\"\n\n[control]\nstrategy = \"modified\"\nsampling_period = 0.5\n\n[disturbance]\nkind = \"gust\"\nstd = 0.1\nhold = 0.2\nseed = 12345678901234567890\n\n[faults]\nseed = 18446744073709551615\nspike_every = 9223372036854775808\n\n[realtime]\ntimer_slack_ns = 9223372036854775809\n\n[simulation]\nplan_delay_ticks = 9223372036854775810\n";
        let raw = crate::config::parse::parse(text, "big").unwrap();
        let v = to_value(&raw);
        let shown = |t: &str, k: &str| v[t][k].clone();
        assert_eq!(
            shown("disturbance", "seed").as_str(),
            Some("12345678901234567890")
        );
        assert_eq!(
            shown("faults", "seed").as_str(),
            Some("18446744073709551615")
        );
        assert_eq!(
            shown("faults", "spike_every").as_str(),
            Some("9223372036854775808")
        );
        assert_eq!(
            shown("realtime", "timer_slack_ns").as_str(),
            Some("9223372036854775809")
        );
        assert_eq!(
            shown("simulation", "plan_delay_ticks").as_str(),
            Some("9223372036854775810")
        );
        // Ordinary values are as before.
        assert!(shown("realtime", "fast_core").as_integer().is_some());
        assert_eq!(v["ocp"]["horizon"].as_float(), Some(2.0));
        let other = crate::config::parse::parse(
            &text.replace("12345678901234567890", "12345678901234567891"),
            "big",
        )
        .unwrap();
        assert_ne!(to_value(&other), v);
    }
}
