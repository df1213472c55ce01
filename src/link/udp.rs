//! The UDP transport: the daemon binds `link.listen`, takes state datagrams
//! from allowed sources and answers the newest one's source with inputs,
//! all from one thread on one non-blocking socket.

use super::arrival::{recv_stamped, stamp_arrivals};
use super::protocol::{MAX_DATAGRAM, Refused, StateDatagram, Wire};
use std::cell::Cell;
use std::io;
use std::net::{IpAddr, SocketAddr, UdpSocket};
use std::os::fd::AsRawFd;

/// What one receive brought.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Received<const NX: usize> {
    /// A well-formed state from an allowed source, and when it arrived
    /// (the daemon's monotonic clock, ns: see [`super::arrival`]).
    State(StateDatagram<NX>, SocketAddr, u64),
    /// A datagram refused by the protocol's checks.
    Refused(Refused, SocketAddr),
    /// Datagrams from sources not in the allowed list: this many since the
    /// last told, the first of them from this address.
    Disallowed(SocketAddr, u64),
    /// No datagram waiting.
    Nothing,
}

/// Datagrams from sources not allowed that one receive skips at most before
/// it returns: a flood of them is drained without a wait between two, but
/// the link thread still gets back to its sends and its read budget.
const SKIP_AT_MOST: u64 = 8;

/// The receive buffer asked for, bytes: a flood fills it between two drains
/// (the link thread sends for up to a quarter tick), and a full one drops
/// the robot's states with the rest.
const RECEIVE_BUFFER: libc::c_int = 4 << 20;

/// The daemon's end of the link.
pub struct UdpLink {
    socket: UdpSocket,
    allow: Vec<IpAddr>,
    /// Datagrams from sources not allowed skipped and not yet told, and
    /// the first one's source.
    skipped: Cell<(u64, Option<SocketAddr>)>,
}

impl UdpLink {
    /// Binds `listen`, non-blocking; states are taken from the addresses in
    /// `allow` only (IPv4 sources seen through an IPv6 socket count as IPv4).
    pub fn bind(listen: SocketAddr, allow: &[IpAddr]) -> io::Result<Self> {
        let socket = UdpSocket::bind(listen)?;
        socket.set_nonblocking(true)?;
        grow_receive_buffer(&socket);
        if !stamp_arrivals(&socket) {
            tracing::warn!(
                "link.listen {listen}: the kernel does not stamp arrivals (SO_TIMESTAMPNS); states are timed when read, so a stall of the daemon counts as its robot's silence"
            );
        }
        Ok(Self {
            socket,
            allow: allow.to_vec(),
            skipped: Cell::new((0, None)),
        })
    }

    /// Waits at most `timeout_ns` for a datagram to arrive.
    pub fn wait(&self, timeout_ns: u64) {
        crate::os::wait_readable(&self.socket, timeout_ns);
    }

    /// Takes one waiting datagram, if any, and checks it. `buf` has room for
    /// one byte more than the largest datagram, so that a longer one shows
    /// as too long instead of being cut to size.
    pub fn receive<const NX: usize>(
        &self,
        wire: &Wire,
        buf: &mut [u8; MAX_DATAGRAM + 1],
    ) -> Received<NX> {
        // Datagrams from sources not allowed are skipped here, many in one
        // call, and told as one count when the socket is empty (or the count
        // is large): a flood of them costs a receive each, no wait between.
        let (len, from, at) = loop {
            let (skipped, first) = self.skipped.get();
            let Ok((len, from, at)) = recv_stamped(&self.socket, buf) else {
                return self.tell_skipped().unwrap_or(Received::Nothing);
            };
            let ip = match from.ip() {
                IpAddr::V6(v6) => v6.to_ipv4_mapped().map_or(IpAddr::V6(v6), IpAddr::V4),
                v4 => v4,
            };
            if self.allow.contains(&ip) {
                break (len, from, at);
            }
            self.skipped.set((skipped + 1, first.or(Some(from))));
            if skipped + 1 >= SKIP_AT_MOST {
                return self.tell_skipped().expect("one skipped");
            }
        };
        match wire.decode_state::<NX>(&buf[..len]) {
            Ok(state) => Received::State(state, from, at),
            Err(why) => Received::Refused(why, from),
        }
    }

    /// The skipped datagrams not yet told, if any, as one [`Received::Disallowed`].
    fn tell_skipped<const NX: usize>(&self) -> Option<Received<NX>> {
        let (n, first) = self.skipped.replace((0, None));
        Some(Received::Disallowed(first?, n))
    }

    /// Sends `bytes` to `to`; never blocks (a full socket buffer is an error).
    pub fn send(&self, bytes: &[u8], to: SocketAddr) -> io::Result<usize> {
        self.socket.send_to(bytes, to)
    }
}

/// Asks for a [`RECEIVE_BUFFER`] of receive buffer: past `net.core.rmem_max`
/// when the process may (SO_RCVBUFFORCE, CAP_NET_ADMIN), else up to it. A
/// refusal keeps the default: the link still works, a flood costs sooner.
fn grow_receive_buffer(socket: &UdpSocket) {
    let size = RECEIVE_BUFFER;
    let set = |option| {
        // SAFETY: a valid socket, an int option of its size.
        unsafe {
            libc::setsockopt(
                socket.as_raw_fd(),
                libc::SOL_SOCKET,
                option,
                (&size as *const libc::c_int).cast(),
                std::mem::size_of::<libc::c_int>() as libc::socklen_t,
            ) == 0
        }
    };
    if !set(libc::SO_RCVBUFFORCE) {
        set(libc::SO_RCVBUF);
    }
}
