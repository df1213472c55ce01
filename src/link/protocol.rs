//! The wire format of the plant link, version 3 (`docs/protocol.md` is its
//! user-facing page): two fixed-size little-endian datagrams, a **state**
//! from the robot and an **input** from the daemon. Every field sits at a
//! fixed byte offset so that a client in any language can be written from
//! the page alone.
//!
//! Each datagram says who sent it (a session id drawn at random when a robot
//! or daemon starts), which model it is for (a hash of `model.kind` and the
//! dimensions n, m: a cart-pole's state has the double integrator's size, so
//! the size alone cannot tell them apart) and, with a shared key, carries a
//! MAC ([`super::mac`]) so that a process without the key cannot speak.
//! Each also names the other side's session (an input its robot session, a
//! state the daemon run it follows, [`StateDatagram::daemon_session`]), under
//! the MAC: a signed datagram recorded in one daemon run is useless in
//! another.
//!
//! Decoding checks everything a datagram claims before anything is used: its
//! magic and version first (so that a version-1 robot is told so, not that
//! its size is wrong), flags, model and dimensions, size, MAC, and that every
//! number is finite. A datagram that fails is refused whole.

use super::mac::{MAC_LEN, Mac};
use nalgebra::SVector;

/// The protocol version both sides must speak.
pub const VERSION: u16 = 3;
/// Magic of a state datagram (robot → daemon).
pub const STATE_MAGIC: [u8; 4] = *b"RHCS";
/// Magic of an input datagram (daemon → robot).
pub const INPUT_MAGIC: [u8; 4] = *b"RHCU";
/// Bytes before the state's numbers.
pub const STATE_HEADER: usize = 64;
/// Bytes before the input's numbers.
pub const INPUT_HEADER: usize = 72;
/// Input flag: stop, zero the actuators now (the input's u is zero too).
pub const FLAG_STOP: u16 = 1;
/// Either datagram: a MAC of [`MAC_LEN`] bytes follows the numbers.
pub const FLAG_MAC: u16 = 2;
/// The most numbers a datagram carries (states or inputs of a model).
pub const MAX_NUMBERS: usize = 64;
/// The largest datagram of either kind.
pub const MAX_DATAGRAM: usize = INPUT_HEADER + 8 * MAX_NUMBERS + MAC_LEN;

/// A 64-bit identity of a model: FNV-1a of its `model.kind` in UTF-8
/// (offset basis 0xcbf29ce484222325, prime 0x100000001b3), a few lines in
/// any language.
pub const fn model_id(kind: &str) -> u64 {
    let b = kind.as_bytes();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut i = 0;
    while i < b.len() {
        h ^= b[i] as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
        i += 1;
    }
    h
}

/// A robot's state, in the controller's coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateDatagram<const NX: usize> {
    /// The robot's session: drawn at random when it starts, never 0.
    pub session: u64,
    /// The daemon run this robot session follows: the `daemon_session` of
    /// the inputs it has taken, 0 before the first.
    pub daemon_session: u64,
    /// The robot's sequence number: newer states have larger numbers.
    pub seq: u64,
    /// The robot's clock when it measured the state, ns (echoed back);
    /// grows with every state of a session.
    pub stamp_ns: u64,
    /// The robot's latest measured round trip, ns; 0: none yet.
    pub rtt_ns: u64,
    /// The state.
    pub x: SVector<f64, NX>,
}

/// The daemon's input for the robot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InputDatagram<const NU: usize> {
    /// The daemon's session: drawn at random when it starts, never 0.
    pub daemon_session: u64,
    /// The robot session this input is for.
    pub robot_session: u64,
    /// The daemon's sequence number, one per tick, from 1 in each session.
    pub seq: u64,
    /// The `seq` of the newest state the daemon had when it computed this.
    pub answers: u64,
    /// That state's `stamp_ns`, echoed.
    pub stamp_ns: u64,
    /// The robot must zero its actuators when no input has arrived for this long, ns.
    pub timeout_ns: u64,
    /// Zero the actuators now (the daemon is in its safe state); u is zero.
    pub stop: bool,
    /// The input.
    pub u: SVector<f64, NU>,
}

#[path = "protocol_refused.rs"]
mod refused;
pub use refused::Refused;

fn u16_at(b: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([b[at], b[at + 1]])
}

fn u64_at(b: &[u8], at: usize) -> u64 {
    u64::from_le_bytes(b[at..at + 8].try_into().expect("8 bytes"))
}

fn put(b: &mut [u8], at: usize, bytes: &[u8]) {
    b[at..at + bytes.len()].copy_from_slice(bytes);
}

/// `N` finite f64 from offset `at`.
fn numbers<const N: usize>(b: &[u8], at: usize) -> Result<SVector<f64, N>, Refused> {
    let v = SVector::<f64, N>::from_fn(|i, _| f64::from_bits(u64_at(b, at + 8 * i)));
    if v.iter().all(|x| x.is_finite()) {
        Ok(v)
    } else {
        Err(Refused::NonFinite)
    }
}

fn put_numbers<const N: usize>(b: &mut [u8], at: usize, v: &SVector<f64, N>) {
    for (i, x) in v.iter().enumerate() {
        put(b, at + 8 * i, &x.to_le_bytes());
    }
}

/// One end's view of the link: its model (identity and dimensions) and its
/// key, if any. Both ends build the same from the same config.
#[derive(Clone, Debug)]
pub struct Wire {
    model: u64,
    n: u16,
    m: u16,
    mac: Option<Mac>,
}

impl Wire {
    /// The link of a model `kind` of `n` states and `m` inputs, signed with
    /// `mac` when given.
    pub fn new(kind: &str, n: usize, m: usize, mac: Option<Mac>) -> Self {
        assert!(
            n <= MAX_NUMBERS && m <= MAX_NUMBERS,
            "a model too large for the link"
        );
        Self {
            model: model_id(kind),
            n: n as u16,
            m: m as u16,
            mac,
        }
    }

    /// Signs and checks with `mac` from now on, if this end signs at all
    /// (a key read again on reload; a link without one keeps none).
    pub fn replace_key(&mut self, mac: Mac) {
        if self.mac.is_some() {
            self.mac = Some(mac);
        }
    }

    /// This end's model id.
    pub fn model_id(&self) -> u64 {
        self.model
    }

    /// The size of a state datagram.
    pub fn state_len(&self) -> usize {
        STATE_HEADER + 8 * self.n as usize + self.mac_len()
    }

    /// The size of an input datagram.
    pub fn input_len(&self) -> usize {
        INPUT_HEADER + 8 * self.m as usize + self.mac_len()
    }

    fn mac_len(&self) -> usize {
        if self.mac.is_some() { MAC_LEN } else { 0 }
    }

    /// Writes the common header (the MAC flag set when this end signs).
    fn head(&self, b: &mut [u8], magic: [u8; 4], flags: u16) {
        put(b, 0, &magic);
        put(b, 4, &VERSION.to_le_bytes());
        let mac = if self.mac.is_some() { FLAG_MAC } else { 0 };
        put(b, 6, &(flags | mac).to_le_bytes());
        put(b, 8, &self.n.to_le_bytes());
        put(b, 10, &self.m.to_le_bytes());
        put(b, 12, &0u32.to_le_bytes());
        put(b, 16, &self.model.to_le_bytes());
    }

    /// Signs `b[..body]` into the MAC's place; returns the datagram.
    fn seal<'a>(&self, b: &'a mut [u8], body: usize) -> &'a [u8] {
        if let Some(mac) = &self.mac {
            let tag = mac.tag(&b[..body]);
            put(b, body, &tag);
            return &b[..body + MAC_LEN];
        }
        &b[..body]
    }

    /// Checks the header, the size and the MAC; returns the flags.
    fn open(&self, b: &[u8], magic: [u8; 4], len: usize, defined: u16) -> Result<u16, Refused> {
        if b.len() < 8 {
            return Err(Refused::Size {
                got: b.len(),
                expected: len,
            });
        }
        if b[0..4] != magic {
            return Err(Refused::Magic);
        }
        let version = u16_at(b, 4);
        if version != VERSION {
            return Err(Refused::Version(version));
        }
        let flags = u16_at(b, 6);
        if flags & !(defined | FLAG_MAC) != 0 {
            return Err(Refused::Flags(flags & !(defined | FLAG_MAC)));
        }
        match (flags & FLAG_MAC != 0, self.mac.is_some()) {
            (false, true) => return Err(Refused::Unsigned),
            (true, false) => return Err(Refused::Signed),
            _ => {}
        }
        if b.len() < 24 {
            return Err(Refused::Size {
                got: b.len(),
                expected: len,
            });
        }
        let (n, m) = (u16_at(b, 8), u16_at(b, 10));
        if (n, m) != (self.n, self.m) {
            return Err(Refused::Dimensions {
                n,
                m,
                en: self.n,
                em: self.m,
            });
        }
        let model = u64_at(b, 16);
        if model != self.model {
            return Err(Refused::Model {
                got: model,
                expected: self.model,
            });
        }
        if b.len() != len {
            return Err(Refused::Size {
                got: b.len(),
                expected: len,
            });
        }
        let reserved = u32::from_le_bytes(b[12..16].try_into().expect("4"));
        if reserved != 0 {
            return Err(Refused::Reserved(reserved));
        }
        if let Some(mac) = &self.mac
            && !mac.verify(&b[..len - MAC_LEN], &b[len - MAC_LEN..])
        {
            return Err(Refused::Mac);
        }
        Ok(flags)
    }

    /// Writes the state `d` into `b` and returns the datagram.
    pub fn encode_state<'a, const NX: usize>(
        &self,
        d: &StateDatagram<NX>,
        b: &'a mut [u8],
    ) -> &'a [u8] {
        self.head(b, STATE_MAGIC, 0);
        put(b, 24, &d.session.to_le_bytes());
        put(b, 32, &d.daemon_session.to_le_bytes());
        put(b, 40, &d.seq.to_le_bytes());
        put(b, 48, &d.stamp_ns.to_le_bytes());
        put(b, 56, &d.rtt_ns.to_le_bytes());
        put_numbers(b, STATE_HEADER, &d.x);
        self.seal(b, STATE_HEADER + 8 * NX)
    }

    /// Reads a state, refusing it whole if any check fails.
    pub fn decode_state<const NX: usize>(&self, b: &[u8]) -> Result<StateDatagram<NX>, Refused> {
        self.open(b, STATE_MAGIC, self.state_len(), 0)?;
        let session = u64_at(b, 24);
        if session == 0 {
            return Err(Refused::Session);
        }
        Ok(StateDatagram {
            session,
            daemon_session: u64_at(b, 32),
            seq: u64_at(b, 40),
            stamp_ns: u64_at(b, 48),
            rtt_ns: u64_at(b, 56),
            x: numbers(b, STATE_HEADER)?,
        })
    }

    /// Writes the input `d` into `b` and returns the datagram. A STOP
    /// carries zeros whatever `d.u` holds.
    pub fn encode_input<'a, const NU: usize>(
        &self,
        d: &InputDatagram<NU>,
        b: &'a mut [u8],
    ) -> &'a [u8] {
        self.head(b, INPUT_MAGIC, if d.stop { FLAG_STOP } else { 0 });
        put(b, 24, &d.daemon_session.to_le_bytes());
        put(b, 32, &d.robot_session.to_le_bytes());
        put(b, 40, &d.seq.to_le_bytes());
        put(b, 48, &d.answers.to_le_bytes());
        put(b, 56, &d.stamp_ns.to_le_bytes());
        put(b, 64, &d.timeout_ns.to_le_bytes());
        let u = if d.stop { SVector::zeros() } else { d.u };
        put_numbers(b, INPUT_HEADER, &u);
        self.seal(b, INPUT_HEADER + 8 * NU)
    }

    /// Reads an input, refusing it whole if any check fails.
    pub fn decode_input<const NU: usize>(&self, b: &[u8]) -> Result<InputDatagram<NU>, Refused> {
        let flags = self.open(b, INPUT_MAGIC, self.input_len(), FLAG_STOP)?;
        let daemon_session = u64_at(b, 24);
        if daemon_session == 0 {
            return Err(Refused::Session);
        }
        Ok(InputDatagram {
            daemon_session,
            robot_session: u64_at(b, 32),
            seq: u64_at(b, 40),
            answers: u64_at(b, 48),
            stamp_ns: u64_at(b, 56),
            timeout_ns: u64_at(b, 64),
            stop: flags & FLAG_STOP != 0,
            u: numbers(b, INPUT_HEADER)?,
        })
    }
}

/// A random session id (never 0), from the OS.
pub fn new_session_id() -> u64 {
    let mut b = [0u8; 8];
    loop {
        // SAFETY: writes at most 8 bytes into `b`.
        let got = unsafe { libc::getrandom(b.as_mut_ptr().cast(), 8, 0) };
        let id = u64::from_le_bytes(b);
        if got == 8 && id != 0 {
            return id;
        }
    }
}

#[cfg(test)]
#[path = "protocol_tests.rs"]
mod tests;
