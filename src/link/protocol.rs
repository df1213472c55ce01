//! The wire format of the plant link (`docs/protocol.md` is its user-facing
//! page): two fixed-size little-endian datagrams, a **state** from the robot
//! and an **input** from the daemon. Every field sits at a fixed byte offset
//! so that a client in any language can be written from the page alone.
//!
//! Decoding checks everything a datagram claims before anything is used:
//! its size for this model, its magic, its version, that no reserved flag is
//! set and that every number is finite. A datagram that fails is refused
//! whole; nothing of it reaches the controller.

use nalgebra::SVector;

/// The protocol version both sides must speak.
pub const VERSION: u16 = 1;
/// Magic of a state datagram (robot → daemon).
pub const STATE_MAGIC: [u8; 4] = *b"RHCS";
/// Magic of an input datagram (daemon → robot).
pub const INPUT_MAGIC: [u8; 4] = *b"RHCU";
/// Bytes before the state's numbers: magic, version, flags, seq, stamp, rtt.
pub const STATE_HEADER: usize = 32;
/// Bytes before the input's numbers: magic, version, flags, seq, answers,
/// stamp, timeout.
pub const INPUT_HEADER: usize = 40;
/// Input flag: stop, zero the actuators now.
pub const FLAG_STOP: u16 = 1;
/// The largest datagram of either kind for any model of rhcd (5 states).
pub const MAX_DATAGRAM: usize = 80;

/// The size of a state datagram carrying `nx` numbers.
pub const fn state_len(nx: usize) -> usize {
    STATE_HEADER + 8 * nx
}

/// The size of an input datagram carrying `nu` numbers.
pub const fn input_len(nu: usize) -> usize {
    INPUT_HEADER + 8 * nu
}

/// A robot's state, in the controller's coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateDatagram<const NX: usize> {
    /// The robot's sequence number: newer states have larger numbers.
    pub seq: u64,
    /// The robot's clock when it measured the state, ns (echoed back).
    pub stamp_ns: u64,
    /// The robot's latest measured round trip (its state sent → the input
    /// answering it received, on its clock), ns; 0: none yet.
    pub rtt_ns: u64,
    /// The state.
    pub x: SVector<f64, NX>,
}

/// The daemon's input for the robot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InputDatagram<const NU: usize> {
    /// The daemon's sequence number, one per tick.
    pub seq: u64,
    /// The `seq` of the newest state the daemon had when it computed this.
    pub answers: u64,
    /// That state's `stamp_ns`, echoed.
    pub stamp_ns: u64,
    /// The robot must zero its actuators when no input has arrived for this long, ns.
    pub timeout_ns: u64,
    /// Zero the actuators now (the daemon is in its safe state).
    pub stop: bool,
    /// The input.
    pub u: SVector<f64, NU>,
}

/// Why a datagram was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum Refused {
    /// Its length is not the one of this kind and model.
    #[error("{got} bytes, expected {expected}")]
    Size {
        /// Bytes received.
        got: usize,
        /// Bytes of this kind of datagram for this model.
        expected: usize,
    },
    /// The first four bytes are not the kind's magic.
    #[error("bad magic")]
    Magic,
    /// Another protocol version.
    #[error("protocol version {0}, expected {VERSION}")]
    Version(u16),
    /// A flag this version does not define is set.
    #[error("undefined flags {0:#06x}")]
    Flags(u16),
    /// A number is NaN or infinite.
    #[error("a non-finite number")]
    NonFinite,
}

fn u16_at(b: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([b[at], b[at + 1]])
}

fn u64_at(b: &[u8], at: usize) -> u64 {
    u64::from_le_bytes(b[at..at + 8].try_into().expect("8 bytes"))
}

fn put(b: &mut [u8], at: usize, bytes: &[u8]) {
    b[at..at + bytes.len()].copy_from_slice(bytes);
}

/// Checks size, magic, version and flags; returns the flags.
fn header(b: &[u8], magic: [u8; 4], len: usize, defined: u16) -> Result<u16, Refused> {
    if b.len() != len {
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
    if flags & !defined != 0 {
        return Err(Refused::Flags(flags & !defined));
    }
    Ok(flags)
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

impl<const NX: usize> StateDatagram<NX> {
    /// The datagram's size.
    pub const LEN: usize = state_len(NX);

    /// Writes the datagram into `b[..LEN]` and returns that slice.
    pub fn encode<'a>(&self, b: &'a mut [u8]) -> &'a [u8] {
        put(b, 0, &STATE_MAGIC);
        put(b, 4, &VERSION.to_le_bytes());
        put(b, 6, &0u16.to_le_bytes());
        put(b, 8, &self.seq.to_le_bytes());
        put(b, 16, &self.stamp_ns.to_le_bytes());
        put(b, 24, &self.rtt_ns.to_le_bytes());
        put_numbers(b, STATE_HEADER, &self.x);
        &b[..Self::LEN]
    }

    /// Reads a datagram, refusing it whole if any check fails.
    pub fn decode(b: &[u8]) -> Result<Self, Refused> {
        header(b, STATE_MAGIC, Self::LEN, 0)?;
        Ok(Self {
            seq: u64_at(b, 8),
            stamp_ns: u64_at(b, 16),
            rtt_ns: u64_at(b, 24),
            x: numbers(b, STATE_HEADER)?,
        })
    }
}

impl<const NU: usize> InputDatagram<NU> {
    /// The datagram's size.
    pub const LEN: usize = input_len(NU);

    /// Writes the datagram into `b[..LEN]` and returns that slice.
    pub fn encode<'a>(&self, b: &'a mut [u8]) -> &'a [u8] {
        put(b, 0, &INPUT_MAGIC);
        put(b, 4, &VERSION.to_le_bytes());
        let flags = if self.stop { FLAG_STOP } else { 0 };
        put(b, 6, &flags.to_le_bytes());
        put(b, 8, &self.seq.to_le_bytes());
        put(b, 16, &self.answers.to_le_bytes());
        put(b, 24, &self.stamp_ns.to_le_bytes());
        put(b, 32, &self.timeout_ns.to_le_bytes());
        put_numbers(b, INPUT_HEADER, &self.u);
        &b[..Self::LEN]
    }

    /// Reads a datagram, refusing it whole if any check fails.
    pub fn decode(b: &[u8]) -> Result<Self, Refused> {
        let flags = header(b, INPUT_MAGIC, Self::LEN, FLAG_STOP)?;
        Ok(Self {
            seq: u64_at(b, 8),
            answers: u64_at(b, 16),
            stamp_ns: u64_at(b, 24),
            timeout_ns: u64_at(b, 32),
            stop: flags & FLAG_STOP != 0,
            u: numbers(b, INPUT_HEADER)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{SVector, Vector2};

    #[test]
    fn encode_then_decode_is_the_identity() {
        let s = StateDatagram {
            seq: 7,
            stamp_ns: 123_456_789,
            rtt_ns: 42,
            x: SVector::<f64, 5>::from([1.0, -2.0, 0.5, 3.0, -0.25]),
        };
        let mut b = [0u8; MAX_DATAGRAM];
        let bytes = s.encode(&mut b).to_vec();
        assert_eq!(bytes.len(), 72);
        assert_eq!(StateDatagram::<5>::decode(&bytes), Ok(s));
        let i = InputDatagram {
            seq: 9,
            answers: 7,
            stamp_ns: 123_456_789,
            timeout_ns: 20_000_000,
            stop: true,
            u: Vector2::new(4.0, -1.0),
        };
        let bytes = i.encode(&mut b).to_vec();
        assert_eq!(bytes.len(), 56);
        assert_eq!(InputDatagram::<2>::decode(&bytes), Ok(i));
    }

    #[test]
    fn every_check_refuses_the_whole_datagram() {
        let s = StateDatagram {
            seq: 1,
            stamp_ns: 2,
            rtt_ns: 0,
            x: SVector::<f64, 4>::from([1.0, 2.0, 3.0, 4.0]),
        };
        let mut b = [0u8; MAX_DATAGRAM];
        let good = s.encode(&mut b).to_vec();
        let edit = |f: &dyn Fn(&mut Vec<u8>)| {
            let mut v = good.clone();
            f(&mut v);
            StateDatagram::<4>::decode(&v)
        };
        assert_eq!(
            edit(&|v| v.push(0)),
            Err(Refused::Size {
                got: 65,
                expected: 64
            })
        );
        assert_eq!(edit(&|v| v[0] = b'X'), Err(Refused::Magic));
        assert_eq!(edit(&|v| v[4] = 2), Err(Refused::Version(2)));
        assert_eq!(edit(&|v| v[6] = 1), Err(Refused::Flags(1)));
        assert_eq!(
            edit(&|v| v[40..48].copy_from_slice(&f64::NAN.to_le_bytes())),
            Err(Refused::NonFinite)
        );
        assert_eq!(
            edit(&|v| v[56..64].copy_from_slice(&f64::NEG_INFINITY.to_le_bytes())),
            Err(Refused::NonFinite)
        );
        // A 5-state datagram is not a 4-state one.
        assert!(matches!(
            StateDatagram::<5>::decode(&good),
            Err(Refused::Size { .. })
        ));
        // An input is not a state.
        assert_eq!(
            edit(&|v| v[0..4].copy_from_slice(&INPUT_MAGIC)),
            Err(Refused::Magic)
        );
    }
}
