//! The key file gets the config file's care: a relative path is the
//! config's neighbour, a key others may read or a FIFO stops the daemon at
//! once with a line naming `link.key_file`, and a key rewritten and reloaded
//! (SIGHUP) is named in what the reload changed and signs from then on.

use super::minimal::double_integrator_config;
use super::{free_port, scratch, state_in_run};
use crate::common::spawn_rhcd;
use crate::daemon::RT_LOCK;
use crate::lifecycle::{signal, wait_with_deadline};
use rhcd::link::mac::Mac;
use rhcd::link::protocol::model_id;
use rhcd::os::clock;
use std::net::UdpSocket;
use std::os::unix::fs::PermissionsExt;
use std::path::Path;

/// Mode 0600: the key's owner only may read it.
pub(super) fn owner_only(path: &Path) {
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o600)).unwrap();
}

fn run(config: &str, seconds: &str) -> std::process::Child {
    spawn_rhcd(&[
        "run",
        "--config",
        config,
        "--duration",
        seconds,
        "--log-format",
        "json",
    ])
}

fn stderr(mut child: std::process::Child, seconds: f64) -> (Option<i32>, String) {
    let status = wait_with_deadline(&mut child, seconds).expect("it ended");
    let mut err = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
    (status.code(), err)
}

#[test]
fn a_key_file_others_may_read_or_a_fifo_stops_the_daemon_at_once_naming_it() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("key-refused");
    let key = dir.join("open.key");
    std::fs::write(&key, [7u8; 32]).unwrap();
    std::fs::set_permissions(&key, std::fs::Permissions::from_mode(0o644)).unwrap();
    let config = double_integrator_config(&dir, free_port(), "open.key");
    let (code, err) = stderr(run(&config, "2"), 10.0);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("open.key") && err.contains("mode 0644: others than its owner may read"),
        "{err}"
    );
    let fifo = dir.join("fifo.key");
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: a NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    let config = double_integrator_config(&dir, free_port(), "fifo.key");
    let (code, err) = stderr(run(&config, "2"), 10.0);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("fifo.key") && err.contains("not a regular file"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_relative_key_file_is_the_configs_neighbour_and_a_rewritten_one_is_reloaded() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("key-reload");
    let (old, new) = (
        b"the first key, of thirty-two b..",
        b"the second key, as long as that.",
    );
    let key = dir.join("link.key");
    std::fs::write(&key, old).unwrap();
    owner_only(&key);
    let port = free_port();
    // Relative: found beside the config, not in the test's directory.
    let config = double_integrator_config(&dir, port, "link.key");
    let d = run(&config, "3");
    std::thread::sleep(std::time::Duration::from_millis(300));
    let s = UdpSocket::bind("127.0.0.1:0").unwrap();
    s.connect(("127.0.0.1", port)).unwrap();
    s.set_nonblocking(true).unwrap();
    let di = (model_id("double_integrator"), 2);
    let x = [1.0, 0.0, -1.0, 0.0];
    let (start, mut buf) = (clock::now_ns(), [0u8; 256]);
    // Inputs signed by each key: before the reload, and after it.
    let (mut by_old, mut by_new) = ([0u64; 2], [0u64; 2]);
    let (old_mac, new_mac) = (Mac::from_key(old), Mac::from_key(new));
    // The daemon run our states echo, from its first input on (bytes 24..32).
    let mut run = 0;
    for n in 1..=500u64 {
        clock::sleep_until(start + n * 5_000_000, 0);
        if n == 200 {
            std::fs::write(&key, new).unwrap();
            signal(&d, libc::SIGHUP);
        }
        let k: &[u8] = if n > 200 { new } else { old };
        let _ = s.send(&state_in_run(di, 7, run, n, clock::now_ns(), &x, Some(k)));
        // The 250 ms after the SIGHUP are not counted: the reload's moment.
        let phase = match n {
            ..200 => Some(0),
            251.. => Some(1),
            _ => None,
        };
        while let Ok(len) = s.recv(&mut buf) {
            let (body, tag) = buf[..len].split_at(len - 16);
            run = u64::from_le_bytes(body[24..32].try_into().unwrap());
            if let Some(i) = phase {
                by_old[i] += u64::from(old_mac.verify(body, tag));
                by_new[i] += u64::from(new_mac.verify(body, tag));
            }
        }
    }
    let (code, err) = stderr(d, 10.0);
    assert_eq!(code, Some(0), "{err}");
    assert!(by_old[0] > 150 && by_new[0] == 0, "{by_old:?} {by_new:?}");
    assert!(by_new[1] > 150 && by_old[1] == 0, "{by_old:?} {by_new:?}");
    assert!(
        err.lines()
            .any(|l| l.contains("config reloaded") && l.contains("link.key_file")),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(dir);
}
