//! What the OS refused of the real-time set-up, told in one line. None of it
//! is required to run: without SCHED_FIFO a thread runs on the normal
//! scheduler, without mlockall memory may page, and the run goes on with
//! best-effort timing (its verdict says what that cost). One line, at start,
//! naming every refusal, its consequence and the privilege that lifts it,
//! instead of one warning per thread that a reader has to put together.

use std::fmt;
use std::io;

/// One thing the OS refused.
#[derive(Debug)]
pub enum Refusal {
    /// The thread could not be pinned to its core.
    Pin {
        /// The thread, as its placement names it.
        thread: &'static str,
        /// Why, with the core.
        why: String,
    },
    /// SCHED_FIFO at `priority` was refused.
    Fifo {
        /// The thread.
        thread: &'static str,
        /// The priority asked for.
        priority: i32,
        /// The OS's error (EPERM without CAP_SYS_NICE or RLIMIT_RTPRIO).
        error: io::Error,
    },
    /// The timer slack was not set.
    TimerSlack {
        /// The thread.
        thread: &'static str,
        /// The OS's error.
        error: io::Error,
    },
    /// `mlockall` was refused (EPERM without CAP_IPC_LOCK and a zero
    /// RLIMIT_MEMLOCK; ENOMEM when the process is larger than the limit).
    Mlockall(io::Error),
}

impl fmt::Display for Refusal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Pin { thread, why } => write!(f, "{thread} thread: {why}, running unpinned"),
            Self::Fifo {
                thread,
                priority,
                error,
            } => write!(
                f,
                "{thread} thread: SCHED_FIFO {priority} refused ({error})"
            ),
            Self::TimerSlack { thread, error } => {
                write!(f, "{thread} thread: timer slack not set ({error})")
            }
            Self::Mlockall(error) => write!(f, "mlockall refused ({error})"),
        }
    }
}

/// The one line for `refused` (None when nothing was): each refusal, then
/// what the run does without it and what would lift it.
pub fn refusal_line(refused: &[Refusal]) -> Option<String> {
    if refused.is_empty() {
        return None;
    }
    let each: Vec<String> = refused.iter().map(ToString::to_string).collect();
    let fifo = refused
        .iter()
        .filter_map(|r| match r {
            Refusal::Fifo { priority, .. } => Some(*priority),
            _ => None,
        })
        .max();
    let mlock = refused.iter().any(|r| matches!(r, Refusal::Mlockall(_)));
    let mut without = Vec::new();
    let mut lift = Vec::new();
    if let Some(p) = fifo {
        without.push("on the normal scheduler".to_string());
        lift.push(format!(
            "CAP_SYS_NICE or an RLIMIT_RTPRIO of {p} (ulimit -r)"
        ));
    }
    if mlock {
        without.push("with pageable memory".to_string());
        lift.push("CAP_IPC_LOCK or an unlimited RLIMIT_MEMLOCK (ulimit -l)".to_string());
    }
    let mut line = format!("real-time set-up refused: {}", each.join("; "));
    if !without.is_empty() {
        line += &format!(
            "; the run goes on, {}, its timing best-effort (needs {}; packaging/rhcd.service grants them)",
            without.join(" and "),
            lift.join(", and ")
        );
    } else {
        line += "; the run goes on";
    }
    Some(line)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eperm() -> io::Error {
        io::Error::from_raw_os_error(libc::EPERM)
    }

    #[test]
    fn nothing_refused_is_no_line() {
        assert_eq!(refusal_line(&[]), None);
    }

    #[test]
    fn every_refusal_is_in_one_line_with_what_lifts_it() {
        let line = refusal_line(&[
            Refusal::Mlockall(io::Error::from_raw_os_error(libc::ENOMEM)),
            Refusal::Fifo {
                thread: "fast loop",
                priority: 80,
                error: eperm(),
            },
            Refusal::Fifo {
                thread: "plant",
                priority: 70,
                error: eperm(),
            },
        ])
        .unwrap();
        assert!(!line.contains('\n'), "{line}");
        assert!(
            line.starts_with(
                "real-time set-up refused: mlockall refused (Cannot allocate memory (os error 12)); \
                 fast loop thread: SCHED_FIFO 80 refused (Operation not permitted (os error 1)); \
                 plant thread: SCHED_FIFO 70 refused"
            ),
            "{line}"
        );
        assert!(
            line.contains(
                "the run goes on, on the normal scheduler and with pageable memory, its timing \
                 best-effort (needs CAP_SYS_NICE or an RLIMIT_RTPRIO of 80 (ulimit -r), and \
                 CAP_IPC_LOCK or an unlimited RLIMIT_MEMLOCK (ulimit -l)"
            ),
            "{line}"
        );
    }

    #[test]
    fn a_core_that_is_not_there_asks_for_no_privilege() {
        let line = refusal_line(&[Refusal::Pin {
            thread: "optimizer",
            why: "no core 7".into(),
        }])
        .unwrap();
        assert_eq!(
            line,
            "real-time set-up refused: optimizer thread: no core 7, running unpinned; the run goes on"
        );
    }
}
