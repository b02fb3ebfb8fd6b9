//! Hazard masks of one frame: boolean per-hazard masks merged into one index image,
//! each index naming a hazard's label and anxiety (the highest anxiety wins a pixel).

use super::anxiety::Anxiety;
use super::error::MapError;

/// Per-pixel hazard masks of one frame: `pixel_hazard[i]` is 0 (no hazard) or
/// `k + 1` for hazard `hazards[k]`. Build one from boolean masks with [`HazardMasks::merge`].
#[derive(Debug, Clone, Default)]
pub struct HazardMasks {
    pub width: usize,
    pub height: usize,
    pub pixel_hazard: Vec<u8>,
    pub hazards: Vec<MaskedHazard>,
}

/// The hazard a mask belongs to: its label id (see `LabelTable`) and anxiety.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MaskedHazard {
    pub label_id: u16,
    pub anxiety: Anxiety,
}

impl HazardMasks {
    /// Merges boolean masks (`mask[i] != 0` = inside) into one index image; where masks
    /// overlap the pixel keeps the hazard of highest anxiety (unscored counts lowest).
    pub fn merge(
        width: usize,
        height: usize,
        masks: &[(MaskedHazard, &[u8])],
    ) -> Result<Self, MapError> {
        if masks.len() > 254 {
            return Err(MapError::input("masks", format!("{} masks, limit 254", masks.len())));
        }
        let mut out = HazardMasks {
            width,
            height,
            pixel_hazard: vec![0; width * height],
            hazards: Vec::with_capacity(masks.len()),
        };
        for (k, (hazard, mask)) in masks.iter().enumerate() {
            if mask.len() != width * height {
                return Err(MapError::input(
                    format!("masks[{k}]"),
                    format!("{} pixels, expected {width}x{height}", mask.len()),
                ));
            }
            if let Anxiety::Level(l) = hazard.anxiety {
                Anxiety::scored(l)?;
            }
            out.hazards.push(*hazard);
            let index = (k + 1) as u8;
            let my_rank = hazard.anxiety.level();
            for (slot, &m) in out.pixel_hazard.iter_mut().zip(mask.iter()) {
                if m != 0 {
                    let current = *slot;
                    if current == 0
                        || out.hazards[usize::from(current) - 1].anxiety.level() < my_rank
                    {
                        *slot = index;
                    }
                }
            }
        }
        Ok(out)
    }

    pub(crate) fn validate(&self, width: usize, height: usize) -> Result<(), MapError> {
        if self.width != width || self.height != height {
            return Err(MapError::input(
                "masks",
                format!("{}x{} does not match depth {width}x{height}", self.width, self.height),
            ));
        }
        if self.pixel_hazard.len() != width * height {
            return Err(MapError::input(
                "masks.pixel_hazard",
                format!("{} pixels, expected {}", self.pixel_hazard.len(), width * height),
            ));
        }
        for (k, h) in self.hazards.iter().enumerate() {
            if let Anxiety::Level(l) = h.anxiety
                && !(1..=3).contains(&l)
            {
                return Err(MapError::input(
                    format!("masks.hazards[{k}].anxiety"),
                    format!("{l} is outside 1..3"),
                ));
            }
        }
        let n = self.hazards.len();
        if let Some(bad) = self.pixel_hazard.iter().find(|&&p| usize::from(p) > n) {
            return Err(MapError::input(
                "masks.pixel_hazard",
                format!("index {bad} but only {n} hazards"),
            ));
        }
        Ok(())
    }
}
