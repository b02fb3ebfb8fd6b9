//! The `label-image` backend: a simulator's segmentation camera. Hazard labels are
//! matched to the frame's instance labels by the rules in [`super::matching`], and each
//! hazard's mask is the union of the pixels of its matched instances.

use std::collections::{BTreeMap, HashSet};
use std::time::Instant;

use lac_shared::RgbdFrame;

use super::matching::match_instances;
use super::{HazardMask, HazardQuery, PerceiveError, Segmentation, Segmenter};

/// Ground-truth segmentation from the frame's label image.
#[derive(Debug, Default)]
pub struct LabelImageSegmenter {
    touching: HashSet<(u16, u16)>,
}

impl LabelImageSegmenter {
    pub fn new() -> Self {
        Self::default()
    }
}

/// Pairs of instance ids that share a horizontal or vertical pixel border.
fn touching_pairs(ids: &[u16], width: usize, out: &mut HashSet<(u16, u16)>) {
    out.clear();
    let height = ids.len().checked_div(width).unwrap_or(0);
    let mut add = |a: u16, b: u16| {
        if a != b && a != 0 && b != 0 {
            out.insert((a.min(b), a.max(b)));
        }
    };
    for y in 0..height {
        let row = &ids[y * width..(y + 1) * width];
        for x in 1..width {
            add(row[x - 1], row[x]);
        }
        if y + 1 < height {
            let next = &ids[(y + 1) * width..(y + 2) * width];
            for x in 0..width {
                add(row[x], next[x]);
            }
        }
    }
}

impl Segmenter for LabelImageSegmenter {
    fn name(&self) -> &'static str {
        "label-image"
    }

    fn segment(
        &mut self,
        frame: &RgbdFrame,
        hazards: &[HazardQuery],
    ) -> Result<Segmentation, PerceiveError> {
        let start = Instant::now();
        let labels = frame.labels.as_ref().ok_or_else(|| PerceiveError::MissingInput {
            backend: "label-image",
            what: "a label image in each frame (a simulator's segmentation camera)".into(),
        })?;
        let (w, h) = (labels.width as usize, labels.height as usize);
        if labels.ids.len() != w * h {
            return Err(PerceiveError::Backend {
                backend: "label-image",
                reason: format!("label image has {} ids for {w}x{h}", labels.ids.len()),
            });
        }
        let mut out = Segmentation { width: w, height: h, ..Default::default() };
        if hazards.is_empty() {
            return Ok(out);
        }
        touching_pairs(&labels.ids, w, &mut self.touching);
        let instances: Vec<(u16, &str)> =
            labels.names.iter().map(|n| (n.id, n.label.as_str())).collect();
        // One 0/1 entry per possible id: each pixel is one table read, never out of range.
        let mut owned = vec![0u8; usize::from(u16::MAX) + 1];
        let mut per_hazard: Vec<(Vec<u16>, f32)> = Vec::with_capacity(hazards.len());
        for hazard in hazards {
            let matched = match_instances(&hazard.label, &instances, &self.touching);
            let confidence = matched.iter().map(|m| m.1).fold(0.0f32, f32::max);
            per_hazard.push((matched.iter().map(|m| m.0).collect(), confidence));
        }
        for (k, (ids, confidence)) in per_hazard.iter().enumerate() {
            if ids.is_empty() {
                continue;
            }
            owned.fill(0);
            for &id in ids {
                owned[usize::from(id)] = 1;
            }
            let mask: Vec<u8> = labels.ids.iter().map(|&id| owned[usize::from(id)]).collect();
            if mask.contains(&1) {
                out.masks.push(HazardMask {
                    label: hazards[k].label.clone(),
                    anxiety: hazards[k].anxiety,
                    confidence: *confidence,
                    mask,
                    text: None,
                });
            }
        }
        let mut timings = BTreeMap::new();
        timings.insert("match".to_string(), start.elapsed().as_secs_f64() * 1e3);
        out.timings_ms = timings;
        Ok(out)
    }
}
