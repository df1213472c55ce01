//! `tf2_msgs/TFMessage` as it arrives (CDR from another DDS), and the
//! transform buffer: chains, inverses, hostile frames and floods.

use super::msg::{Quaternion, TFMessage, TransformStamped, Vector3};
use super::tf::{MAX_FRAME_BYTES, MAX_TRANSFORMS, Pose2, TfBuffer, TfRefused};
use rustdds::RepresentationIdentifier;
use rustdds::no_key::DeserializerAdapter;
use rustdds::serialization::CDRDeserializerAdapter;

/// A TFMessage as Cyclone DDS serialises it (XCDR1, little-endian), made
/// with the cyclonedds 11.0.1 Python package and scripts/ros2/msgs.py's
/// types (written from the .msg files, not from rhcd's):
///
/// ```text
/// t = msgs.TransformStamped()
/// t.header.stamp = msgs.Time(sec=7, nanosec=250)
/// t.header.frame_id = 'map'; t.child_frame_id = 'odom'
/// t.transform.translation = msgs.Vector3(x=1.0, y=0.5, z=0.0)
/// t.transform.rotation = msgs.yaw_to_quaternion(0.3)
/// u = msgs.TransformStamped()
/// u.header.frame_id = 'odom'; u.child_frame_id = 'base_link'
/// u.transform.translation = msgs.Vector3(x=-2.0, y=0.25, z=0.125)
/// msgs.TFMessage(transforms=[t, u]).serialize(use_version_2=False).hex()
/// ```
///
/// The first 4 bytes are the encapsulation header (CDR_LE), which RustDDS
/// reads before the message; the doubles are aligned to 8 from the byte
/// after it (3 bytes of padding after "odom\0").
const CYCLONE_TF: &str = "000100000200000007000000fa000000040000006d617000050000006f646f6d00000000000000000000f03f000000000000e03f00000000000000000000000000000000000000000000000022eddfe9c920c33f37e95e3e03a4ef3f0000000000000000050000006f646f6d000000000a000000626173655f6c696e6b0000000000000000000000000000c0000000000000d03f000000000000c03f000000000000000000000000000000000000000000000000000000000000f03f";

fn bytes(hex: &str) -> Vec<u8> {
    (0..hex.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&hex[i..i + 2], 16).unwrap())
        .collect()
}

/// What a subscription does with a sample's payload.
fn decode(payload: &[u8]) -> Result<TFMessage, rustdds::serialization::Error> {
    CDRDeserializerAdapter::<TFMessage>::from_bytes(payload, RepresentationIdentifier::CDR_LE)
}

#[test]
fn a_tf_message_from_cyclone_dds_decodes_field_by_field() {
    let b = bytes(CYCLONE_TF);
    assert_eq!(&b[..4], &[0, 1, 0, 0], "CDR_LE");
    let m = decode(&b[4..]).unwrap();
    assert_eq!(m.transforms.len(), 2);
    let (t, u) = (&m.transforms[0], &m.transforms[1]);
    assert_eq!((t.header.stamp.sec, t.header.stamp.nanosec), (7, 250));
    assert_eq!(
        (t.header.frame_id.as_str(), t.child_frame_id.as_str()),
        ("map", "odom")
    );
    let tr = t.transform.translation;
    assert_eq!((tr.x, tr.y, tr.z), (1.0, 0.5, 0.0));
    let q = t.transform.rotation;
    // sin 0.15 and cos 0.15, as Python's math computed them.
    assert_eq!((q.x, q.y), (0.0, 0.0));
    assert_eq!(
        (q.z, q.w),
        (0.149_438_132_473_599_22, 0.988_771_077_936_042_2)
    );
    assert_eq!(
        (u.header.frame_id.as_str(), u.child_frame_id.as_str()),
        ("odom", "base_link")
    );
    let tr = u.transform.translation;
    assert_eq!((tr.x, tr.y, tr.z), (-2.0, 0.25, 0.125));
    assert_eq!(u.transform.rotation, Quaternion::default());
    assert_eq!(u.transform.rotation.w, 1.0, "the .msg's default");
}

#[test]
fn hostile_tf_bytes_are_refused_without_a_panic() {
    let b = bytes(CYCLONE_TF);
    // Cut anywhere: an error, never a panic or a partial message.
    for n in 0..b.len() - 4 {
        assert!(decode(&b[4..4 + n]).is_err(), "{n} bytes decoded");
    }
    // A sequence of 4 294 967 295 transforms, or one of 2³¹ − 1, in a
    // message of 184 bytes: refused without reserving room for them.
    for len in [u32::MAX, i32::MAX as u32, 1_000_000] {
        let mut h = b[4..].to_vec();
        h[..4].copy_from_slice(&len.to_le_bytes());
        assert!(decode(&h).is_err(), "a sequence of {len}");
    }
    // A frame name that claims 4 GB, and one with no NUL where it ends.
    let mut h = b[4..].to_vec();
    h[12..16].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(decode(&h).is_err());
    let mut h = b[4..].to_vec();
    h[15] = b'!';
    let _ = decode(&h); // either way, no panic
    // Not UTF-8.
    let mut h = b[4..].to_vec();
    h[12] = 0xff;
    assert!(decode(&h).is_err());
}

fn tf(parent: &str, child: &str, x: f64, y: f64, yaw: f64) -> TransformStamped {
    let mut t = TransformStamped::default();
    t.header.frame_id = parent.into();
    t.child_frame_id = child.into();
    t.transform.translation = Vector3 { x, y, z: 0.3 };
    t.transform.rotation = Quaternion {
        x: 0.0,
        y: 0.0,
        z: (yaw / 2.0).sin(),
        w: (yaw / 2.0).cos(),
    };
    t
}

fn near(a: Pose2, b: (f64, f64, f64)) -> bool {
    (a.x - b.0).abs() < 1e-12 && (a.y - b.1).abs() < 1e-12 && (a.yaw - b.2).abs() < 1e-12
}

#[test]
fn a_point_in_map_is_taken_into_odom_through_map_to_odom() {
    let mut b = TfBuffer::new();
    b.insert(&tf("map", "odom", 1.0, 0.5, 0.3)).unwrap();
    // The goal (1.5, 0.2) in map, heading 0: in odom it is
    // R(−0.3)·((1.5, 0.2) − (1, 0.5)), heading −0.3 (by hand, with
    // cos 0.3 = 0.955336489125606, sin 0.3 = 0.29552020666134).
    let odom_in_map = b.lookup("odom", "map").unwrap();
    let g = odom_in_map.then(&Pose2 {
        x: 1.5,
        y: 0.2,
        yaw: 0.0,
    });
    assert!(
        near(g, (0.389_012_182_564_401_1, -0.434_361_050_068_351_6, -0.3)),
        "{g:?}"
    );
    // The other way is the transform itself, and the two undo each other.
    let back = b.lookup("map", "odom").unwrap();
    assert!(near(back, (1.0, 0.5, 0.3)), "{back:?}");
    assert!(near(back.then(&odom_in_map), (0.0, 0.0, 0.0)));
    assert_eq!(b.lookup("odom", "odom"), Some(Pose2::IDENTITY));
    assert_eq!(b.lookup("odom", "earth"), None);
    assert_eq!(b.lookup("earth", "map"), None);
}

#[test]
fn a_chain_links_frames_through_parents_and_children_either_way() {
    let mut b = TfBuffer::new();
    // earth → map → odom, and odom → base_link → laser: laser in earth.
    b.insert(&tf("earth", "map", 10.0, 0.0, std::f64::consts::FRAC_PI_2))
        .unwrap();
    b.insert(&tf("map", "odom", 1.0, 0.5, 0.0)).unwrap();
    b.insert(&tf("odom", "base_link", 2.0, 0.0, 0.0)).unwrap();
    b.insert(&tf("base_link", "laser", 0.1, 0.0, 0.0)).unwrap();
    // laser in map: (1 + 2 + 0.1, 0.5); in earth rotated by π/2 and moved
    // by (10, 0): (10 − 0.5, 3.1).
    let p = b.lookup("earth", "laser").unwrap();
    assert!(near(p, (9.5, 3.1, std::f64::consts::FRAC_PI_2)), "{p:?}");
    // A newer transform of a pair replaces the one before.
    b.insert(&tf("map", "odom", -1.0, 0.0, 0.0)).unwrap();
    let p = b.lookup("map", "laser").unwrap();
    assert!(near(p, (1.1, 0.0, 0.0)), "{p:?}");
    assert_eq!(b.len(), 4);
    // A cycle ends the search.
    b.insert(&tf("laser", "earth", 0.0, 0.0, 0.0)).unwrap();
    b.insert(&tf("x", "y", 0.0, 0.0, 0.0)).unwrap();
    assert_eq!(b.lookup("earth", "nowhere"), None);
    assert_eq!(b.lookup("y", "odom"), None);
}

#[test]
fn a_transform_with_a_bad_name_or_number_is_not_kept() {
    let mut b = TfBuffer::new();
    let long = "f".repeat(MAX_FRAME_BYTES + 1);
    for (p, c) in [("", "odom"), ("map", ""), ("map", "map"), (&long, "odom")] {
        assert_eq!(b.insert(&tf(p, c, 0.0, 0.0, 0.0)), Err(TfRefused::Name));
    }
    let mut t = tf("map", "odom", f64::NAN, 0.0, 0.0);
    assert!(matches!(b.insert(&t), Err(TfRefused::Numbers(_))));
    t.transform.translation.x = 1e7;
    assert!(matches!(b.insert(&t), Err(TfRefused::Numbers(_))));
    t.transform.translation.x = 0.0;
    t.transform.rotation = Quaternion {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 0.0,
    };
    assert!(matches!(b.insert(&t), Err(TfRefused::Numbers(_))));
    assert!(b.is_empty());
    let name = "f".repeat(MAX_FRAME_BYTES);
    b.insert(&tf(&name, "odom", 0.0, 0.0, 0.0)).unwrap();
    assert!(b.lookup("odom", &name).is_some());
}

#[test]
fn a_flood_of_new_frames_fills_the_buffer_and_no_more_and_the_kept_stay() {
    let mut b = TfBuffer::new();
    b.insert(&tf("map", "odom", 1.0, 0.5, 0.3)).unwrap();
    let mut full = 0;
    for i in 0..100_000 {
        let name = format!("flood_{i}_{}", "x".repeat(200));
        if b.insert(&tf("map", &name, 0.0, 0.0, 0.0)) == Err(TfRefused::Full) {
            full += 1;
        }
    }
    assert_eq!(b.len(), MAX_TRANSFORMS);
    assert_eq!(full, 100_000 - (MAX_TRANSFORMS - 1));
    assert_eq!(
        TfRefused::Full.to_string(),
        "256 pairs of frames are kept already: a new pair is refused, the kept ones stay"
    );
    // The pair kept before is still there, and is still updated.
    b.insert(&tf("map", "odom", 2.0, 0.0, 0.0)).unwrap();
    assert!(near(b.lookup("map", "odom").unwrap(), (2.0, 0.0, 0.0)));
    // A search through the full buffer still answers.
    assert_eq!(b.lookup("odom", "nowhere"), None);
}
