//! A cap on the log lines of the crates rhcd runs on. RustDDS logs a
//! warning for each malformed packet it reads, and anyone who can reach its
//! ports can send those (202 000 in 5 s made 95 MiB of log). So each crate
//! but rhcd itself has its lines written at most [`LINES_PER_SECOND`] a
//! second; the lines left out are counted, and the count is written, as a
//! warning of `rhcd::log`, before that crate's next line written. rhcd's
//! own lines limit themselves where a peer can cause them (the control
//! socket's and the links' notes) and are never left out here.

use parking_lot::Mutex;
use std::collections::HashMap;
use std::io::Write;
use std::sync::Arc;
use std::time::{Duration, Instant};
use tracing_subscriber::fmt::MakeWriter;
use tracing_subscriber::fmt::writer::EitherWriter;

/// Lines of one crate written a second at most.
pub const LINES_PER_SECOND: u32 = 20;
/// The window the count is kept over.
const WINDOW: Duration = Duration::from_secs(1);

/// One crate's window: when it started, the lines written in it, and the
/// lines left out since the last count written.
struct Window {
    since: Instant,
    written: u32,
    left_out: u64,
}

/// `inner` with each other crate's lines capped ([`LINES_PER_SECOND`]).
#[derive(Clone)]
pub struct Limited<W> {
    inner: W,
    json: bool,
    windows: Arc<Mutex<HashMap<String, Window>>>,
}

impl<W> Limited<W> {
    /// Lines to `inner`; the counts written as JSON objects when `json`.
    pub fn new(inner: W, json: bool) -> Self {
        Self {
            inner,
            json,
            windows: Arc::default(),
        }
    }
}

/// The crate a target is of: its first path segment. A record of the
/// `log` crate (RustDDS logs through it) comes with the target `log`, its
/// own target a field: those crates share one count.
fn crate_of(target: &str) -> &str {
    target.split("::").next().unwrap_or(target)
}

/// How the count names `krate`.
fn named(krate: &str) -> &str {
    match krate {
        "log" => "the crates logging through `log` (RustDDS)",
        other => other,
    }
}

/// The line telling that `n` lines of `krate` were left out.
fn count_line(krate: &str, n: u64, json: bool) -> String {
    let message = format!(
        "{n} log lines of {} left out (at most {LINES_PER_SECOND} a second are written)",
        named(krate)
    );
    let now = humantime_now();
    if json {
        let v = serde_json::json!({
            "timestamp": now,
            "level": "WARN",
            "message": message,
            "crate": krate,
            "left_out": n,
            "target": "rhcd::log",
        });
        format!("{v}\n")
    } else {
        format!("{now}  WARN rhcd::log: {message} crate=\"{krate}\" left_out={n}\n")
    }
}

/// The time now as the log's timestamps show it (RFC 3339, UTC).
fn humantime_now() -> String {
    use tracing_subscriber::fmt::time::{FormatTime, SystemTime};
    let mut s = String::new();
    let _ = SystemTime.format_time(&mut tracing_subscriber::fmt::format::Writer::new(&mut s));
    s
}

impl<'a, W> MakeWriter<'a> for Limited<W>
where
    W: MakeWriter<'a>,
{
    type Writer = EitherWriter<W::Writer, std::io::Sink>;

    fn make_writer(&'a self) -> Self::Writer {
        EitherWriter::A(self.inner.make_writer())
    }

    fn make_writer_for(&'a self, meta: &tracing::Metadata<'_>) -> Self::Writer {
        let krate = crate_of(meta.target());
        if krate == "rhcd" {
            return EitherWriter::A(self.inner.make_writer_for(meta));
        }
        let now = Instant::now();
        let left_out = {
            let mut windows = self.windows.lock();
            if !windows.contains_key(krate) {
                let fresh = Window {
                    since: now,
                    written: 0,
                    left_out: 0,
                };
                windows.insert(krate.to_string(), fresh);
            }
            let w = windows.get_mut(krate).expect("inserted above");
            if now.duration_since(w.since) >= WINDOW {
                (w.since, w.written) = (now, 0);
            }
            if w.written >= LINES_PER_SECOND {
                w.left_out += 1;
                return EitherWriter::B(std::io::sink());
            }
            w.written += 1;
            std::mem::take(&mut w.left_out)
        };
        let mut writer = self.inner.make_writer_for(meta);
        if left_out > 0 {
            let _ = writer.write_all(count_line(krate, left_out, self.json).as_bytes());
        }
        EitherWriter::A(writer)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A writer into a shared buffer.
    #[derive(Clone, Default)]
    struct Buffer(Arc<Mutex<Vec<u8>>>);

    impl Write for Buffer {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            self.0.lock().extend_from_slice(b);
            Ok(b.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    impl<'a> MakeWriter<'a> for Buffer {
        type Writer = Buffer;
        fn make_writer(&'a self) -> Buffer {
            self.clone()
        }
    }

    #[test]
    fn another_crates_lines_are_capped_a_second_and_the_left_out_counted() {
        let buffer = Buffer::default();
        let limited = Limited::new(buffer.clone(), false);
        let subscriber = tracing_subscriber::fmt()
            .with_writer(limited)
            .with_ansi(false)
            .finish();
        tracing::subscriber::with_default(subscriber, || {
            for i in 0..1000 {
                tracing::warn!(target: "rustdds::network", "malformed packet {i}");
                tracing::info!(target: "rhcd::rt", "own line {i}");
            }
        });
        let text = String::from_utf8(buffer.0.lock().clone()).unwrap();
        let theirs = text.matches("malformed packet").count();
        let ours = text.matches("own line").count();
        // Within one second: the first 20 of theirs, every one of ours.
        assert_eq!((theirs, ours), (20, 1000), "{text}");
        assert!(!text.contains("left out"));
        // A window later the next line comes after the count of 980.
        let subscriber = tracing_subscriber::fmt()
            .with_writer(Limited {
                inner: buffer.clone(),
                json: false,
                windows: Arc::new(Mutex::new(HashMap::from([(
                    "rustdds".to_string(),
                    Window {
                        since: Instant::now() - WINDOW,
                        written: LINES_PER_SECOND,
                        left_out: 980,
                    },
                )]))),
            })
            .with_ansi(false)
            .finish();
        tracing::subscriber::with_default(subscriber, || {
            tracing::warn!(target: "rustdds::network", "malformed packet again");
        });
        let text = String::from_utf8(buffer.0.lock().clone()).unwrap();
        let tail: Vec<&str> = text.lines().rev().take(2).collect();
        assert!(tail[0].contains("malformed packet again"), "{tail:?}");
        assert!(
            tail[1].contains(
                "rhcd::log: 980 log lines of rustdds left out (at most 20 a second are written)"
            ),
            "{tail:?}"
        );
    }
}
