//! The codec's own checks: encoding then decoding is the identity, and each
//! check refuses the whole datagram with its own reason.

use super::*;
use nalgebra::{SVector, Vector2};

fn state() -> StateDatagram<5> {
    StateDatagram {
        session: 0xabc,
        daemon_session: 0xd,
        seq: 7,
        stamp_ns: 123_456_789,
        rtt_ns: 42,
        x: SVector::<f64, 5>::from([1.0, -2.0, 0.5, 3.0, -0.25]),
    }
}

#[test]
fn encode_then_decode_is_the_identity_signed_or_not() {
    for mac in [None, Some(Mac::from_key(b"sixteen byte key"))] {
        let wire = Wire::new("unicycle", 5, 2, mac.clone());
        let extra = if mac.is_some() { MAC_LEN } else { 0 };
        let s = state();
        let mut b = [0u8; MAX_DATAGRAM];
        let bytes = wire.encode_state(&s, &mut b).to_vec();
        assert_eq!(bytes.len(), 104 + extra);
        assert_eq!(wire.decode_state::<5>(&bytes), Ok(s));
        let i = InputDatagram {
            daemon_session: 0xd,
            robot_session: 0xabc,
            seq: 9,
            answers: 7,
            stamp_ns: 123_456_789,
            timeout_ns: 20_000_000,
            stop: false,
            u: Vector2::new(4.0, -1.0),
        };
        let bytes = wire.encode_input(&i, &mut b).to_vec();
        assert_eq!(bytes.len(), 88 + extra);
        assert_eq!(wire.decode_input::<2>(&bytes), Ok(i));
        // A STOP carries zeros.
        let stop = InputDatagram { stop: true, ..i };
        let bytes = wire.encode_input(&stop, &mut b).to_vec();
        let got = wire.decode_input::<2>(&bytes).unwrap();
        assert!(got.stop && got.u == Vector2::zeros());
    }
}

#[test]
fn every_check_refuses_the_whole_datagram() {
    let wire = Wire::new("unicycle", 5, 2, None);
    let mut b = [0u8; MAX_DATAGRAM];
    let good = wire.encode_state(&state(), &mut b).to_vec();
    let edit = |f: &dyn Fn(&mut Vec<u8>)| {
        let mut v = good.clone();
        f(&mut v);
        wire.decode_state::<5>(&v)
    };
    assert_eq!(
        edit(&|v| v.push(0)),
        Err(Refused::Size {
            got: 105,
            expected: 104
        })
    );
    assert_eq!(edit(&|v| v[0] = b'X'), Err(Refused::Magic));
    assert_eq!(edit(&|v| v[4] = 1), Err(Refused::Version(1)));
    assert_eq!(edit(&|v| v[6] = 1), Err(Refused::Flags(1)));
    assert_eq!(edit(&|v| v[6] = 2), Err(Refused::Signed));
    assert_eq!(
        edit(&|v| v[10] = 1),
        Err(Refused::Dimensions {
            n: 5,
            m: 1,
            en: 5,
            em: 2
        })
    );
    assert_eq!(
        edit(&|v| v[16..24].copy_from_slice(&model_id("cartpole").to_le_bytes())),
        Err(Refused::Model {
            got: model_id("cartpole"),
            expected: model_id("unicycle")
        })
    );
    assert_eq!(edit(&|v| v[24..32].fill(0)), Err(Refused::Session));
    // Reserved bytes set: said so, not "104 bytes, expected 104".
    let reserved = edit(&|v| v[13] = 1);
    assert_eq!(reserved, Err(Refused::Reserved(0x100)));
    assert_eq!(
        reserved.unwrap_err().to_string(),
        "reserved bytes 12..16 are 0x00000100, must be 0"
    );
    assert_eq!(
        edit(&|v| v[64..72].copy_from_slice(&f64::NAN.to_le_bytes())),
        Err(Refused::NonFinite)
    );
    assert_eq!(
        edit(&|v| v[96..104].copy_from_slice(&f64::NEG_INFINITY.to_le_bytes())),
        Err(Refused::NonFinite)
    );
    // A version-1 datagram (72 bytes) is told its version, not its size.
    let v1 = |v: &mut Vec<u8>| {
        v[4] = 1;
        v.truncate(72);
    };
    assert_eq!(edit(&v1), Err(Refused::Version(1)));
    // A version-2 state (56 bytes before its numbers, no daemon run named)
    // is told its version and that this end speaks version 3 only.
    let v2 = |v: &mut Vec<u8>| {
        v[4] = 2;
        v.truncate(96);
    };
    let v2 = edit(&v2);
    assert_eq!(v2, Err(Refused::Version(2)));
    assert_eq!(
        v2.unwrap_err().to_string(),
        "protocol version 2; this end speaks version 3 only (docs/protocol.md)"
    );
    // An input is not a state.
    assert_eq!(
        edit(&|v| v[0..4].copy_from_slice(&INPUT_MAGIC)),
        Err(Refused::Magic)
    );
    // Signed: a wrong key, an altered byte (the daemon run it names
    // among them), no MAC at all.
    let keyed = Wire::new("unicycle", 5, 2, Some(Mac::from_key(b"sixteen byte key")));
    let other = Wire::new("unicycle", 5, 2, Some(Mac::from_key(b"another long key")));
    let signed = keyed.encode_state(&state(), &mut b).to_vec();
    assert_eq!(other.decode_state::<5>(&signed), Err(Refused::Mac));
    let mut altered = signed.clone();
    altered[40] ^= 1;
    assert_eq!(keyed.decode_state::<5>(&altered), Err(Refused::Mac));
    let mut rebound = signed.clone();
    rebound[32] ^= 1;
    assert_eq!(keyed.decode_state::<5>(&rebound), Err(Refused::Mac));
    assert_eq!(keyed.decode_state::<5>(&good), Err(Refused::Unsigned));
}
