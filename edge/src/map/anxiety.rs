//! The anxiety of a hazard as the map stores it: a VLM score 1..=3, or "detected, not
//! yet scored" (such cells gain cost once the score arrives).

use super::error::MapError;

/// Anxiety of a hazard mask: scored 1..=3, or detected but not yet scored.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Anxiety {
    Unscored,
    Level(u8),
}

impl Anxiety {
    /// Level used for cost (0 for unscored); out-of-range levels are rejected earlier.
    pub fn level(self) -> u8 {
        match self {
            Anxiety::Unscored => 0,
            Anxiety::Level(l) => l,
        }
    }

    /// Validated constructor for a 1..=3 score.
    pub fn scored(level: u8) -> Result<Self, MapError> {
        if (1..=3).contains(&level) {
            Ok(Anxiety::Level(level))
        } else {
            Err(MapError::input("anxiety", format!("{level} is outside 1..3")))
        }
    }
}
