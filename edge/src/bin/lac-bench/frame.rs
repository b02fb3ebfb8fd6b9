//! `lac-bench frame`: the whole edge core per 640x480 frame (label-image segmentation,
//! map update, plan step, control step) on an 800x800 map while the robot walks towards
//! three hazards; prints median, p99 and max milliseconds of the whole call and p50, p90, p99
//! and max of each stage the core records (`segment`, `map`, `recentre`, `plan`,
//! `control`, `total`), and how many plan steps drove on the last path (deferred around a
//! window recentre, or out of the search's expansion budget). With `--record FILE` it runs
//! the same frames twice at 10 Hz, without and with an MCAP recording, and prints both
//! (see `frame_record`).

use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use lac_edge::core::{Counter, EdgeConfig, EdgeCore};
use lac_edge::monotonic::MonotonicClock;
use lac_edge::perceive::LabelImageSegmenter;
use lac_edge::record::{RecordHook, RecorderConfig};
use lac_shared::{
    CameraIntrinsics, ColorImage, DepthImage, FrameHeader, Goal, Hazard, HazardReport,
    InstanceLabel, LabelImage, Pose3, RgbdFrame,
};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use serde_json::json;

use crate::map::{camera_pose, render_room};

fn pose3(iso: &Isometry3<f64>) -> Pose3 {
    let t = iso.translation.vector;
    let q = iso.rotation;
    Pose3 { translation: [t.x, t.y, t.z], rotation: [q.w, q.i, q.j, q.k] }
}

/// What one timed pass measured.
pub struct Pass {
    /// Milliseconds of each timed frame (with the recorder's hand-off when recording).
    pub times: Vec<f64>,
    pub stages: std::collections::BTreeMap<String, Vec<f64>>,
    pub spikes: usize,
    pub hazard_cells: usize,
    pub record: Option<lac_edge::record::RecordSummary>,
    /// Milliseconds of each timed frame spent handing data to the recorder.
    pub handoff: Vec<f64>,
    /// Timed frames whose plan step drove on the last path: deferred around a window
    /// recentre, and out of the search's expansion budget.
    pub plan_deferred: u64,
    pub plan_incomplete: u64,
}

/// Runs `frames` timed frames after a warm-up, one every `1 / pace_hz` seconds when
/// paced, recording to `record` when given (the recorder's hand-off is inside the timed
/// call; encoding and writing happen on its thread).
pub fn timed_pass(
    frames: usize,
    pace_hz: Option<f64>,
    record: Option<&Path>,
) -> anyhow::Result<Pass> {
    let (w, h) = (640u32, 480u32);
    let k = (525.0, 525.0, 319.5, 239.5);
    let mut config = EdgeConfig::default();
    config.map.width = 800;
    config.map.height = 800;
    config.keyframe.enabled = false;
    let clock = Arc::new(MonotonicClock::new());
    let mut core = EdgeCore::with_clock(config, Box::new(LabelImageSegmenter::new()), clock)?;
    core.set_goal(Goal { x: 6.0, y: 0.0, yaw: None });
    let hazard = |label: &str, anxiety: u8| Hazard::new(label, anxiety, "");
    core.on_report(
        HazardReport {
            robot_id: "go1".into(),
            keyframe_seq: 0,
            hazards: vec![hazard("low box", 1), hazard("mid box", 2), hazard("tall box", 3)],
            source: "bench".into(),
            ..Default::default()
        },
        0.0,
    )?;
    let recorder = RecorderConfig { map_period_s: 1.0, ..RecorderConfig::default() };
    let mut rec = RecordHook::start(record, &core, recorder)?;
    let camera = camera_pose(0.2, 0.0, 0.45, 0.0, 0.25);
    let names = ["low box", "mid box", "tall box"];
    let mut times = Vec::with_capacity(frames);
    let mut handoff = Vec::with_capacity(frames);
    let mut recenters_or_spikes = 0usize;
    let mut stages: std::collections::BTreeMap<String, Vec<f64>> = Default::default();
    let waits = |core: &EdgeCore| {
        (core.counter(Counter::PlanDeferred), core.counter(Counter::PlanIncomplete))
    };
    let mut waits_at_start = (0, 0);
    // The first frames place the map and make the initial D* Lite plan: warm-up, not timed.
    let warmup = 5;
    let started = Instant::now();
    for f in 0..frames + warmup {
        if let Some(hz) = pace_hz {
            let due = started + std::time::Duration::from_secs_f64(f as f64 / hz);
            std::thread::sleep(due.saturating_duration_since(Instant::now()));
        }
        let (x, y, yaw) = (-0.5 + 0.03 * f as f64, 0.01 * f as f64, 0.1 * (f as f64 * 0.3).sin());
        let base = Isometry3::from_parts(
            Translation3::new(x, y, 0.0),
            UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
        );
        let (depth, hazard_index) = render_room(&(base * camera), w as usize, h as usize, k);
        let frame = RgbdFrame {
            header: FrameHeader {
                robot_id: "go1".into(),
                seq: f as u64 + 1,
                stamp: 0.1 * f as f64,
                intrinsics: CameraIntrinsics {
                    width: w,
                    height: h,
                    fx: k.0,
                    fy: k.1,
                    cx: k.2,
                    cy: k.3,
                },
                camera_to_base: pose3(&camera),
                base_in_world: pose3(&base),
            },
            color: ColorImage::rgb8(w, h, vec![128; (w * h * 3) as usize]),
            depth: DepthImage::millimetres(w, h, depth),
            labels: Some(LabelImage {
                width: w,
                height: h,
                ids: hazard_index.iter().map(|&i| u16::from(i)).collect(),
                names: names
                    .iter()
                    .enumerate()
                    .map(|(i, n)| InstanceLabel { id: i as u16 + 1, label: (*n).into() })
                    .collect(),
            }),
            annotations: vec![],
        };
        let t = Instant::now();
        let out = core.on_frame(&frame, 0.1 * f as f64)?;
        let after = Instant::now();
        rec.frame(&frame, 0.1 * f as f64);
        rec.after_frame(&core, 0.1 * f as f64, &out);
        let handoff_ms = after.elapsed().as_secs_f64() * 1e3;
        let ms = t.elapsed().as_secs_f64() * 1e3;
        if f < warmup {
            waits_at_start = waits(&core);
            continue;
        }
        times.push(ms);
        handoff.push(handoff_ms);
        if ms > 33.0 {
            recenters_or_spikes += 1;
        }
        // Frames over the 10 ms target, with their stages.
        if ms > 10.0 {
            tracing::debug!(frame = f, ms, stages = ?core.status(0.1 * f as f64).stage_ms, "slow frame");
            if std::env::var_os("LAC_BENCH_VERBOSE").is_some() {
                eprintln!("slow frame {f}: {ms:.1} ms {:?}", core.status(0.1 * f as f64).stage_ms);
            }
        }
        let _ = out;
        for (stage, ms) in core.status(0.1 * f as f64).stage_ms {
            stages.entry(stage).or_default().push(ms);
        }
    }
    let record = rec.finish(&core, 0.1 * (frames + warmup) as f64)?;
    let (deferred, incomplete) = waits(&core);
    Ok(Pass {
        plan_deferred: deferred - waits_at_start.0,
        plan_incomplete: incomplete - waits_at_start.1,
        times,
        stages,
        spikes: recenters_or_spikes,
        hazard_cells: core.map().map(|m| m.hazard().count()).unwrap_or(0),
        record,
        handoff,
    })
}

pub fn run(json_out: bool, frames: usize) -> anyhow::Result<()> {
    anyhow::ensure!(frames > 0, "--frames must be at least 1");
    let (w, h) = (640u32, 480u32);
    let Pass {
        mut times,
        mut stages,
        spikes: recenters_or_spikes,
        hazard_cells,
        plan_deferred,
        plan_incomplete,
        ..
    } = timed_pass(frames, None, None)?;
    let median = percentile(&mut times, 50);
    let p99 = percentile(&mut times, 99);
    let max = percentile(&mut times, 100);
    // In the order a frame goes through them; stages the core may add later come last.
    let order = ["segment", "map", "recentre", "plan", "control", "total"];
    let rank = |k: &str| order.iter().position(|o| *o == k).unwrap_or(order.len());
    let mut stage_figures: Vec<(String, StageFigures)> =
        stages.iter_mut().map(|(k, v)| (k.clone(), StageFigures::of(v))).collect();
    stage_figures.sort_by_key(|(k, _)| rank(k));
    let stage_medians: serde_json::Map<String, serde_json::Value> =
        stage_figures.iter().map(|(k, f)| (k.clone(), json!(f.p50))).collect();
    let stage_percentiles: serde_json::Map<String, serde_json::Value> = stage_figures
        .iter()
        .map(|(k, f)| (k.clone(), json!({"p50": f.p50, "p90": f.p90, "p99": f.p99, "max": f.max})))
        .collect();
    let row = json!({
        "case": "edge-core-frame",
        "image": format!("{w}x{h}"),
        "grid": "800x800",
        "frames": frames,
        "median_ms": median,
        "p99_ms": p99,
        "max_ms": max,
        "stage_median_ms": stage_medians,
        "stage_ms": stage_percentiles,
        "frames_over_33ms": recenters_or_spikes,
        "hazard_cells": hazard_cells,
        "plan_deferred_frames": plan_deferred,
        "plan_incomplete_frames": plan_incomplete,
    });
    if json_out {
        println!("{row}");
    } else {
        println!(
            "edge core per 640x480 frame: median {median:.2} ms, p99 {p99:.2} ms, max {max:.2} ms over {frames} frames"
        );
        println!(
            "  plan steps on the last path: {plan_deferred} deferred (window recentre), {plan_incomplete} out of expansion budget"
        );
        for (stage, f) in &stage_figures {
            println!(
                "  {stage:<9} p50 {:7.3} ms  p90 {:7.3} ms  p99 {:7.3} ms  max {:7.3} ms",
                f.p50, f.p90, f.p99, f.max
            );
        }
    }
    Ok(())
}

/// The `p`-th percentile of a non-empty series by nearest rank: the smallest value with at
/// least `p` % of the series at or below it (`v[ceil(len * p / 100) - 1]` sorted; of 100
/// frames, p99 is the second slowest and `max` the slowest).
pub fn percentile(v: &mut [f64], p: usize) -> f64 {
    v.sort_by(f64::total_cmp);
    let rank = (v.len() * p).div_ceil(100).max(1);
    v[rank.min(v.len()) - 1]
}

/// One stage's milliseconds over the timed frames.
struct StageFigures {
    p50: f64,
    p90: f64,
    p99: f64,
    max: f64,
}

impl StageFigures {
    fn of(v: &mut [f64]) -> Self {
        Self {
            p50: percentile(v, 50),
            p90: percentile(v, 90),
            p99: percentile(v, 99),
            max: percentile(v, 100),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::percentile;

    #[test]
    fn nearest_rank_percentiles_of_one_to_a_hundred_are_their_ranks() {
        let mut v: Vec<f64> = (1..=100).rev().map(f64::from).collect();
        for p in [1, 50, 90, 99, 100] {
            assert_eq!(percentile(&mut v, p), p as f64);
        }
        let mut three = vec![3.0, 1.0, 2.0];
        assert_eq!(percentile(&mut three, 50), 2.0);
        assert_eq!(percentile(&mut three, 99), 3.0);
        assert_eq!(percentile(&mut [7.0], 0), 7.0);
    }
}
