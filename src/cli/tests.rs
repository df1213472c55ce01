use super::*;
use clap::CommandFactory;

#[test]
fn the_command_line_is_well_formed_and_run_and_plant_say_what_they_record() {
    Cli::command().debug_assert();
    let help = |sub: &str| {
        let mut cmd = Cli::command();
        let sub = cmd.find_subcommand_mut(sub).unwrap();
        let record = sub.get_arguments().find(|a| a.get_id() == "record");
        record.unwrap().get_help().unwrap().to_string()
    };
    assert!(help("run").contains("simulate --out"), "{}", help("run"));
    assert!(help("plant").contains("input age"), "{}", help("plant"));
}

#[test]
fn each_command_names_its_shipped_default_in_its_config_help() {
    for (sub, name) in [
        ("simulate", default::SIMULATE),
        ("figures", default::FIGURES),
        ("solve", default::SOLVE),
        ("run", default::RUN),
        ("plant", default::PLANT),
    ] {
        crate::config::shipped::get(name).unwrap();
        let mut cmd = Cli::command();
        let sub = cmd.find_subcommand_mut(sub).unwrap();
        let config = sub.get_arguments().find(|a| a.get_id() == "config");
        let help = config.unwrap().get_help().unwrap().to_string();
        assert!(
            help.contains(&format!("[default: the shipped \"{name}\"")),
            "{help}"
        );
    }
}
