//! When a datagram arrived, not when it was read: the kernel stamps each
//! one on arrival (SO_TIMESTAMPNS), and the receive returns that stamp with
//! the datagram. After the daemon itself stalls (a host that stops it for
//! tens of ms), the datagrams queued meanwhile are read together; timed by
//! their reading, a robot's own states queued behind an intruder's would
//! look like its silence, and the intruder could take its session.
//!
//! The kernel's stamp is on CLOCK_REALTIME; the daemon times everything on
//! CLOCK_MONOTONIC. The datagram's age (the realtime clock now less its
//! stamp) is taken from the monotonic clock now, so that only a step of the
//! realtime clock between arrival and reading (rare, and then the age is
//! cut to 0: read time, as without a stamp) can blur it.

use crate::os::clock::now_ns;
use std::io;
use std::net::{Ipv4Addr, Ipv6Addr, SocketAddr, SocketAddrV4, SocketAddrV6, UdpSocket};
use std::os::fd::AsRawFd;

/// Asks the kernel to stamp each datagram's arrival on `socket`. Refused,
/// datagrams are timed when read, as before.
pub fn stamp_arrivals(socket: &UdpSocket) -> bool {
    let on: libc::c_int = 1;
    // SAFETY: a valid socket, an int option of its size.
    unsafe {
        libc::setsockopt(
            socket.as_raw_fd(),
            libc::SOL_SOCKET,
            libc::SO_TIMESTAMPNS,
            (&on as *const libc::c_int).cast(),
            std::mem::size_of::<libc::c_int>() as libc::socklen_t,
        ) == 0
    }
}

/// Receives one datagram into `buf` without waiting: its length, its
/// source and when it arrived (CLOCK_MONOTONIC, ns).
pub fn recv_stamped(socket: &UdpSocket, buf: &mut [u8]) -> io::Result<(usize, SocketAddr, u64)> {
    // SAFETY: zeroed plain C structs are valid values.
    let mut from: libc::sockaddr_storage = unsafe { std::mem::zeroed() };
    // Room for one timespec control message (and some to spare).
    let mut control = [0u64; 8];
    let mut iov = libc::iovec {
        iov_base: buf.as_mut_ptr().cast(),
        iov_len: buf.len(),
    };
    // SAFETY: as above.
    let mut msg: libc::msghdr = unsafe { std::mem::zeroed() };
    msg.msg_name = (&mut from as *mut libc::sockaddr_storage).cast();
    msg.msg_namelen = std::mem::size_of::<libc::sockaddr_storage>() as libc::socklen_t;
    msg.msg_iov = &mut iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control.as_mut_ptr().cast();
    msg.msg_controllen = std::mem::size_of_val(&control) as _;
    // SAFETY: every pointer in `msg` points at a live buffer of the length given.
    let len = unsafe { libc::recvmsg(socket.as_raw_fd(), &mut msg, libc::MSG_DONTWAIT) };
    if len < 0 {
        return Err(io::Error::last_os_error());
    }
    let read_at = now_ns();
    let from = socket_addr(&from).ok_or_else(|| io::Error::other("a source of no IP family"))?;
    Ok((len as usize, from, arrival(&msg, read_at)))
}

/// The arrival on the monotonic clock of the datagram `msg` read at
/// `read_at`: `read_at` less its age, or `read_at` when it has no stamp.
fn arrival(msg: &libc::msghdr, read_at: u64) -> u64 {
    // SAFETY: the CMSG macros walk the control buffer `recvmsg` filled,
    // within its returned length.
    let stamp = unsafe {
        let mut c = libc::CMSG_FIRSTHDR(msg);
        let mut stamp = None;
        while !c.is_null() {
            if (*c).cmsg_level == libc::SOL_SOCKET && (*c).cmsg_type == libc::SCM_TIMESTAMPNS {
                stamp = Some(std::ptr::read_unaligned(
                    libc::CMSG_DATA(c).cast::<libc::timespec>(),
                ));
            }
            c = libc::CMSG_NXTHDR(msg, c);
        }
        stamp
    };
    let Some(ts) = stamp else { return read_at };
    let stamped = ts.tv_sec as i128 * 1_000_000_000 + ts.tv_nsec as i128;
    let age = (realtime_ns() - stamped).clamp(0, read_at as i128);
    read_at - age as u64
}

/// Nanoseconds on CLOCK_REALTIME.
fn realtime_ns() -> i128 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid out-pointer.
    unsafe { libc::clock_gettime(libc::CLOCK_REALTIME, &mut ts) };
    ts.tv_sec as i128 * 1_000_000_000 + ts.tv_nsec as i128
}

/// A C socket address as Rust's (None: not IPv4 or IPv6).
fn socket_addr(s: &libc::sockaddr_storage) -> Option<SocketAddr> {
    match s.ss_family as libc::c_int {
        libc::AF_INET => {
            // SAFETY: the family says it is a sockaddr_in, which fits in storage.
            let a = unsafe { &*(s as *const libc::sockaddr_storage).cast::<libc::sockaddr_in>() };
            let ip = Ipv4Addr::from(u32::from_be(a.sin_addr.s_addr));
            Some(SocketAddrV4::new(ip, u16::from_be(a.sin_port)).into())
        }
        libc::AF_INET6 => {
            // SAFETY: as above, a sockaddr_in6.
            let a = unsafe { &*(s as *const libc::sockaddr_storage).cast::<libc::sockaddr_in6>() };
            let ip = Ipv6Addr::from(a.sin6_addr.s6_addr);
            let port = u16::from_be(a.sin6_port);
            Some(SocketAddrV6::new(ip, port, a.sin6_flowinfo, a.sin6_scope_id).into())
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::{recv_stamped, stamp_arrivals};
    use crate::os::clock::{now_ns, sleep_ns};
    use std::net::UdpSocket;

    #[test]
    fn a_datagram_read_late_is_timed_when_it_arrived() {
        let rx = UdpSocket::bind("127.0.0.1:0").unwrap();
        assert!(stamp_arrivals(&rx));
        let tx = UdpSocket::bind("127.0.0.1:0").unwrap();
        // The kernel turns its stamping on a moment after the first socket
        // asks (deferred work): until then it stamps on reading. The daemon
        // asks at its bind, long before its robot's first state.
        sleep_ns(100_000_000);
        let sent = now_ns();
        tx.send_to(b"first", rx.local_addr().unwrap()).unwrap();
        // Read 50 ms later, as after a stall of the reader.
        sleep_ns(50_000_000);
        let mut buf = [0u8; 16];
        let (len, from, at) = recv_stamped(&rx, &mut buf).unwrap();
        let read = now_ns();
        assert_eq!(
            (&buf[..len], from),
            (&b"first"[..], tx.local_addr().unwrap())
        );
        assert!(at >= sent, "arrived {at} before it was sent {sent}");
        assert!(
            at - sent < 20_000_000 && read - at > 40_000_000,
            "arrival {} ms after sending, read {} ms after arrival",
            (at - sent) as f64 / 1e6,
            (read - at) as f64 / 1e6
        );
        let e = recv_stamped(&rx, &mut buf).unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::WouldBlock);
    }
}
