//! The UDP transport: the daemon binds `link.listen`, takes state datagrams
//! from allowed sources and answers the newest one's source with inputs,
//! all from one thread on one non-blocking socket.

use super::protocol::{MAX_DATAGRAM, Refused, StateDatagram, Wire};
use std::io;
use std::net::{IpAddr, SocketAddr, UdpSocket};
use std::os::fd::AsRawFd;

/// Waits at most `timeout_ns` for `socket` to have a datagram (ppoll: a
/// high-resolution timeout, where a socket's own receive timeout counts in
/// scheduler ticks of several ms). Returns early on a signal too.
pub fn wait_readable(socket: &UdpSocket, timeout_ns: u64) {
    let mut fd = libc::pollfd {
        fd: socket.as_raw_fd(),
        events: libc::POLLIN,
        revents: 0,
    };
    let ts = libc::timespec {
        tv_sec: (timeout_ns / 1_000_000_000) as libc::time_t,
        tv_nsec: (timeout_ns % 1_000_000_000) as libc::c_long,
    };
    // SAFETY: one valid pollfd, a valid timespec, no signal mask.
    unsafe { libc::ppoll(&mut fd, 1, &ts, std::ptr::null()) };
}

/// What one receive brought.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Received<const NX: usize> {
    /// A well-formed state from an allowed source.
    State(StateDatagram<NX>, SocketAddr),
    /// A datagram refused by the protocol's checks.
    Refused(Refused, SocketAddr),
    /// A datagram from a source not in the allowed list.
    Disallowed(SocketAddr),
    /// No datagram waiting.
    Nothing,
}

/// The daemon's end of the link.
pub struct UdpLink {
    socket: UdpSocket,
    allow: Vec<IpAddr>,
}

impl UdpLink {
    /// Binds `listen`, non-blocking; states are taken from the addresses in
    /// `allow` only (IPv4 sources seen through an IPv6 socket count as IPv4).
    pub fn bind(listen: SocketAddr, allow: &[IpAddr]) -> io::Result<Self> {
        let socket = UdpSocket::bind(listen)?;
        socket.set_nonblocking(true)?;
        Ok(Self {
            socket,
            allow: allow.to_vec(),
        })
    }

    /// Waits at most `timeout_ns` for a datagram to arrive.
    pub fn wait(&self, timeout_ns: u64) {
        wait_readable(&self.socket, timeout_ns);
    }

    /// Takes one waiting datagram, if any, and checks it. `buf` has room for
    /// one byte more than the largest datagram, so that a longer one shows
    /// as too long instead of being cut to size.
    pub fn receive<const NX: usize>(
        &self,
        wire: &Wire,
        buf: &mut [u8; MAX_DATAGRAM + 1],
    ) -> Received<NX> {
        let Ok((len, from)) = self.socket.recv_from(buf) else {
            return Received::Nothing;
        };
        let ip = match from.ip() {
            IpAddr::V6(v6) => v6.to_ipv4_mapped().map_or(IpAddr::V6(v6), IpAddr::V4),
            v4 => v4,
        };
        if !self.allow.contains(&ip) {
            return Received::Disallowed(from);
        }
        match wire.decode_state::<NX>(&buf[..len]) {
            Ok(state) => Received::State(state, from),
            Err(why) => Received::Refused(why, from),
        }
    }

    /// Sends `bytes` to `to`; never blocks (a full socket buffer is an error).
    pub fn send(&self, bytes: &[u8], to: SocketAddr) -> io::Result<usize> {
        self.socket.send_to(bytes, to)
    }
}
