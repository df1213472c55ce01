//! The plant link: how the daemon reaches a robot in another process.
//!
//! [`protocol`] is the wire format (fixed-size little-endian datagrams,
//! `docs/protocol.md`), [`mac`] its optional signature and [`udp`] the one
//! transport so far. A transport is two things to the daemon: a receive
//! side that turns datagrams into samples, and a send side that the link
//! thread calls once a tick. Everything transport-independent about which
//! datagram counts — one session holds the link, the newest of it wins — is
//! [`session`], which daemon run a state belongs to is [`run`], and how a
//! robot's angles are read is [`setup`], so that a
//! second transport (shared memory, Zenoh) reuses them and the fast loop
//! does not change.

pub mod arrival;
pub mod key;
pub mod mac;
pub mod notes;
pub mod protocol;
pub mod run;
pub mod session;
pub mod setup;
pub mod udp;
