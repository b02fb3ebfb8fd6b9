//! The map summary in the edge's status: accepted hazard cells per anxiety level,
//! obstacle cells, the window's geometry, and a digest of the hazard memory in world
//! cell coordinates, so a restored map can be compared with the one that was saved.

use lac_shared::MapSummary;

use crate::map::CostMapEngine;

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;

/// 64-bit FNV-1a.
#[derive(Debug, Clone, Copy)]
struct Fnv1a(u64);

impl Fnv1a {
    fn new() -> Self {
        Self(FNV_OFFSET)
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(FNV_PRIME);
        }
    }
}

/// One accepted hazard cell in world cell coordinates.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
struct WorldHazardCell<'a> {
    ix: i64,
    iy: i64,
    level: u8,
    label: &'a str,
}

/// World cell index of the window's cell 0 along one axis.
fn world_offset(origin: f64, resolution: f64) -> i64 {
    (origin / resolution).round() as i64
}

/// Summarises `engine`'s memory (one pass over the grid).
pub fn summarize(engine: &CostMapEngine) -> MapSummary {
    let g = engine.geometry();
    let hazard = engine.hazard();
    let (levels, label_ids) = (hazard.level(), hazard.labels());
    let labels = engine.labels();
    let (ox, oy) = (world_offset(g.origin_x, g.resolution), world_offset(g.origin_y, g.resolution));
    let mut by_level = [0u64; 4];
    let mut cells = Vec::new();
    let mut obstacle_cells = 0u64;
    for i in 0..g.len() {
        if engine.obstacle().is_occupied(i) {
            obstacle_cells += 1;
        }
        if !hazard.is_hazard(i) {
            continue;
        }
        let level = levels[i].min(3);
        by_level[usize::from(level)] += 1;
        cells.push(WorldHazardCell {
            ix: ox + (i % g.width) as i64,
            iy: oy + (i / g.width) as i64,
            level,
            label: labels.name(label_ids[i]).unwrap_or(""),
        });
    }
    cells.sort_unstable();
    let mut digest = Fnv1a::new();
    for c in &cells {
        digest.write(&c.ix.to_le_bytes());
        digest.write(&c.iy.to_le_bytes());
        digest.write(&[c.level]);
        digest.write(&(c.label.len() as u32).to_le_bytes());
        digest.write(c.label.as_bytes());
    }
    MapSummary {
        width: u32::try_from(g.width).unwrap_or(u32::MAX),
        height: u32::try_from(g.height).unwrap_or(u32::MAX),
        resolution: g.resolution,
        origin_x: g.origin_x,
        origin_y: g.origin_y,
        hazard_cells: cells.len() as u64,
        hazard_cells_by_level: by_level,
        hazard_digest: digest.0,
        obstacle_cells,
        remembered_hazard_cells: engine.hazard_memory().len() as u64,
        forgotten_hazard_cells: engine.hazard_memory().forgotten(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::{MapConfig, NO_LABEL};

    fn config() -> MapConfig {
        MapConfig { width: 60, height: 50, ..MapConfig::default() }
    }

    /// An engine with hazard cells of two labels at every level, including unscored.
    fn engine() -> CostMapEngine {
        let mut engine = CostMapEngine::new(config(), 1.0, -2.0).unwrap();
        let door = engine.labels_mut().intern("closed door");
        let wet = engine.labels_mut().intern("wet floor");
        let w = engine.geometry().width;
        let cells: Vec<(usize, u8, u16)> = (0..40)
            .map(|k| {
                let (x, y) = (5 + k % 10, 10 + k / 10);
                (y * w + x, (k % 4) as u8, if k % 3 == 0 { door } else { wet })
            })
            .collect();
        engine.set_hazard_cells(&cells).unwrap();
        engine
    }

    #[test]
    fn the_fnv1a_digest_matches_the_reference_values() {
        let digest = |bytes: &[u8]| {
            let mut h = Fnv1a::new();
            h.write(bytes);
            h.0
        };
        assert_eq!(digest(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(digest(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(digest(b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn counts_equal_a_brute_force_count_over_the_layers() {
        let engine = engine();
        let s = summarize(&engine);
        let hazard = engine.hazard();
        let n = engine.geometry().len();
        let accepted: Vec<usize> = (0..n).filter(|&i| hazard.is_hazard(i)).collect();
        assert_eq!(s.hazard_cells, accepted.len() as u64);
        assert_eq!(s.hazard_cells, 40);
        for level in 0..4u8 {
            let count = accepted.iter().filter(|&&i| hazard.level()[i] == level).count();
            assert_eq!(s.hazard_cells_by_level[usize::from(level)], count as u64, "level {level}");
        }
        let obstacles = (0..n).filter(|&i| engine.obstacle().cost(i) >= 1.0).count();
        assert_eq!(s.obstacle_cells, obstacles as u64);
        assert_eq!((s.width, s.height, s.resolution), (60, 50, engine.geometry().resolution));
        assert_eq!(
            (s.origin_x, s.origin_y),
            (engine.geometry().origin_x, engine.geometry().origin_y)
        );
    }

    #[test]
    fn the_digest_survives_snapshot_and_restore() {
        let engine = engine();
        let restored = CostMapEngine::restore(config(), engine.snapshot()).unwrap();
        assert_eq!(summarize(&restored), summarize(&engine));
    }

    #[test]
    fn the_digest_changes_with_one_cell() {
        let base = summarize(&engine());
        let w = engine().geometry().width;
        let cell = 10 * w + 5;
        let label = engine().hazard().labels()[cell];

        let mut level_changed = engine();
        let level = engine().hazard().level()[cell];
        level_changed.set_hazard_cells(&[(cell, (level + 1) % 4, label)]).unwrap();
        let s = summarize(&level_changed);
        assert_eq!(s.hazard_cells, base.hazard_cells);
        assert_ne!(s.hazard_digest, base.hazard_digest);

        let mut label_changed = engine();
        let other = label_changed.labels_mut().intern("cable");
        label_changed.set_hazard_cells(&[(cell, level, other)]).unwrap();
        assert_ne!(summarize(&label_changed).hazard_digest, base.hazard_digest);

        let mut removed = engine();
        removed.set_hazard_cells(&[(cell, 0, NO_LABEL)]).unwrap();
        let s = summarize(&removed);
        assert_eq!(s.hazard_cells, base.hazard_cells - 1);
        assert_ne!(s.hazard_digest, base.hazard_digest);

        let mut added = engine();
        added.set_hazard_cells(&[(30 * w + 30, 2, label)]).unwrap();
        assert_ne!(summarize(&added).hazard_digest, base.hazard_digest);
    }

    #[test]
    fn the_digest_does_not_depend_on_the_window_origin() {
        let base = summarize(&engine());
        // Shifts that keep every hazard cell inside the window.
        for (dx, dy) in [(3, 0), (0, -4), (-2, 5), (1, 1)] {
            let mut moved = engine();
            moved.shift(dx, dy);
            let s = summarize(&moved);
            assert_ne!((s.origin_x, s.origin_y), (base.origin_x, base.origin_y));
            assert_eq!(s.hazard_cells, base.hazard_cells, "shift {dx},{dy}");
            assert_eq!(s.hazard_digest, base.hazard_digest, "shift {dx},{dy}");
        }
    }

    #[test]
    fn an_empty_map_has_the_empty_digest() {
        let engine = CostMapEngine::new(config(), 0.0, 0.0).unwrap();
        let s = summarize(&engine);
        assert_eq!((s.hazard_cells, s.obstacle_cells), (0, 0));
        assert_eq!(s.hazard_digest, FNV_OFFSET);
    }
}
