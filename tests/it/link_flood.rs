//! A flood of datagrams from an address not in `link.allow`, 150 000 a
//! second from two threads, while `rhcd plant` drives config/external.toml: the
//! daemon skips them many to a receive, so the robot's states still get
//! through and the link is never lost; every one it read is counted.

use crate::common::*;
use crate::daemon::RT_LOCK;
use crate::lifecycle::{final_summary, wait_with_deadline};
use crate::run_assert::assert_run;
use std::net::UdpSocket;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

#[test]
fn a_flood_from_a_disallowed_address_loses_no_state() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = std::env::temp_dir().join(format!("rhcd-flood-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let port = UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let text = std::fs::read_to_string(repo_file("config/external.toml")).unwrap();
    let config = dir.join("external.toml");
    // A full receive buffer (4 MiB asked, 8 MiB given) holds 10 082 such
    // datagrams (counted here by filling one and reading it back): some 17 ms
    // of this flood, which a robot's state read behind it has aged by. The
    // default 10 ms sample age then trips on any pause of the fast core that
    // lets the buffer fill (one trip, recovered, in a CI run); 30 ms leaves
    // room for that queue, and the test asserts that none of the robot's
    // states is lost in it.
    let text = format!(
        "{}\n[safety]\nmax_sample_age = 0.03\n",
        text.replace("127.0.0.1:7600", &format!("127.0.0.1:{port}"))
    );
    std::fs::write(&config, text).unwrap();
    let c = config.to_str().unwrap();
    let mut daemon = spawn_rhcd(&[
        "run",
        "--config",
        c,
        "--duration",
        "7",
        "--log-format",
        "json",
    ]);
    std::thread::sleep(Duration::from_millis(300));
    let mut robot = spawn_rhcd(&["plant", "--config", c, "--duration", "8"]);
    std::thread::sleep(Duration::from_millis(1500));
    // 127.0.0.2 is loopback too, but not in link.allow: a state-sized datagram.
    let stop = Arc::new(AtomicBool::new(false));
    // Two senders, each paced to 75 000 datagrams a second: 150 000 a
    // second, 150 times the robot's own. Unpaced, they sent 220 000 to
    // 240 000 a second on this 2-core VM, and in 2 of 3 quiet runs the
    // daemon's fast loop then woke up to 31-51 ms late and the kernel
    // dropped 0.7 % of the flood: reading all of it took the link thread
    // some 95 % of the fast core, and the kernel's real-time throttling
    // then held the core's real-time threads for the rest of the second
    // (docs/design.md). The link thread now reads for at most three
    // quarters of each tick, some 180 000 a second at 4 µs each; a faster
    // flood is dropped by the kernel, the robot's states with it, so the
    // flood stays below that for its states to be counted.
    const PER_SENDER: f64 = 75_000.0;
    let flooders: Vec<_> = (0..2)
        .map(|_| {
            let flooding = stop.clone();
            std::thread::spawn(move || {
                let s = UdpSocket::bind("127.0.0.2:0").unwrap();
                s.connect(("127.0.0.1", port)).unwrap();
                let bytes = [0u8; 80];
                let (mut sent, start) = (0u64, Instant::now());
                while !flooding.load(Ordering::Relaxed) {
                    if sent as f64 > start.elapsed().as_secs_f64() * PER_SENDER {
                        std::thread::sleep(Duration::from_micros(200));
                        continue;
                    }
                    sent += u64::from(s.send(&bytes).is_ok());
                }
                (sent, start.elapsed().as_secs_f64())
            })
        })
        .collect();
    // The link thread's share of its core over 3 s of the flood, from the
    // kernel's own accounting (its run time in ns): its reading is capped at
    // three quarters of each tick, so that the real-time threads of the fast
    // core stay below the kernel's throttling (95 % of each second), which
    // otherwise holds the fast loop for up to 50 ms.
    std::thread::sleep(Duration::from_millis(500));
    let pid = daemon.id();
    let (t0, c0) = (Instant::now(), run_ns(pid, "rhcd-link"));
    std::thread::sleep(Duration::from_secs(3));
    let (t1, c1) = (Instant::now(), run_ns(pid, "rhcd-link"));
    std::thread::sleep(Duration::from_millis(500));
    stop.store(true, Ordering::Relaxed);
    let (mut sent, mut seconds) = (0, 0.0f64);
    for f in flooders {
        let (n, s) = f.join().unwrap();
        (sent, seconds) = (sent + n, seconds.max(s));
    }
    let status = wait_with_deadline(&mut daemon, 15.0).expect("ran its duration");
    let mut stderr = String::new();
    std::io::Read::read_to_string(daemon.stderr.as_mut().unwrap(), &mut stderr).unwrap();
    assert_eq!(status.code(), Some(0), "{stderr}");
    let _ = wait_with_deadline(&mut robot, 5.0);
    let s = final_summary(&stderr);
    let rejected = s["rejected_datagrams"].as_u64().unwrap();
    eprintln!(
        "flood: {sent} datagrams in {seconds:.2} s ({:.0}/s), {rejected} read and refused",
        sent as f64 / seconds
    );
    assert!(
        sent as f64 / seconds > 50_000.0,
        "a flood: {sent} in {seconds} s"
    );
    assert_run!(s, s["link_losses"] == 0);
    assert_run!(s, s["safety_trips"] == 0);
    // None lost in a full receive buffer (at most one in a thousand): where
    // a flood's datagrams are dropped by the kernel, the robot's states are
    // dropped with them. Read one at a time, with a wait before each, some
    // 20 000 of 2.3 million were lost here.
    assert_run!(
        s,
        rejected <= sent && rejected >= sent - sent / 1000,
        "{rejected} of {sent}"
    );
    let share = (c1 - c0) as f64 / (t1 - t0).as_nanos() as f64;
    assert_run!(
        s,
        share < 0.85,
        "the link thread ran {:.0} % of its core",
        share * 100.0
    );
    assert!(
        stderr.contains("127.0.0.2"),
        "the first one is logged: {stderr}"
    );
    let _ = std::fs::remove_dir_all(dir);
}

/// The time the thread `name` of process `pid` has run so far, ns (the
/// first field of its /proc schedstat).
fn run_ns(pid: u32, name: &str) -> u64 {
    for task in std::fs::read_dir(format!("/proc/{pid}/task")).unwrap() {
        let dir = task.unwrap().path();
        if std::fs::read_to_string(dir.join("comm")).unwrap().trim() == name {
            let stat = std::fs::read_to_string(dir.join("schedstat")).unwrap();
            return stat.split(' ').next().unwrap().parse().unwrap();
        }
    }
    panic!("no thread {name} in process {pid}");
}
