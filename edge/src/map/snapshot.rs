//! Crash-safe snapshots of the map's memory (hazard cells with labels, obstacle
//! evidence, experience events, and the hazard cells the window has left behind):
//! written to a temporary file, synced and renamed, so a restarted edge restores exactly
//! what it knew. Snapshots without the left-behind cells (`LACMAP01`) still load.

use std::io::Write;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::error::MapError;
use super::experience::EventGaussian;
use super::grid::GridGeometry;
use super::hazard_memory::{MAX_REMEMBERED_CELLS, RememberedCell};

/// The window's layers and events only.
const MAGIC_V1: &[u8; 8] = b"LACMAP01";
/// As `LACMAP01`, followed by the remembered hazard cells.
const MAGIC: &[u8; 8] = b"LACMAP02";
/// Largest snapshot accepted when reading.
pub const MAX_SNAPSHOT_BYTES: u64 = 512 << 20;

/// Everything the map remembers, independent of derived layers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapSnapshot {
    pub geometry: GridGeometry,
    /// Hazard label names by id.
    pub labels: Vec<String>,
    pub hazard_level: Vec<u8>,
    pub hazard_label: Vec<u16>,
    pub hazard_accepted: Vec<bool>,
    pub obstacle_log_odds: Vec<f32>,
    pub obstacle_observed: Vec<bool>,
    pub events: Vec<EventGaussian>,
    /// Accepted hazard cells outside the window, relative to its cell (0, 0). Encoded
    /// after the fields above.
    #[serde(skip)]
    pub remembered: Vec<RememberedCell>,
}

impl MapSnapshot {
    /// Checks that every layer has one value per cell and values are in range.
    pub fn validate(&self) -> Result<(), MapError> {
        let n = self.geometry.len();
        let g = &self.geometry;
        if g.width == 0 || g.height == 0 || !(g.resolution.is_finite() && g.resolution > 0.0) {
            return Err(MapError::input("snapshot.geometry", "empty grid or bad resolution"));
        }
        for (field, len) in [
            ("hazard_level", self.hazard_level.len()),
            ("hazard_label", self.hazard_label.len()),
            ("hazard_accepted", self.hazard_accepted.len()),
            ("obstacle_log_odds", self.obstacle_log_odds.len()),
            ("obstacle_observed", self.obstacle_observed.len()),
        ] {
            if len != n {
                return Err(MapError::input(
                    format!("snapshot.{field}"),
                    format!("{len} values for {n} cells"),
                ));
            }
        }
        if self.hazard_level.iter().any(|&l| l > 3) {
            return Err(MapError::input("snapshot.hazard_level", "level above 3"));
        }
        let labels = self.labels.len();
        if self
            .hazard_label
            .iter()
            .any(|&l| l != super::hazard::NO_LABEL && usize::from(l) >= labels)
        {
            return Err(MapError::input(
                "snapshot.hazard_label",
                format!("label id beyond {labels} labels"),
            ));
        }
        if self.obstacle_log_odds.iter().any(|v| !v.is_finite()) {
            return Err(MapError::input("snapshot.obstacle_log_odds", "non-finite value"));
        }
        self.validate_remembered(labels)?;
        for (i, e) in self.events.iter().enumerate() {
            e.validate()
                .map_err(|err| MapError::input(format!("snapshot.events[{i}]"), err.to_string()))?;
        }
        Ok(())
    }

    /// Remembered cells lie outside the window, at most [`MAX_REMEMBERED_CELLS`] of them,
    /// each once, with a level of at most 3 and a known label.
    fn validate_remembered(&self, labels: usize) -> Result<(), MapError> {
        let field = "snapshot.remembered";
        if self.remembered.len() > MAX_REMEMBERED_CELLS {
            return Err(MapError::input(
                field,
                format!("{} cells, limit {MAX_REMEMBERED_CELLS}", self.remembered.len()),
            ));
        }
        let (w, h) = (self.geometry.width as i64, self.geometry.height as i64);
        let mut seen = std::collections::HashSet::with_capacity(self.remembered.len());
        for (i, c) in self.remembered.iter().enumerate() {
            let problem = if (0..w).contains(&c.x) && (0..h).contains(&c.y) {
                Some("inside the window, where the hazard layer holds it".to_string())
            } else if c.level > 3 {
                Some(format!("level {} above 3", c.level))
            } else if usize::from(c.label) >= labels {
                Some(format!("label id {} beyond {labels} labels", c.label))
            } else if !seen.insert((c.x, c.y)) {
                Some("the same cell twice".to_string())
            } else {
                None
            };
            if let Some(problem) = problem {
                return Err(MapError::input(
                    format!("{field}[{i}]"),
                    format!("cell ({}, {}): {problem}", c.x, c.y),
                ));
            }
        }
        Ok(())
    }

    /// Encodes with a magic header: the fields, then the remembered cells.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = MAGIC.to_vec();
        // Plain data with no maps keyed by non-strings: serialisation cannot fail.
        out.extend(postcard::to_allocvec(self).unwrap_or_default());
        out.extend(postcard::to_allocvec(&self.remembered).unwrap_or_default());
        out
    }

    /// Decodes and validates (current and `LACMAP01` snapshots).
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, MapError> {
        let corrupt = |e: postcard::Error| MapError::input("snapshot", format!("corrupt: {e}"));
        let snap = if let Some(body) = bytes.strip_prefix(MAGIC.as_slice()) {
            let (mut snap, rest): (MapSnapshot, _) =
                postcard::take_from_bytes(body).map_err(corrupt)?;
            snap.remembered = postcard::from_bytes(rest).map_err(corrupt)?;
            snap
        } else if let Some(body) = bytes.strip_prefix(MAGIC_V1.as_slice()) {
            postcard::from_bytes(body).map_err(corrupt)?
        } else {
            return Err(MapError::input("snapshot", "not a LaC map snapshot (bad magic)"));
        };
        snap.validate()?;
        Ok(snap)
    }

    /// Writes atomically: temporary file in the same folder, fsync, rename, fsync folder.
    pub fn write_atomic(&self, path: impl AsRef<Path>) -> Result<(), MapError> {
        let path = path.as_ref();
        let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        std::fs::create_dir_all(dir).map_err(|e| MapError::file(dir, e))?;
        let tmp = path.with_extension("tmp");
        {
            let mut f = std::fs::File::create(&tmp).map_err(|e| MapError::file(&tmp, e))?;
            f.write_all(&self.to_bytes()).map_err(|e| MapError::file(&tmp, e))?;
            f.sync_all().map_err(|e| MapError::file(&tmp, e))?;
        }
        std::fs::rename(&tmp, path).map_err(|e| MapError::file(path, e))?;
        if let Ok(d) = std::fs::File::open(dir) {
            let _ = d.sync_all();
        }
        Ok(())
    }

    /// Reads a snapshot file (bounded size).
    pub fn read(path: impl AsRef<Path>) -> Result<Self, MapError> {
        let path = path.as_ref();
        let len = std::fs::metadata(path).map_err(|e| MapError::file(path, e))?.len();
        if len > MAX_SNAPSHOT_BYTES {
            return Err(MapError::file(path, format!("{len} bytes, limit {MAX_SNAPSHOT_BYTES}")));
        }
        let bytes = std::fs::read(path).map_err(|e| MapError::file(path, e))?;
        Self::from_bytes(&bytes).map_err(|e| MapError::file(path, e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn arbitrary_bytes_never_panic(body in prop::collection::vec(any::<u8>(), 0..512)) {
            for magic in [MAGIC, MAGIC_V1] {
                let mut bytes = magic.to_vec();
                bytes.extend(&body);
                let _ = MapSnapshot::from_bytes(&bytes);
            }
            let _ = MapSnapshot::from_bytes(&body);
        }
    }

    fn small() -> MapSnapshot {
        let n = 12;
        MapSnapshot {
            geometry: GridGeometry::new(4, 3, 0.1, 0.0, 0.0),
            labels: vec!["wet floor".into()],
            hazard_level: vec![0; n],
            hazard_label: vec![super::super::hazard::NO_LABEL; n],
            hazard_accepted: vec![false; n],
            obstacle_log_odds: vec![0.0; n],
            obstacle_observed: vec![false; n],
            events: Vec::new(),
            remembered: vec![
                RememberedCell { x: -1, y: 0, level: 2, label: 0 },
                RememberedCell { x: 4, y: -7, level: 0, label: 0 },
            ],
        }
    }

    #[test]
    fn remembered_cells_round_trip_and_v1_still_loads() {
        let snap = small();
        assert_eq!(MapSnapshot::from_bytes(&snap.to_bytes()).unwrap(), snap);
        // A snapshot written before the remembered cells were stored.
        let mut v1 = MAGIC_V1.to_vec();
        v1.extend(postcard::to_allocvec(&snap).unwrap());
        let old = MapSnapshot::from_bytes(&v1).unwrap();
        assert!(old.remembered.is_empty());
        assert_eq!(MapSnapshot { remembered: snap.remembered.clone(), ..old }, snap);
        // Truncated in the remembered cells.
        let bytes = snap.to_bytes();
        let err = MapSnapshot::from_bytes(&bytes[..bytes.len() - 2]).unwrap_err();
        assert!(err.to_string().contains("corrupt"), "{err}");
    }

    #[test]
    fn bad_remembered_cells_are_named() {
        let cases: [(RememberedCell, &str); 3] = [
            (RememberedCell { x: 3, y: 2, level: 1, label: 0 }, "inside the window"),
            (RememberedCell { x: 9, y: 2, level: 4, label: 0 }, "level 4"),
            (RememberedCell { x: 9, y: 2, level: 1, label: 1 }, "label id 1"),
        ];
        for (cell, want) in cases {
            let mut snap = small();
            snap.remembered.push(cell);
            let err = MapSnapshot::from_bytes(&snap.to_bytes()).unwrap_err().to_string();
            assert!(err.contains("snapshot.remembered[2]") && err.contains(want), "{err}");
        }
        let mut snap = small();
        snap.remembered.push(snap.remembered[0]);
        let err = MapSnapshot::from_bytes(&snap.to_bytes()).unwrap_err().to_string();
        assert!(err.contains("the same cell twice"), "{err}");
    }
}
