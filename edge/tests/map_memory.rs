//! Hazards the rolling window leaves behind come back when it returns: under random
//! sequences of window moves, every hazard cell placed at the start is in the window
//! exactly when its world position is (brute force over the placed cells), with its level
//! and label, a score given while it was away applies when it returns, and back at the
//! start the hazard cost equals the cost before the window moved. A snapshot written and
//! restored on the way (a restarted edge) changes none of that.

use lac_edge::map::anxiety::Anxiety;
use lac_edge::map::{CostMapEngine, GridGeometry, MapConfig, MapSnapshot};
use proptest::prelude::*;

const W: usize = 30;
const H: usize = 24;
const RES: f64 = 0.1;

/// The placed hazard cells: (world x, world y, level, label id).
type Placed = Vec<(f64, f64, u8, u16)>;

fn engine(cells: &[(usize, usize, u8, u16)]) -> (CostMapEngine, Placed) {
    let geometry = GridGeometry::new(W, H, RES, 0.0, 0.0);
    let mut e = CostMapEngine::with_geometry(MapConfig::default(), geometry, None).unwrap();
    let a = e.labels_mut().intern("wet floor");
    let b = e.labels_mut().intern("closed door");
    let ids = [a, b];
    let set: Vec<(usize, u8, u16)> = cells
        .iter()
        .map(|&(x, y, level, l)| (geometry.index(x, y), level, ids[l as usize]))
        .collect();
    e.set_hazard_cells(&set).unwrap();
    // What was set (a later cell at the same index replaces an earlier one).
    let mut placed = std::collections::BTreeMap::new();
    for &(x, y, level, l) in cells {
        placed.insert((x, y), (level, ids[l as usize]));
    }
    let placed = placed
        .into_iter()
        .map(|((x, y), (level, label))| {
            let (wx, wy) = geometry.cell_center(x, y);
            (wx, wy, level, label)
        })
        .collect();
    (e, placed)
}

/// Checks the window against the placed cells, with `wet_level` for the wet floor's cells.
fn check_window(e: &CostMapEngine, placed: &Placed, wet_level: Option<u8>) {
    let g = *e.geometry();
    let wet = e.labels().get("wet floor").unwrap();
    let mut inside = 0;
    for &(wx, wy, level, label) in placed {
        let Some((x, y)) = g.world_to_cell(wx, wy) else { continue };
        inside += 1;
        let i = g.index(x, y);
        let want = if label == wet { wet_level.unwrap_or(level) } else { level };
        assert_eq!(e.hazard().level()[i], want, "level at ({wx:.2}, {wy:.2})");
        assert_eq!(e.hazard().labels()[i], label, "label at ({wx:.2}, {wy:.2})");
    }
    assert_eq!(e.hazard().count(), inside, "hazard cells in the window");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn hazards_left_behind_return_with_the_window(
        cells in proptest::collection::vec((0..W, 0..H, 0u8..=3, 0u16..2), 1..40),
        moves in proptest::collection::vec((-45i64..=45, -45i64..=45), 1..6),
        rescore_at in 0usize..6,
        restart_at in 0usize..8,
    ) {
        // Level 0 with a label is a detected, unscored hazard: kept like the others.
        let (mut e, placed) = engine(&cells);
        let before: Vec<f32> = e.hazard_cost().to_vec();
        let mut wet_level = None;
        let (mut sx, mut sy) = (0, 0);
        for (k, &(dx, dy)) in moves.iter().enumerate() {
            e.shift(dx, dy);
            sx += dx;
            sy += dy;
            if k == rescore_at {
                e.rescore_label("wet floor", Anxiety::scored(3).unwrap());
                wet_level = Some(3);
            }
            if k == restart_at {
                let remembered = e.hazard_memory().len();
                let bytes = e.snapshot().to_bytes();
                let snapshot = MapSnapshot::from_bytes(&bytes).unwrap();
                prop_assert_eq!(snapshot.remembered.len(), remembered);
                e = CostMapEngine::restore(MapConfig::default(), snapshot).unwrap();
                prop_assert_eq!(e.hazard_memory().len(), remembered);
            }
            check_window(&e, &placed, wet_level);
        }
        e.shift(-sx, -sy);
        check_window(&e, &placed, wet_level);
        if wet_level.is_none() {
            let after = e.hazard_cost();
            for (i, (a, b)) in before.iter().zip(after).enumerate() {
                prop_assert!((a - b).abs() <= 1e-6, "cell {i}: cost {a} before, {b} after");
            }
        }
    }
}
