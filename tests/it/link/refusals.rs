//! A signed link refuses what a process without the key, a robot of another
//! model or of version 2 sends, each counted and its reason logged once,
//! while the robot with the key is controlled throughout.

use super::minimal::double_integrator_config;
use super::{finish, free_port, input_v3, scratch, state_in_run, state_v3};
use crate::common::spawn_rhcd;
use crate::daemon::RT_LOCK;
use crate::lifecycle::final_summary;
use rhcd::link::protocol::model_id;
use rhcd::os::clock;
use std::net::UdpSocket;

#[test]
fn a_wrong_mac_another_model_and_version_2_are_refused_with_their_reasons() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("refusals");
    let key = b"a key of thirty-two bytes, kept.";
    let key_file = dir.join("link.key");
    std::fs::write(&key_file, key).unwrap();
    super::key_file::owner_only(&key_file);
    let port = free_port();
    let config = double_integrator_config(&dir, port, key_file.to_str().unwrap());
    let d = spawn_rhcd(&[
        "run",
        "--config",
        &config,
        "--duration",
        "3",
        "--log-format",
        "json",
    ]);
    std::thread::sleep(std::time::Duration::from_millis(300));

    let s = UdpSocket::bind("127.0.0.1:0").unwrap();
    s.connect(("127.0.0.1", port)).unwrap();
    s.set_nonblocking(true).unwrap();
    let di = (model_id("double_integrator"), 2);
    let x = [1.0, 0.0, -1.0, 0.0];
    let (start, mut bad, mut inputs, mut buf) = (clock::now_ns(), 0u64, 0u64, [0u8; 256]);
    // The daemon run our states echo, from its first input on.
    let mut run = 0;
    // Until after the daemon has ended (3 s from its first state).
    for n in 1..=800u64 {
        clock::sleep_until(start + n * 5_000_000, 0);
        let now = clock::now_ns();
        let _ = s.send(&state_in_run(di, 7, run, n, now, &x, Some(key)));
        if (60..500).contains(&n) && n % 2 == 0 {
            let other_key = state_v3(di, 7, n, now, &x, Some(b"another key, as long as the one"));
            let unsigned = state_v3(di, 7, n, now, &x, None);
            // A cart-pole's state has the double integrator's size.
            let cartpole = (model_id("cartpole"), 2);
            let other_model = state_v3(cartpole, 7, n, now, &x, Some(key));
            let other_sizes = state_v3((model_id("cartpole"), 1), 7, n, now, &x, Some(key));
            // Version 2: no daemon run after the session id, 8 bytes
            // shorter, signed with the right key.
            let mut v2 = state_v3(di, 7, n, now, &x, None);
            v2.drain(32..40);
            v2[4] = 2;
            v2[6] = 2;
            let tag = rhcd::link::mac::Mac::from_key(key).tag(&v2);
            v2.extend(tag);
            for d in [other_key, unsigned, other_model, other_sizes, v2] {
                s.send(&d).unwrap();
                bad += 1;
            }
        }
        while let Ok(len) = s.recv(&mut buf) {
            // Signed: 72 + 16 + 16 bytes, flag bit 1.
            assert_eq!(len, 104);
            let (flags, daemon_run, robot, ..) = input_v3(&buf[..len], 2);
            assert_eq!((flags & 2, robot), (2, 7));
            run = daemon_run;
            inputs += 1;
        }
    }
    let log = finish(d, 20.0);
    let sum = final_summary(&log);
    assert_eq!(sum["rejected_datagrams"], bad, "{sum}");
    assert_eq!(bad, 5 * 220);
    assert_eq!(sum["safety_trips"], 0, "{sum}");
    assert_eq!(sum["link_losses"], 0, "{sum}");
    assert!(inputs > 400, "{inputs} inputs");
    for reason in [
        "wrong MAC",
        "no MAC, but link.key_file is set",
        "model id 0x4de7f6e6349f59c1, expected 0xff7dc44756b6a3d4",
        "a model of 4 states and 1 inputs, expected 4 and 2",
        "protocol version 2; this end speaks version 3 only",
    ] {
        assert_eq!(
            log.matches(reason).count(),
            1,
            "{reason:?} logged once: {log}"
        );
    }
    let _ = std::fs::remove_dir_all(dir);
}
