//! Crash-safe snapshots of the map's memory (hazard cells with labels, obstacle
//! evidence, experience events): written to a temporary file, synced and renamed, so
//! a restarted edge restores exactly what it knew.

use std::io::Write;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::error::MapError;
use super::experience::EventGaussian;
use super::grid::GridGeometry;

const MAGIC: &[u8; 8] = b"LACMAP01";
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
        for (i, e) in self.events.iter().enumerate() {
            e.validate()
                .map_err(|err| MapError::input(format!("snapshot.events[{i}]"), err.to_string()))?;
        }
        Ok(())
    }

    /// Encodes with a magic header.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = MAGIC.to_vec();
        // Plain data with no maps keyed by non-strings: serialisation cannot fail.
        out.extend(postcard::to_allocvec(self).unwrap_or_default());
        out
    }

    /// Decodes and validates.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, MapError> {
        let body = bytes
            .strip_prefix(MAGIC.as_slice())
            .ok_or_else(|| MapError::input("snapshot", "not a LaC map snapshot (bad magic)"))?;
        let snap: MapSnapshot = postcard::from_bytes(body)
            .map_err(|e| MapError::input("snapshot", format!("corrupt: {e}")))?;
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
            let mut bytes = MAGIC.to_vec();
            bytes.extend(&body);
            let _ = MapSnapshot::from_bytes(&bytes);
            let _ = MapSnapshot::from_bytes(&body);
        }
    }
}
