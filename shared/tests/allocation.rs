//! Decoding hostile envelopes allocates memory bounded by the payload, not by the lengths
//! the payload declares. A counting global allocator measures the peak during each decode.

use lac_shared::{Annotation, CostMapMsg, KeyframeRequest, Limits, Pose2, RgbdFrame};

mod counting_alloc;
use counting_alloc::peak_during;

fn varint(mut n: u64) -> Vec<u8> {
    let mut out = Vec::new();
    loop {
        let byte = (n & 0x7f) as u8;
        n >>= 7;
        if n == 0 {
            out.push(byte);
            return out;
        }
        out.push(byte | 0x80);
    }
}

/// `full` with the length prefix where it first differs from `short` set to `declared`.
fn splice(short: &[u8], full: &[u8], old_len: u64, declared: u64) -> Vec<u8> {
    let offset = short.iter().zip(full).position(|(a, b)| a != b).unwrap();
    let old = varint(old_len);
    let mut out = full[..offset].to_vec();
    out.extend(varint(declared));
    out.extend_from_slice(&full[offset + old.len()..]);
    out
}

fn keyframe(annotations: usize) -> KeyframeRequest {
    KeyframeRequest {
        robot_id: "go1".into(),
        seq: 1,
        stamp: 0.0,
        jpeg: vec![0xFF, 0xD8, 0xFF, 0xC0, 0, 8, 8, 0, 2, 0, 2, 3],
        previous_labels: vec![],
        annotations: vec![Annotation::default(); annotations],
        sign_texts: vec![],
    }
}

// One test function: the allocator counters are process-wide.
#[test]
fn hostile_lengths_do_not_drive_allocation() {
    let limits = Limits::default();
    const BOUND: usize = 2 << 20;

    // A cost map declaring 2^40 cells in a 100-byte payload.
    let map = CostMapMsg {
        robot_id: "go1".into(),
        stamp: 0.0,
        width: 2,
        height: 2,
        resolution: 0.05,
        origin_x: 0.0,
        origin_y: 0.0,
        robot_pose: Pose2::default(),
        data: vec![0; 4],
    };
    let empty = CostMapMsg { data: vec![], ..map.clone() };
    let hostile = splice(&empty.encode().unwrap(), &map.encode().unwrap(), 4, 1 << 40);
    let peak = peak_during(|| assert!(CostMapMsg::decode(&hostile, &limits).is_err()));
    eprintln!("cost map: peak {peak} bytes");
    assert!(peak < BOUND, "cost map: {peak} bytes");

    // A keyframe declaring 2^40 annotations: serde preallocates at most about 1 MiB.
    let hostile =
        splice(&keyframe(0).encode().unwrap(), &keyframe(1).encode().unwrap(), 1, 1 << 40);
    let peak = peak_during(|| assert!(KeyframeRequest::decode(&hostile, &limits).is_err()));
    eprintln!("keyframe: peak {peak} bytes");
    assert!(peak < BOUND, "keyframe: {peak} bytes");

    // Garbage behind a frame header: nothing large may be allocated either.
    let mut hostile =
        lac_shared::codec::envelope_header(lac_shared::MessageKind::RgbdFrame).to_vec();
    hostile.extend([3, b'g', b'o', b'1']);
    hostile.extend([0xff; 64]);
    let peak = peak_during(|| assert!(RgbdFrame::decode(&hostile, &limits).is_err()));
    eprintln!("frame: peak {peak} bytes");
    assert!(peak < BOUND, "frame: {peak} bytes");

    // Control: a legitimate 4 MiB cost map needs (and gets) its memory.
    let big = CostMapMsg { width: 2048, height: 2048, data: vec![50; 2048 * 2048], ..map };
    let bytes = big.encode().unwrap();
    let peak = peak_during(|| assert_eq!(CostMapMsg::decode(&bytes, &limits).as_ref(), Ok(&big)));
    assert!(peak >= 2048 * 2048, "the counter sees real allocations ({peak})");
}
