//! `lac-bench frame --record FILE`: the recorder's cost to the frame loop. The same
//! frames run at the camera rate (10 Hz by default, as a robot sees them) without and
//! with an MCAP recording, in alternating rounds (off, on, on, off, ...) so that a change
//! in the machine's load during the run falls on both alike; prints median and p99 of
//! each and the extra.

use std::path::Path;

use serde_json::json;

use crate::frame::{percentile, timed_pass};

/// Rounds of (without, with) passes; the frames are split between them.
const ROUNDS: usize = 4;

pub fn run(json_out: bool, frames: usize, record: &Path, rate_hz: f64) -> anyhow::Result<()> {
    anyhow::ensure!(frames > 0, "--frames must be at least 1");
    anyhow::ensure!(rate_hz > 0.0 && rate_hz.is_finite(), "--rate-hz must be positive");
    let rounds = ROUNDS.min(frames);
    let per_round = frames.div_ceil(rounds);
    let (mut plain, mut recorded, mut handoff) = (Vec::new(), Vec::new(), Vec::new());
    let mut summary = None;
    for round in 0..rounds {
        // ABBA order: off-on, on-off, off-on, ...
        for recording in if round % 2 == 0 { [false, true] } else { [true, false] } {
            let pass = timed_pass(per_round, Some(rate_hz), recording.then_some(record))?;
            if recording {
                recorded.extend(pass.times);
                handoff.extend(pass.handoff);
                summary = pass.record;
            } else {
                plain.extend(pass.times);
            }
        }
    }
    let (p50_off, p99_off) = (percentile(&mut plain, 50), percentile(&mut plain, 99));
    let (p50_on, p99_on) = (percentile(&mut recorded, 50), percentile(&mut recorded, 99));
    let (handoff_p50, handoff_p99) = (percentile(&mut handoff, 50), percentile(&mut handoff, 99));
    let extra = |on: f64, off: f64| 100.0 * (on - off) / off;
    let summary = summary.unwrap_or_default();
    let bytes = std::fs::metadata(record).map(|m| m.len()).unwrap_or(0);
    let row = json!({
        "case": "edge-core-frame-record",
        "rate_hz": rate_hz,
        "frames": per_round * rounds,
        "rounds": rounds,
        "without": { "median_ms": p50_off, "p99_ms": p99_off },
        "with": { "median_ms": p50_on, "p99_ms": p99_on },
        "median_extra_pct": extra(p50_on, p50_off),
        "p99_extra_pct": extra(p99_on, p99_off),
        "handoff": { "median_ms": handoff_p50, "p99_ms": handoff_p99 },
        "dropped": summary.dropped,
        "messages": summary.messages,
        "file_bytes": bytes,
    });
    if json_out {
        println!("{row}");
    } else {
        println!(
            "edge core per 640x480 frame at {rate_hz} Hz, {} frames each way in {rounds} alternating rounds:",
            per_round * rounds
        );
        println!("  without recording: median {p50_off:.2} ms, p99 {p99_off:.2} ms");
        println!("  with recording:    median {p50_on:.2} ms, p99 {p99_on:.2} ms");
        println!(
            "  of which handing data to the recorder: median {handoff_p50:.2} ms, p99 {handoff_p99:.2} ms"
        );
        println!(
            "  extra: median {:+.1} %, p99 {:+.1} %; dropped {:?}; {} (last round) written ({:.1} MB)",
            extra(p50_on, p50_off),
            extra(p99_on, p99_off),
            summary.dropped,
            record.display(),
            bytes as f64 / 1e6
        );
    }
    Ok(())
}
