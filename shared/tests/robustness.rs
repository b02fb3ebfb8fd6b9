//! Hostile input: arbitrary bytes, truncated and corrupted envelopes, and envelopes whose
//! declared lengths are far larger than the payload. Every decoder must return an error
//! (or a valid message), never panic.

mod common;

use common::*;
use lac_shared::codec::{self, ENVELOPE_HEADER_LEN, MAGIC, MessageKind, envelope_header};
use lac_shared::jpeg::jpeg_dimensions;
use lac_shared::{
    ActiveHazards, CostMapMsg, EdgeStatus, Goal, HazardReport, KeySpace, KeyframeRequest, Limits,
    RgbdFrame, VelocityCommand, WireError,
};
use proptest::prelude::*;

/// Runs every decoder on `bytes`; each must return without panicking.
fn decode_everything(bytes: &[u8]) {
    let limits = Limits::default();
    let _ = RgbdFrame::decode(bytes, &limits);
    let _ = KeyframeRequest::decode(bytes, &limits);
    let _ = CostMapMsg::decode(bytes, &limits);
    let _ = VelocityCommand::decode(bytes, &limits);
    let _ = codec::decode_any(bytes, &limits);
    let _ = codec::peek_kind(bytes, &limits);
    let _ = HazardReport::from_json(bytes);
    let _ = codec::decode_json::<HazardReport>(bytes, &limits);
    let _ = EdgeStatus::from_json(bytes, &limits);
    let _ = ActiveHazards::from_json(bytes, &limits);
    let _ = Goal::from_json(bytes, &limits);
    let _ = jpeg_dimensions(bytes);
    if let Ok(text) = std::str::from_utf8(bytes) {
        let _ = KeySpace::default().parse(text);
    }
}

/// postcard's unsigned LEB128 varint.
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

/// Replaces the length prefix that differs between `short` and `full` (the same message
/// with one array empty and full, of `full_len` entries) by `declared`.
fn with_declared_length(short: &[u8], full: &[u8], full_len: u64, declared: u64) -> Vec<u8> {
    let offset = short.iter().zip(full).position(|(a, b)| a != b).expect("encodings differ");
    let old = varint(full_len);
    assert_eq!(&full[offset..offset + old.len()], &old[..], "length prefix located");
    let mut out = full[..offset].to_vec();
    out.extend(varint(declared));
    out.extend_from_slice(&full[offset + old.len()..]);
    out
}

fn valid_envelope() -> impl Strategy<Value = Vec<u8>> {
    prop_oneof![
        rgbd_frame().prop_map(|m| m.encode().unwrap()),
        keyframe().prop_map(|m| m.encode().unwrap()),
        costmap().prop_map(|m| m.encode().unwrap()),
        velocity().prop_map(|m| m.encode().unwrap()),
    ]
}

fn valid_json() -> impl Strategy<Value = Vec<u8>> {
    prop_oneof![
        hazard_report().prop_map(|m| m.to_json()),
        edge_status().prop_map(|m| m.to_json().unwrap()),
        active_hazards().prop_map(|m| m.to_json().unwrap()),
        goal().prop_map(|m| m.to_json().unwrap()),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1024))]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        decode_everything(&bytes);
    }

    #[test]
    fn arbitrary_bodies_behind_a_valid_header_never_panic(
        kind in proptest::sample::select(MessageKind::ALL.to_vec()),
        body in proptest::collection::vec(any::<u8>(), 0..512),
    ) {
        let mut bytes = envelope_header(kind).to_vec();
        bytes.extend(body);
        decode_everything(&bytes);
    }

    #[test]
    fn truncated_envelopes_are_errors(bytes in valid_envelope(), cut in any::<prop::sample::Index>()) {
        let cut = cut.index(bytes.len());
        let truncated = &bytes[..cut];
        prop_assert!(codec::decode_any(truncated, &Limits::default()).is_err());
        decode_everything(truncated);
    }

    #[test]
    fn corrupted_envelopes_never_panic(
        bytes in valid_envelope(),
        at in any::<prop::sample::Index>(),
        xor in 1u8..=255,
    ) {
        let mut corrupted = bytes.clone();
        let i = at.index(corrupted.len());
        corrupted[i] ^= xor;
        decode_everything(&corrupted);
        if i < 6 {
            // Damaged magic or version is always caught (a changed kind byte may name
            // another kind, whose decoder then judges the body).
            prop_assert!(codec::decode_any(&corrupted, &Limits::default()).is_err());
        }
    }

    #[test]
    fn huge_varints_spliced_anywhere_never_panic(
        bytes in valid_envelope(),
        at in any::<prop::sample::Index>(),
        declared in prop_oneof![Just(u64::MAX), Just(u32::MAX as u64), 1u64 << 20..1u64 << 40],
    ) {
        let i = ENVELOPE_HEADER_LEN + at.index(bytes.len() - ENVELOPE_HEADER_LEN + 1);
        let mut spliced = bytes[..i].to_vec();
        spliced.extend(varint(declared));
        spliced.extend_from_slice(&bytes[i..]);
        decode_everything(&spliced);
    }

    #[test]
    fn corrupted_json_never_panics(
        json in valid_json(),
        at in any::<prop::sample::Index>(),
        byte in any::<u8>(),
        cut in any::<prop::sample::Index>(),
    ) {
        let mut corrupted = json.clone();
        let i = at.index(corrupted.len());
        corrupted[i] = byte;
        decode_everything(&corrupted);
        decode_everything(&json[..cut.index(json.len())]);
    }
}

#[test]
fn oversized_declared_lengths_are_truncation_errors() {
    let limits = Limits::default();
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    use proptest::strategy::ValueTree;

    let map = costmap().new_tree(&mut runner).unwrap().current();
    let empty = CostMapMsg { data: vec![], ..map.clone() };
    let (short, full) = (empty.encode().unwrap(), map.encode().unwrap());
    for declared in [map.data.len() as u64 + 1, 1 << 40, u64::MAX >> 1] {
        let hostile = with_declared_length(&short, &full, map.data.len() as u64, declared);
        let err = CostMapMsg::decode(&hostile, &limits).unwrap_err();
        assert!(matches!(err, WireError::Truncated { what: "cost map", .. }), "{err}");
    }

    let frame = rgbd_frame().new_tree(&mut runner).unwrap().current();
    let mut empty = frame.clone();
    empty.color.data.clear();
    let (short, full) = (empty.encode().unwrap(), frame.encode().unwrap());
    let n = frame.color.data.len() as u64;
    let hostile = with_declared_length(&short, &full, n, 1 << 45);
    assert!(matches!(RgbdFrame::decode(&hostile, &limits), Err(WireError::Truncated { .. })));
    // A shorter declared length leaves bytes over: a shape or trailing-bytes error, never a panic.
    let hostile = with_declared_length(&short, &full, n, n.saturating_sub(1));
    assert!(RgbdFrame::decode(&hostile, &limits).is_err());
}

#[test]
fn oversized_payloads_are_rejected_before_parsing() {
    let limits = Limits { max_payload_bytes: 64, max_json_bytes: 16, ..Limits::default() };
    let mut bytes = MAGIC.to_vec();
    bytes.resize(65, 0);
    assert_eq!(
        codec::peek_kind(&bytes, &limits),
        Err(WireError::TooLarge { what: "payload", size: 65, limit: 64 })
    );
    let json = br#"{"x": 1.0, "y": 2.0}"#;
    assert!(matches!(Goal::from_json(json, &limits), Err(WireError::TooLarge { size: 20, .. })));
    assert!(Goal::from_json(json, &Limits::default()).is_ok());
}
