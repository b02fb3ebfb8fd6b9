//! Hazard reach against brute force: with reach on, every map cell's cost is the max over
//! every hazard cell of the paper's truncated Gaussian of the distance beyond that cell's
//! reach (the reported `reach_m`, else its cluster's extent), over random footprints,
//! reaches and incremental sequences; reach 0 is the paper's formula exactly.

use std::collections::{HashMap, HashSet};

use lac_edge::map::{
    Anxiety, CostMapEngine, GridGeometry, MapConfig, NO_LABEL, PropagationAlgorithm, ReachMode,
};
use proptest::prelude::*;

const LABELS: [&str; 3] = ["closed door", "chair", "cart"];
const FOOTPRINT_M: f64 = 0.3;

/// Hazard cells by global cell coordinates: (level, label index).
type Hazards = HashMap<(i64, i64), (u8, usize)>;

/// Reach in cells of every in-window hazard cell, from the rule written out directly:
/// the reported reach, else the diameter of the cell's 8-connected same-label cluster
/// (cell centres, every pair compared) plus one cell; rounded, cut at `max_m`.
fn brute_reach(
    hazards: &Hazards,
    reported: &[Option<f64>; 3],
    resolution: f64,
    max_m: f64,
) -> HashMap<(i64, i64), f64> {
    let max_cells = (max_m / resolution).round();
    let round = |m: f64| (m / resolution).round().min(max_cells);
    let mut out = HashMap::new();
    let mut seen = HashSet::new();
    for (&start, &(level, label)) in hazards {
        if level == 0 || seen.contains(&start) {
            continue;
        }
        let mut cluster = vec![start];
        seen.insert(start);
        let mut k = 0;
        while k < cluster.len() {
            let (x, y) = cluster[k];
            k += 1;
            for dx in -1..=1 {
                for dy in -1..=1 {
                    let n = (x + dx, y + dy);
                    if let Some(&(l, lab)) = hazards.get(&n)
                        && l > 0
                        && lab == label
                        && seen.insert(n)
                    {
                        cluster.push(n);
                    }
                }
            }
        }
        let reach = match reported[label] {
            Some(r) => round(r),
            None => {
                let mut d2 = 0i64;
                for a in &cluster {
                    for b in &cluster {
                        d2 = d2.max((a.0 - b.0).pow(2) + (a.1 - b.1).pow(2));
                    }
                }
                round(((d2 as f64).sqrt() + 1.0) * resolution)
            }
        };
        for c in cluster {
            out.insert(c, reach * resolution);
        }
    }
    out
}

/// The reach-shifted truncated Gaussian, max over every hazard cell, for a disc of
/// radius `footprint` at each cell.
#[allow(clippy::too_many_arguments)]
fn brute_cost(
    width: usize,
    height: usize,
    resolution: f64,
    hazards: &Hazards,
    reach: &HashMap<(i64, i64), f64>,
    offset: (i64, i64),
    sigmas: [f64; 3],
    footprint: f64,
) -> Vec<f64> {
    let mut out = vec![0.0f64; width * height];
    for (&(gx, gy), &(a, _)) in hazards {
        if a == 0 {
            continue;
        }
        let r = reach[&(gx, gy)];
        let (hx, hy) = (gx - offset.0, gy - offset.1);
        let s = sigmas[usize::from(a) - 1];
        for y in 0..height as i64 {
            for x in 0..width as i64 {
                let dist = (((x - hx).pow(2) + (y - hy).pow(2)) as f64).sqrt() * resolution;
                let d = (dist - (footprint + r)).max(0.0);
                if d <= 3.0 * s * (1.0 + 1e-9) {
                    let v = (-(d * d) / (2.0 * s * s)).exp() * f64::from(a) / 3.0;
                    let slot = &mut out[y as usize * width + x as usize];
                    *slot = slot.max(v.clamp(0.0, 1.0));
                }
            }
        }
    }
    out
}

#[derive(Debug, Clone)]
enum Op {
    /// A run of cells from a start along a direction (a door leaf, a chair's edge).
    Line {
        x: usize,
        y: usize,
        dir: usize,
        len: usize,
        level: u8,
        label: usize,
    },
    Add(Vec<(usize, usize, u8, usize)>),
    Remove(Vec<(usize, usize)>),
    Rescore(usize, u8),
    Reach(usize, Option<f64>),
    Shift(i64, i64),
    Rebuild,
}

fn op_strategy() -> impl Strategy<Value = Op> {
    prop_oneof![
        3 => (0usize..48, 0usize..48, 0usize..8, 1usize..20, 1u8..=3, 0usize..3)
            .prop_map(|(x, y, dir, len, level, label)| Op::Line { x, y, dir, len, level, label }),
        3 => prop::collection::vec((0usize..48, 0usize..48, 0u8..=3, 0usize..3), 1..20)
            .prop_map(Op::Add),
        1 => prop::collection::vec((0usize..48, 0usize..48), 1..20).prop_map(Op::Remove),
        1 => (0usize..3, 1u8..=3).prop_map(|(l, a)| Op::Rescore(l, a)),
        3 => (0usize..3, prop_oneof![Just(None), (0.0f64..2.0).prop_map(Some)])
            .prop_map(|(l, r)| Op::Reach(l, r)),
        2 => (-12i64..=12, -12i64..=12).prop_map(|(x, y)| Op::Shift(x, y)),
        1 => Just(Op::Rebuild),
    ]
}

fn algorithm_strategy() -> impl Strategy<Value = PropagationAlgorithm> {
    prop_oneof![
        Just(PropagationAlgorithm::Auto),
        Just(PropagationAlgorithm::Stamp),
        Just(PropagationAlgorithm::DistanceTransform),
    ]
}

fn reach_config(sigmas: [f64; 3], algorithm: PropagationAlgorithm, max_reach_m: f64) -> MapConfig {
    let mut config = MapConfig::default();
    config.gaussian.sigma = lac_edge::map::SigmaMethod::Fixed { sigmas_m: sigmas };
    config.gaussian.algorithm = algorithm;
    config.gaussian.reach = ReachMode::On;
    config.gaussian.max_reach_m = max_reach_m;
    config.inflation.inscribed_radius_m = FOOTPRINT_M;
    config
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn reaching_cost_matches_brute_force(
        width in 8usize..48,
        height in 8usize..48,
        resolution in prop_oneof![Just(0.05f64), 0.04f64..0.1],
        sigmas in (0.05f64..0.3, 0.05f64..0.3, 0.05f64..0.3),
        max_reach_m in prop_oneof![Just(1.5f64), 0.0f64..1.2],
        algorithm in algorithm_strategy(),
        ops in prop::collection::vec(op_strategy(), 1..10),
    ) {
        let sigmas = [sigmas.0, sigmas.1, sigmas.2];
        let config = reach_config(sigmas, algorithm, max_reach_m);
        let geometry = GridGeometry::new(width, height, resolution, 0.0, 0.0);
        let mut engine = CostMapEngine::with_geometry(config, geometry, None).unwrap();
        let ids: Vec<u16> = LABELS.iter().map(|l| engine.labels_mut().intern(l)).collect();
        let mut hazards: Hazards = HashMap::new();
        let mut reported: [Option<f64>; 3] = [None; 3];
        let mut offset = (0i64, 0i64);
        let in_window = |x: i64, y: i64| x >= 0 && y >= 0 && x < width as i64 && y < height as i64;
        for op in &ops {
            match op {
                Op::Line { x, y, dir, len, level, label } => {
                    let (dx, dy) = [(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1)][*dir];
                    let mut batch = vec![];
                    for k in 0..*len as i64 {
                        let (cx, cy) = ((*x % width) as i64 + dx * k, (*y % height) as i64 + dy * k);
                        if in_window(cx, cy) {
                            batch.push((cy as usize * width + cx as usize, *level, ids[*label]));
                            hazards.insert((cx + offset.0, cy + offset.1), (*level, *label));
                        }
                    }
                    engine.set_hazard_cells(&batch).unwrap();
                }
                Op::Add(cells) => {
                    let mut batch = vec![];
                    for &(x, y, a, label) in cells {
                        let (x, y) = (x % width, y % height);
                        let key = (x as i64 + offset.0, y as i64 + offset.1);
                        if a == 0 {
                            // Detected but unscored: no cost, still the label's cell.
                            batch.push((y * width + x, 0, ids[label]));
                        } else {
                            batch.push((y * width + x, a, ids[label]));
                        }
                        hazards.insert(key, (a, label));
                    }
                    engine.set_hazard_cells(&batch).unwrap();
                }
                Op::Remove(cells) => {
                    let mut batch = vec![];
                    for &(x, y) in cells {
                        let (x, y) = (x % width, y % height);
                        batch.push((y * width + x, 0, NO_LABEL));
                        hazards.remove(&(x as i64 + offset.0, y as i64 + offset.1));
                    }
                    engine.set_hazard_cells(&batch).unwrap();
                }
                Op::Rescore(label, a) => {
                    engine.rescore_label(LABELS[*label], Anxiety::Level(*a));
                    for v in hazards.values_mut() {
                        if v.1 == *label {
                            v.0 = *a;
                        }
                    }
                }
                Op::Reach(label, r) => {
                    engine.set_label_reach(LABELS[*label], *r);
                    reported[*label] = *r;
                }
                Op::Shift(dx, dy) => {
                    engine.shift(*dx, *dy);
                    offset = (offset.0 + dx, offset.1 + dy);
                }
                Op::Rebuild => {
                    engine.rebuild();
                }
            }
            // Cells the window left are remembered and come back with it; its cost and
            // reach see only the cells inside it.
            let visible: Hazards = hazards
                .iter()
                .filter(|&(&(gx, gy), _)| in_window(gx - offset.0, gy - offset.1))
                .map(|(k, v)| (*k, *v))
                .collect();
            let reach = brute_reach(&visible, &reported, resolution, max_reach_m);
            let expect = brute_cost(width, height, resolution, &visible, &reach, offset, sigmas, 0.0);
            let touched = brute_cost(width, height, resolution, &visible, &reach, offset, sigmas, FOOTPRINT_M);
            let (got, planning) = (engine.hazard_cost(), engine.planning_cost());
            for i in 0..width * height {
                prop_assert!((f64::from(got[i]) - expect[i]).abs() <= 1e-5,
                    "cell {},{} after {:?}: {} vs {}", i % width, i / width, op, got[i], expect[i]);
                let e = touched[i].max(expect[i]);
                prop_assert!((f64::from(planning[i]) - e).abs() <= 1e-5,
                    "planning cell {},{} after {:?}: {} vs {}", i % width, i / width, op, planning[i], e);
            }
        }
    }

    /// Reach 0 for every hazard is the paper's formula: the same bits as reach off.
    #[test]
    fn reach_zero_is_the_paper_formula_exactly(
        cells in prop::collection::vec((0usize..40, 0usize..40, 1u8..=3, 0usize..3), 1..60),
        algorithm in algorithm_strategy(),
    ) {
        let sigmas = [0.15, 0.20, 0.25];
        let geometry = GridGeometry::new(40, 40, 0.05, 0.0, 0.0);
        let mut off_config = reach_config(sigmas, algorithm, 1.5);
        off_config.gaussian.reach = ReachMode::Off;
        let mut off = CostMapEngine::with_geometry(off_config, geometry, None).unwrap();
        let mut on = CostMapEngine::with_geometry(reach_config(sigmas, algorithm, 1.5), geometry, None).unwrap();
        for engine in [&mut off, &mut on] {
            let ids: Vec<u16> = LABELS.iter().map(|l| engine.labels_mut().intern(l)).collect();
            for l in LABELS {
                engine.set_label_reach(l, Some(0.0));
            }
            let batch: Vec<_> = cells.iter().map(|&(x, y, a, l)| (y * 40 + x, a, ids[l])).collect();
            engine.set_hazard_cells(&batch).unwrap();
        }
        prop_assert_eq!(on.hazard_cost(), off.hazard_cost());
        prop_assert_eq!(on.planning_cost(), off.planning_cost());
    }
}

/// A closed door seen from the room: a leaf 0.8 m wide and two cells thick along the
/// wall. Its extent is its width, so the quarter disc it sweeps opening 90 degrees about
/// its hinge carries the full cost, and the cost ends 3 sigma beyond the leaf's reach.
#[test]
fn door_leaf_extent_covers_its_swing() {
    let (w, h, res) = (80usize, 60usize, 0.05);
    let mut config = reach_config([0.15, 0.20, 0.25], PropagationAlgorithm::Auto, 1.5);
    config.inflation.enabled = false;
    let mut engine =
        CostMapEngine::with_geometry(config, GridGeometry::new(w, h, res, 0.0, 0.0), None).unwrap();
    let door = engine.labels_mut().intern("closed door");
    let (hinge_x, wall_y) = (20usize, 10usize);
    let leaf: Vec<(usize, u8, u16)> = (0..16)
        .flat_map(|dx| (0..2).map(move |dy| ((wall_y + dy) * w + hinge_x + dx, 2, door)))
        .collect();
    engine.set_hazard_cells(&leaf).unwrap();
    let reach = engine.reach().unwrap();
    // 16 cells long, 2 thick: diameter sqrt(15^2 + 1) + 1 = 16.03 cells -> 16 = 0.8 m.
    assert_eq!(reach.cells()[wall_y * w + hinge_x], 16);
    let full = 2.0f32 / 3.0;
    let cost = engine.hazard_cost();
    let hinge = (hinge_x as f64, wall_y as f64);
    for y in wall_y..h {
        for x in 0..w {
            let d = ((x as f64 - hinge.0).powi(2) + (y as f64 - hinge.1).powi(2)).sqrt() * res;
            if d <= 0.8 && x >= hinge_x {
                assert_eq!(cost[y * w + x], full, "swept cell {x},{y}");
            }
        }
    }
    // Straight out from the middle of the leaf: full up to 0.8 m, Gaussian to 0.8 + 0.6.
    let mid = hinge_x + 8;
    let at = |dy: usize| cost[(wall_y + 1 + dy) * w + mid];
    assert_eq!(at(16), full);
    let expect = |beyond: f64| (2.0 / 3.0 * (-(beyond * beyond) / (2.0 * 0.04)).exp()) as f32;
    assert!((at(20) - expect(0.2)).abs() < 1e-6);
    assert!((at(28) - expect(0.6)).abs() < 1e-6);
    assert_eq!(at(29), 0.0);
}
