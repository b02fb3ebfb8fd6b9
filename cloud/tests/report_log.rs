//! The report log against brute-force expectations: queries by robot and time, restarts,
//! crashes at any byte, corrupt lines, rotation and retention.

use lac_cloud::metrics::Metrics;
use lac_cloud::store::{FsyncPolicy, LogRecord, ReportLog, StoreSettings};
use lac_shared::{Hazard, HazardReport};
use proptest::prelude::*;
use std::path::Path;
use std::sync::Arc;

fn settings(dir: &Path, segment_bytes: u64, max_segments: usize) -> StoreSettings {
    StoreSettings { dir: dir.to_path_buf(), segment_bytes, max_segments, fsync: FsyncPolicy::Batch }
}

fn record(robot: &str, seq: u64, time: u64) -> LogRecord {
    if seq % 5 == 4 {
        return LogRecord::failure(robot, seq, format!("VLM answered HTTP 500 at {seq}"), time);
    }
    let report = HazardReport {
        robot_id: robot.into(),
        keyframe_seq: seq,
        stamp: seq as f64 * 0.5,
        hazard_reasoning: format!("reasoning {seq}"),
        hazards: vec![Hazard {
            reach_m: seq.is_multiple_of(2).then_some(0.9),
            ..Hazard::new("closed door", (seq % 3 + 1) as u8, "may open")
        }],
        source: "test".into(),
        ..Default::default()
    };
    LogRecord::report(report, time)
}

fn open(s: StoreSettings) -> ReportLog {
    ReportLog::open(s, Arc::new(Metrics::new())).unwrap()
}

fn expected(all: &[LogRecord], robot: &str, since: u64, limit: usize) -> Vec<LogRecord> {
    let matching: Vec<_> =
        all.iter().filter(|r| r.robot_id == robot && r.time_unix_ms >= since).cloned().collect();
    matching[matching.len().saturating_sub(limit)..].to_vec()
}

fn segment_files(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut files: Vec<_> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    files
}

#[test]
fn queries_match_brute_force_and_survive_restart() {
    let dir = tempfile::tempdir().unwrap();
    let all: Vec<LogRecord> = (0..200)
        .map(|i| record(if i % 3 == 0 { "alpha" } else { "beta" }, i, 1_000 + i * 10))
        .collect();
    {
        let log = open(settings(dir.path(), 1 << 20, 8));
        for r in &all {
            log.append(r.clone()).unwrap();
        }
        log.flush().unwrap();
        for (robot, since, limit) in
            [("alpha", 0, 1000), ("beta", 1_500, 7), ("beta", 99_999, 5), ("gamma", 0, 5)]
        {
            assert_eq!(
                log.query(robot, since, limit).unwrap(),
                expected(&all, robot, since, limit)
            );
        }
        let robots = log.robots();
        assert_eq!(
            robots.iter().map(|r| r.robot_id.as_str()).collect::<Vec<_>>(),
            ["alpha", "beta"]
        );
        assert_eq!(robots[0].records, all.iter().filter(|r| r.robot_id == "alpha").count());
        assert_eq!(
            robots[0].failures,
            all.iter().filter(|r| r.robot_id == "alpha" && r.error.is_some()).count()
        );
        log.close().unwrap();
    }
    let log = open(settings(dir.path(), 1 << 20, 8));
    assert_eq!(log.recovery().records, all.len());
    assert_eq!(log.query("beta", 0, 1000).unwrap(), expected(&all, "beta", 0, 1000));
    let latest_ok = all.iter().rev().find(|r| r.robot_id == "alpha" && r.report.is_some()).unwrap();
    assert_eq!(log.latest_report("alpha").as_ref(), Some(latest_ok));
    assert_eq!(log.latest("beta").as_ref(), all.iter().rev().find(|r| r.robot_id == "beta"));
}

#[test]
fn corrupt_lines_are_skipped_and_appends_continue() {
    let dir = tempfile::tempdir().unwrap();
    let log = open(settings(dir.path(), 1 << 20, 8));
    log.append(record("a", 0, 1)).unwrap();
    log.close().unwrap();
    let file = segment_files(dir.path()).pop().unwrap();
    let mut bytes = std::fs::read(&file).unwrap();
    bytes.extend_from_slice(
        b"{\"robot_id\":\"a\",\"keyframe_seq\":1,\"time_unix_ms\":2}\nnot json\n",
    );
    std::fs::write(&file, bytes).unwrap();
    let log = open(settings(dir.path(), 1 << 20, 8));
    // A record with neither report nor error, and a non-JSON line.
    assert_eq!(log.recovery().corrupt_lines, 2);
    log.append(record("a", 2, 3)).unwrap();
    log.flush().unwrap();
    assert_eq!(log.query("a", 0, 10).unwrap(), vec![record("a", 0, 1), record("a", 2, 3)]);
}

#[test]
fn rotation_keeps_the_newest_segments() {
    let dir = tempfile::tempdir().unwrap();
    let all: Vec<LogRecord> = (0..300).map(|i| record("r", i, i)).collect();
    let log = open(settings(dir.path(), 4_096, 3));
    for r in &all {
        log.append(r.clone()).unwrap();
    }
    log.flush().unwrap();
    let files = segment_files(dir.path());
    assert_eq!(files.len(), 3);
    let lines: usize = files
        .iter()
        .map(|f| std::fs::read(f).unwrap().iter().filter(|&&b| b == b'\n').count())
        .sum();
    let kept = log.query("r", 0, usize::MAX).unwrap();
    assert_eq!(kept.len(), lines);
    // What survives is exactly the newest records, in order.
    assert_eq!(kept, all[all.len() - lines..].to_vec());
    assert!(files.iter().all(|f| std::fs::metadata(f).unwrap().len() <= 4_096));
    drop(log);
    assert_eq!(open(settings(dir.path(), 4_096, 3)).query("r", 0, usize::MAX).unwrap(), kept);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    /// A crash can cut the log at any byte: reopening keeps exactly the records whose
    /// line was complete, and the log accepts appends again.
    #[test]
    fn crash_at_any_byte_keeps_complete_records(count in 1usize..12, cut_fraction in 0.0f64..1.0) {
        let dir = tempfile::tempdir().unwrap();
        let all: Vec<LogRecord> = (0..count as u64).map(|i| record("r", i, i)).collect();
        {
            let log = open(settings(dir.path(), 1 << 20, 4));
            for r in &all { log.append(r.clone()).unwrap(); }
            log.close().unwrap();
        }
        let file = segment_files(dir.path()).pop().unwrap();
        let bytes = std::fs::read(&file).unwrap();
        let cut = (bytes.len() as f64 * cut_fraction) as usize;
        std::fs::write(&file, &bytes[..cut]).unwrap();
        let complete = bytes[..cut].iter().filter(|&&b| b == b'\n').count();
        let log = open(settings(dir.path(), 1 << 20, 4));
        prop_assert_eq!(log.query("r", 0, usize::MAX).unwrap(), all[..complete].to_vec());
        let last_newline = bytes[..cut].iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        prop_assert_eq!(log.recovery().truncated_bytes, (cut - last_newline) as u64);
        log.append(record("r", 99, 99)).unwrap();
        log.flush().unwrap();
        prop_assert_eq!(log.query("r", 0, usize::MAX).unwrap().len(), complete + 1);
    }
}
