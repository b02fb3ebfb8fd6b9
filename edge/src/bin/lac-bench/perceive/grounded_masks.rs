//! The grounded pipeline's `masks` stage against its full-frame baseline on the same
//! segmenter and frame: frames alternate between the two paths, the hazard masks must be
//! identical, and the medians of the whole frame and of the stage are reported with ratios.

use std::time::Instant;

use anyhow::{Context, bail};
use lac_edge::perceive::onnx::GroundedSegmenter;
use lac_edge::perceive::{HazardQuery, Segmenter};
use lac_shared::RgbdFrame;
use serde_json::{Value, json};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => v[n / 2],
        n => (v[n / 2 - 1] + v[n / 2]) / 2.0,
    }
}

/// Milliseconds of one frame and of its `masks` stage, and the hazard masks found.
fn one_frame(
    seg: &mut GroundedSegmenter,
    frame: &RgbdFrame,
    hazards: &[HazardQuery],
    full_frame: bool,
) -> anyhow::Result<(f64, f64, Vec<lac_edge::perceive::HazardMask>)> {
    seg.use_full_frame_masks(full_frame);
    let t = Instant::now();
    let out = seg.segment(frame, hazards);
    let total = t.elapsed().as_secs_f64() * 1e3;
    seg.use_full_frame_masks(false);
    let out = out?;
    let masks = *out.timings_ms.get("masks").context("no masks stage timing")?;
    Ok((total, masks, out.masks))
}

/// Medians over `frames` frames per path (after one warm-up each) and the ratios
/// full-frame / per-box-rectangle.
pub fn compare(
    seg: &mut GroundedSegmenter,
    frame: &RgbdFrame,
    hazards: &[HazardQuery],
    frames: usize,
) -> anyhow::Result<Value> {
    let (_, _, expected) = one_frame(seg, frame, hazards, true)?;
    let (_, _, found) = one_frame(seg, frame, hazards, false)?;
    if found != expected {
        bail!("the per-box masks differ from the full-frame masks");
    }
    let (mut total, mut masks, mut base_total, mut base_masks) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for i in 0..frames {
        // Alternate which path goes first, so drift on the machine hits both alike.
        for full_frame in [i % 2 == 0, i % 2 != 0] {
            let (t, m, _) = one_frame(seg, frame, hazards, full_frame)?;
            if full_frame {
                base_total.push(t);
                base_masks.push(m);
            } else {
                total.push(t);
                masks.push(m);
            }
        }
    }
    let (total, masks) = (median(total), median(masks));
    let (base_total, base_masks) = (median(base_total), median(base_masks));
    Ok(json!({
        "frames_per_path": frames,
        "ms_median": total,
        "masks_ms_median": masks,
        "full_frame_ms_median": base_total,
        "full_frame_masks_ms_median": base_masks,
        "masks_speedup": base_masks / masks,
        "frame_speedup": base_total / total,
        "masks_target_ms": 10,
    }))
}
