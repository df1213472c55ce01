//! "Did you mean …?" for a misspelt key or name: the closest of the names
//! that were expected, when it is close enough to be what was meant.

/// Jaro similarity above which a name is offered, as clap offers a
/// subcommand for a misspelt one.
const CLOSE: f64 = 0.7;

/// The name of `expected` closest to `typed`, when close enough. Case is
/// ignored in the comparison, so `[OCP]` is matched to `ocp`: every key and
/// name of a config is lower case.
pub(super) fn closest<'a>(
    typed: &str,
    expected: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    let typed = typed.to_lowercase();
    expected
        .into_iter()
        .map(|name| (strsim::jaro(&typed, &name.to_lowercase()), name))
        .filter(|(score, _)| *score > CLOSE)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, name)| name)
}

/// `"; did you mean `horizon`?"` for serde's message of an unknown field
/// or variant (`unknown field `horizn`, expected one of `horizon`, `step`,
/// …`), or "" when nothing expected is close.
pub(super) fn for_unknown_field(message: &str) -> String {
    let Some(rest) = ["unknown field `", "unknown variant `"]
        .iter()
        .find_map(|p| message.split_once(p).map(|(_, rest)| rest))
    else {
        return String::new();
    };
    let Some((typed, listed)) = rest.split_once('`') else {
        return String::new();
    };
    // Between backticks after "expected": every other piece.
    let names = listed.split('`').skip(1).step_by(2);
    closest(typed, names).map_or(String::new(), |n| format!("; did you mean `{n}`?"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_misspelt_key_is_matched_to_the_expected_one_and_a_stranger_to_none() {
        let serde =
            "unknown field `horizn`, expected one of `horizon`, `step`, `q`, `r`, `terminal`";
        assert_eq!(for_unknown_field(serde), "; did you mean `horizon`?");
        let two = "unknown field `sampling_perod`, expected `sampling_period` or `tick`";
        assert_eq!(for_unknown_field(two), "; did you mean `sampling_period`?");
        let far = "unknown field `colour`, expected one of `horizon`, `step`, `q`";
        assert_eq!(for_unknown_field(far), "");
        assert_eq!(
            for_unknown_field("unknown field `x`, there are no fields"),
            ""
        );
        assert_eq!(for_unknown_field("invalid type: string \"a\""), "");
        let variant = "unknown variant `hardd`, expected `hard` or `soft`";
        assert_eq!(for_unknown_field(variant), "; did you mean `hard`?");
        assert_eq!(
            closest("unicylce", ["double_integrator", "unicycle", "cartpole"]),
            Some("unicycle")
        );
        let upper = "unknown field `OCP`, expected one of `model`, `plant`, `ocp`, `control`";
        assert_eq!(for_unknown_field(upper), "; did you mean `ocp`?");
    }
}
