//! The errors of the daemon's sections: faults, realtime, the external plant
//! and its link.

use super::*;

#[test]
fn faults_errors() {
    refused(
        with("[faults]\nfailure_rate = 2.0"),
        &["faults.failure_rate = 2", "probability"],
    );
    refused(
        with("[faults]\nsolver_delay_ms = -1.0"),
        &["faults.solver_delay_ms = -1", "between 0 and 3600000 ms"],
    );
    refused(
        with("[faults]\nstart = 3.0\nstop = 1.0"),
        &["faults.stop = 1", "faults.start = 3"],
    );
    refused(with("[faults]\nspike_every = -1"), &["faults.spike_every"]);
}

#[test]
fn realtime_errors() {
    refused(
        with("[realtime]\nfast_priority = 120"),
        &["realtime.fast_priority = 120", "1..=99"],
    );
    refused(
        with("[realtime]\nspin_us = -3.0"),
        &["realtime.spin_us = -3", "non-negative"],
    );
    refused(with("[realtime]\ncores = 2"), &["unknown field `cores`"]);
}

#[test]
fn external_plant_and_link_errors() {
    let cfg = external("", "").unwrap();
    assert!(cfg.plant.external);
    assert_eq!(cfg.link.listen, keys::link::LISTEN.value().parse().unwrap());
    assert_eq!(cfg.link.allow.len(), 2);
    assert_eq!(cfg.link.timeout_ns, 20_000_000);
    assert!(!parse(MINIMAL).unwrap().plant.external);
    // The robot's keys are named under plant.robot.
    refused(
        external("\nsubsteps = 0", ""),
        &["plant.robot.substeps = 0", "between 1 and 1000"],
    );
    refused(
        parse(&MINIMAL.replacen(
            "[plant]\nkind = \"double_integrator\"\ninitial_state = [6.0, 2.0, 5.0, -4.0]",
            "[plant]\nkind = \"external\"",
            1,
        )),
        &["missing field `robot`"],
    );
    refused(
        parse(&MINIMAL.replacen(
            "[plant]\nkind = \"double_integrator\"\ninitial_state = [6.0, 2.0, 5.0, -4.0]",
            "[plant]\nkind = \"external\"\n[plant.robot]\nkind = \"external\"\n[plant.robot.robot]\nkind = \"double_integrator\"\ninitial_state = [0.0, 0.0, 0.0, 0.0]",
            1,
        )),
        &["plant.robot.kind = \"external\"", "simulate"],
    );
    // A unicycle model needs a unicycle robot.
    refused(
        external("", "[model]\nkind = \"unicycle\""),
        &["model.kind = \"unicycle\"", "plant.robot"],
    );
    refused(
        external("", "[link]\nlisten = \"localhost:7600\""),
        &["link.listen = \"localhost:7600\"", "numeric host"],
    );
    refused(
        external("", "[link]\nlisten = \"127.0.0.1\""),
        &["link.listen = \"127.0.0.1\"", "host:port"],
    );
    refused(
        external("", "[link]\nallow = []"),
        &["link.allow = []", "at least one"],
    );
    refused(
        external("", "[link]\nallow = [\"127.0.0.1\", \"10.0.0.300\"]"),
        &["link.allow[1] = \"10.0.0.300\"", "IP address"],
    );
    refused(
        external("", "[link]\ntimeout = 0.0005"),
        &["link.timeout = 0.0005", "between 0.001"],
    );
    refused(
        external("", "[link]\nport = 7600"),
        &["unknown field `port`"],
    );
    let cfg = external(
        "",
        "[link]\nlisten = \"[::1]:9000\"\nallow = [\"::1\"]\ntimeout = 0.5",
    )
    .unwrap();
    assert_eq!(cfg.link.listen.port(), 9000);
    assert_eq!(cfg.link.timeout_ns, 500_000_000);
}

#[test]
fn a_relative_key_file_is_taken_from_the_config_files_directory() {
    let dir = std::env::temp_dir().join(format!("rhcd-keypath-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("daemon.toml");
    let text = format!("{MINIMAL}\n[link]\nkey_file = \"keys/link.key\"");
    std::fs::write(&path, &text).unwrap();
    let (cfg, _) = Config::load_file(&path, &raw::Overrides::default()).unwrap();
    assert_eq!(cfg.link.key_file, Some(dir.join("keys/link.key")));
    // An absolute one as written; a config without a file keeps its text.
    let abs = format!("{MINIMAL}\n[link]\nkey_file = \"/etc/rhcd/link.key\"");
    std::fs::write(&path, &abs).unwrap();
    let (cfg, _) = Config::load_file(&path, &raw::Overrides::default()).unwrap();
    assert_eq!(cfg.link.key_file, Some("/etc/rhcd/link.key".into()));
    let parsed = parse(&text).unwrap();
    assert_eq!(parsed.link.key_file, Some("keys/link.key".into()));
    let _ = std::fs::remove_dir_all(dir);
}
