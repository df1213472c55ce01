//! The daemon as a long-running service: its control socket and what it
//! accepts there, `rhcd ctl`, and the check of a reload (what it may change
//! is declared once, as [`crate::config::Reloadable`]). The daemon side that
//! carries the commands out is `rt::controls`; systemd's notify protocol is
//! `rt::notify`.

pub mod client;
pub mod command;
pub mod last_resort;
pub mod reload;
pub mod socket;

pub use command::{Command, Reply};
pub use socket::{ControlSocket, SocketError};
