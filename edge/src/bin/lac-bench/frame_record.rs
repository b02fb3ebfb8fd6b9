//! `lac-bench frame --record FILE`: the recorder's cost to the frame loop. The same
//! frames run twice at the camera rate (10 Hz by default, as a robot sees them), first
//! without and then with an MCAP recording; prints median and p99 of each and the extra.

use std::path::Path;

use serde_json::json;

use crate::frame::{Pass, percentile, timed_pass};

pub fn run(json_out: bool, frames: usize, record: &Path, rate_hz: f64) -> anyhow::Result<()> {
    anyhow::ensure!(frames > 0, "--frames must be at least 1");
    anyhow::ensure!(rate_hz > 0.0 && rate_hz.is_finite(), "--rate-hz must be positive");
    let Pass { times: mut plain, .. } = timed_pass(frames, Some(rate_hz), None)?;
    let Pass { times: mut recorded, record: summary, mut handoff, .. } =
        timed_pass(frames, Some(rate_hz), Some(record))?;
    let (p50_off, p99_off) = (percentile(&mut plain, 50), percentile(&mut plain, 99));
    let (p50_on, p99_on) = (percentile(&mut recorded, 50), percentile(&mut recorded, 99));
    let (handoff_p50, handoff_p99) = (percentile(&mut handoff, 50), percentile(&mut handoff, 99));
    let extra = |on: f64, off: f64| 100.0 * (on - off) / off;
    let summary = summary.unwrap_or_default();
    let bytes = std::fs::metadata(record).map(|m| m.len()).unwrap_or(0);
    let row = json!({
        "case": "edge-core-frame-record",
        "rate_hz": rate_hz,
        "frames": frames,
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
        println!("edge core per 640x480 frame at {rate_hz} Hz, {frames} frames each way:");
        println!("  without recording: median {p50_off:.2} ms, p99 {p99_off:.2} ms");
        println!("  with recording:    median {p50_on:.2} ms, p99 {p99_on:.2} ms");
        println!(
            "  of which handing data to the recorder: median {handoff_p50:.2} ms, p99 {handoff_p99:.2} ms"
        );
        println!(
            "  extra: median {:+.1} %, p99 {:+.1} %; dropped {:?}; {} written ({:.1} MB)",
            extra(p50_on, p50_off),
            extra(p99_on, p99_off),
            summary.dropped,
            record.display(),
            bytes as f64 / 1e6
        );
    }
    Ok(())
}
