//! What rhcd asks of the operating system, below every driver: the monotonic
//! clock and absolute-deadline sleeps ([`clock`]), where a thread runs and at
//! what priority ([`Placement`]), and the process's memory ([`lock_memory`],
//! its resident size). The daemon's threads (`rt`) and the robot side of the
//! link (`robot`) both keep wall-clock time and place their threads with it,
//! so neither reaches into the other for them.

mod bounded_read;
pub mod clock;
mod memory;
mod placement;
mod poll;
mod refusal;

pub use bounded_read::{BoundedReadError, read_regular};
pub use memory::{lock_memory, rss_kib, rss_peak_kib};
pub use placement::{Placement, keep_threads_off};
pub use poll::wait_readable;
pub use refusal::{Refusal, refusal_line};
