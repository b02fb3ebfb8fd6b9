//! A restarted edge core restored from a snapshot looks for the hazards its map remembers
//! at once, with the anxiety their cells carry, until the cloud's next report replaces them.

use lac_edge::core::{EdgeConfig, EdgeCore};
use lac_edge::map::{Anxiety, MapSnapshot};
use lac_edge::perceive::{HazardQuery, LabelImageSegmenter};
use lac_shared::{Hazard, HazardReport, InstanceLabel, RgbdFrame};
use node_support::labels_all;

mod node_support;

/// A wall 1.5 m ahead, every pixel of it the instance `label`.
fn frame(seq: u64, label: &str) -> RgbdFrame {
    let names = [InstanceLabel { id: 1, label: label.into() }];
    node_support::frame_with_labels("go1", seq, 0.1 * seq as f64, Some(labels_all(1, &names)))
}

fn report(seq: u64, label: &str, anxiety: u8) -> HazardReport {
    HazardReport {
        robot_id: "go1".into(),
        keyframe_seq: seq,
        hazards: vec![Hazard::new(label, anxiety, "")],
        source: "test".into(),
        ..Default::default()
    }
}

fn core() -> EdgeCore {
    let mut c = EdgeConfig::default();
    c.map.width = 80;
    c.map.height = 80;
    c.controller.samples = 64;
    c.controller.steps = 8;
    c.keyframe.enabled = false;
    EdgeCore::new(c, Box::new(LabelImageSegmenter::new())).unwrap()
}

/// A core that has mapped the door for a few frames after a report scored it.
fn snapshot_with_door(anxiety: u8) -> MapSnapshot {
    let mut core = core();
    core.on_frame(&frame(1, "closed door"), 0.1).unwrap();
    core.on_report(report(1, "closed door", anxiety), 0.15).unwrap();
    for seq in 2..7 {
        let out = core.on_frame(&frame(seq, "closed door"), 0.1 * seq as f64).unwrap();
        assert_eq!(out.masks.len(), 1, "the door is segmented while the report applies");
    }
    assert!(core.map().unwrap().hazard().count() > 0, "the door entered the map");
    let snapshot = core.snapshot().unwrap();
    // Through the file encoding, as a restarted edge reads it.
    MapSnapshot::from_bytes(&snapshot.to_bytes()).unwrap()
}

#[test]
fn a_restored_core_looks_for_the_remembered_hazards_before_any_report() {
    let snapshot = snapshot_with_door(2);
    let mut fresh = core();
    assert!(fresh.hazard_queries().is_empty());
    assert!(fresh.on_frame(&frame(1, "closed door"), 0.1).unwrap().masks.is_empty());

    let mut restored = core();
    restored.restore_snapshot(snapshot).unwrap();
    assert_eq!(
        restored.hazard_queries(),
        [HazardQuery { label: "closed door".into(), anxiety: Anxiety::Level(2) }]
    );
    let out = restored.on_frame(&frame(1, "closed door"), 0.1).unwrap();
    assert_eq!(out.masks.len(), 1);
    assert_eq!(out.masks[0].0, "closed door");
    assert!(out.masks[0].1 > 0);

    // The next report replaces the remembered labels.
    restored.on_report(report(1, "seated person", 3), 0.2).unwrap();
    assert_eq!(
        restored.hazard_queries(),
        [HazardQuery { label: "seated person".into(), anxiety: Anxiety::Level(3) }]
    );
    assert!(restored.on_frame(&frame(2, "closed door"), 0.3).unwrap().masks.is_empty());
}

#[test]
fn a_rescored_hazard_is_restored_with_its_latest_anxiety() {
    let mut core = core();
    core.on_frame(&frame(1, "closed door"), 0.1).unwrap();
    core.on_report(report(1, "closed door", 1), 0.15).unwrap();
    for seq in 2..7 {
        core.on_frame(&frame(seq, "closed door"), 0.1 * seq as f64).unwrap();
    }
    core.on_report(report(2, "closed door", 3), 0.8).unwrap();
    let mut restored = self::core();
    restored.restore_snapshot(core.snapshot().unwrap()).unwrap();
    assert_eq!(
        restored.hazard_queries(),
        [HazardQuery { label: "closed door".into(), anxiety: Anxiety::Level(3) }]
    );
}
