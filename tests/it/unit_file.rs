//! The systemd unit (`packaging/rhcd.service`) and its drop-in for systemd
//! 253 and later, read as systemd reads them: one `key=value` a line under a
//! `[section]`, `#` comments. That they load without a warning is
//! `scripts/verify_unit.sh`'s (CI machines may have no systemd); here, that
//! they say what the daemon needs.

use crate::common::repo_file;

/// The `key=value` lines of `[section]` in the file at `rel`, in order.
fn keys(rel: &str, section: &str) -> Vec<(String, String)> {
    let text = std::fs::read_to_string(repo_file(rel)).unwrap();
    let mut current = String::new();
    let mut out = Vec::new();
    for line in text.lines().map(str::trim) {
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        if let Some(name) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
            current = name.to_string();
        } else if current == section {
            let (k, v) = line.split_once('=').expect("key=value");
            out.push((k.to_string(), v.to_string()));
        }
    }
    out
}

fn values<'a>(keys: &'a [(String, String)], key: &str) -> Vec<&'a str> {
    keys.iter()
        .filter(|(k, _)| k == key)
        .map(|(_, v)| v.as_str())
        .collect()
}

#[test]
fn the_unit_runs_as_its_own_user_with_two_capabilities_on_systemd_249() {
    let service = keys("packaging/rhcd.service", "Service");
    let one = |key: &str| {
        let v = values(&service, key);
        assert_eq!(v.len(), 1, "{key}: {v:?}");
        v[0].to_string()
    };
    // Type=notify-reload and ReloadSignal= are systemd 253's; 249 ignores
    // both and the unit could not reload.
    assert_eq!(one("Type"), "notify");
    assert_eq!(one("ExecReload"), "/bin/kill -HUP $MAINPID");
    assert!(values(&service, "ReloadSignal").is_empty());
    assert_eq!(one("User"), "rhcd");
    assert_eq!(one("Group"), "rhcd");
    for key in ["AmbientCapabilities", "CapabilityBoundingSet"] {
        let mut caps: Vec<String> = one(key).split_whitespace().map(String::from).collect();
        caps.sort();
        assert_eq!(caps, ["CAP_IPC_LOCK", "CAP_SYS_NICE"], "{key}");
    }
    assert_eq!(
        one("ExecStart"),
        "/usr/local/bin/rhcd run --config /etc/rhcd/rhcd.toml --log-format json"
    );
    assert_eq!(one("RuntimeDirectory"), "rhcd");
    assert_eq!(one("WatchdogSec"), "2s");
    // Above the fast loop's SCHED_FIFO 80, for a site without the capability.
    assert_eq!(one("LimitRTPRIO"), "90");
    assert_eq!(one("LimitMEMLOCK"), "infinity");
}

#[test]
fn the_drop_in_makes_a_reload_wait_for_rhcd_and_sends_one_signal() {
    let service = keys("packaging/rhcd.service.d/notify-reload.conf", "Service");
    assert_eq!(
        service,
        [
            ("Type".to_string(), "notify-reload".to_string()),
            ("ReloadSignal".to_string(), "SIGHUP".to_string()),
            // Empty: the base unit's kill is reset, not run beside the signal.
            ("ExecReload".to_string(), String::new()),
        ]
    );
}

/// The unit's comments quote the warning the daemon gives when SCHED_FIFO
/// or mlockall is refused, so that a reader of the journal finds them.
#[test]
fn the_unit_says_what_rhcd_does_without_its_capabilities() {
    let text = std::fs::read_to_string(repo_file("packaging/rhcd.service")).unwrap();
    let comments: String = text
        .lines()
        .filter_map(|l| l.strip_prefix('#'))
        .collect::<Vec<_>>()
        .join(" ");
    for phrase in [
        "\"real-time set-up refused: ...\"",
        "runs on the normal scheduler or with pageable memory",
    ] {
        assert!(comments.contains(phrase), "{phrase}");
    }
}
