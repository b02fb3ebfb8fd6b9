//! The map engine's hazard cost against a brute-force evaluation of the paper's
//! formula (every hazard cell x every map cell), over random grids, hazard sets, both
//! sigma methods, both algorithms and incremental sequences (add, forget, rescore, shift).

use std::collections::HashMap;

use lac_edge::map::{
    Anxiety, CostMapEngine, EventGaussian, GridGeometry, MapConfig, NO_LABEL, PropagationAlgorithm,
    SigmaMethod,
};
use proptest::prelude::*;

/// Sigma for anxiety `a`, written from the paper's definitions.
fn sigma(method: &SigmaMethod, a: u8) -> f64 {
    match *method {
        SigmaMethod::Fixed { sigmas_m } => sigmas_m[a as usize - 1],
        SigmaMethod::WeberFechner { sigma_k_m, temperature, floor_m } => {
            let s = sigma_k_m * (f64::from(a) / temperature).ln();
            if s < floor_m { floor_m } else { s }
        }
    }
}

/// Brute force: for every map cell, the max over every hazard cell of its kernel.
fn brute_force(
    width: usize,
    height: usize,
    resolution: f64,
    hazards: &HashMap<(i64, i64), u8>,
    offset: (i64, i64),
    method: &SigmaMethod,
    truncation: f64,
) -> Vec<f64> {
    brute_force_footprint(width, height, resolution, hazards, offset, method, truncation, 0.0)
}

/// The same for a disc of radius `footprint` at each cell: the highest cost it touches,
/// i.e. each kernel evaluated at `max(d - footprint, 0)`.
#[allow(clippy::too_many_arguments)]
fn brute_force_footprint(
    width: usize,
    height: usize,
    resolution: f64,
    hazards: &HashMap<(i64, i64), u8>,
    offset: (i64, i64),
    method: &SigmaMethod,
    truncation: f64,
    footprint: f64,
) -> Vec<f64> {
    let mut out = vec![0.0f64; width * height];
    for (&(gx, gy), &a) in hazards {
        if a == 0 {
            continue;
        }
        let (hx, hy) = (gx - offset.0, gy - offset.1);
        let s = sigma(method, a);
        for y in 0..height as i64 {
            for x in 0..width as i64 {
                let d = ((((x - hx).pow(2) + (y - hy).pow(2)) as f64).sqrt() * resolution
                    - footprint)
                    .max(0.0);
                if d <= truncation * s * (1.0 + 1e-9) {
                    let v = (-(d * d) / (2.0 * s * s)).exp() * f64::from(a) / 3.0;
                    let slot = &mut out[(y as usize) * width + x as usize];
                    *slot = slot.max(v.clamp(0.0, 1.0));
                }
            }
        }
    }
    out
}

#[derive(Debug, Clone)]
enum Op {
    Add(Vec<(usize, usize, u8)>),
    Remove(Vec<(usize, usize)>),
    Rescore(u8),
    Shift(i64, i64),
    Rebuild,
}

fn op_strategy() -> impl Strategy<Value = Op> {
    prop_oneof![
        4 => prop::collection::vec((0usize..64, 0usize..64, 0u8..=3), 1..40).prop_map(Op::Add),
        2 => prop::collection::vec((0usize..64, 0usize..64), 1..30).prop_map(Op::Remove),
        1 => (1u8..=3).prop_map(Op::Rescore),
        2 => (-20i64..=20, -20i64..=20).prop_map(|(x, y)| Op::Shift(x, y)),
        1 => Just(Op::Rebuild),
    ]
}

fn method_strategy() -> impl Strategy<Value = SigmaMethod> {
    prop_oneof![
        (0.02f64..0.4, 0.02f64..0.4, 0.02f64..0.4)
            .prop_map(|(a, b, c)| SigmaMethod::Fixed { sigmas_m: [a, b, c] }),
        Just(SigmaMethod::Fixed { sigmas_m: [0.15, 0.20, 0.25] }),
        (0.02f64..0.3, 0.05f64..2.5).prop_map(|(k, t)| SigmaMethod::WeberFechner {
            sigma_k_m: k,
            temperature: t,
            floor_m: 0.01
        }),
    ]
}

fn algorithm_strategy() -> impl Strategy<Value = PropagationAlgorithm> {
    prop_oneof![
        Just(PropagationAlgorithm::Auto),
        Just(PropagationAlgorithm::Stamp),
        Just(PropagationAlgorithm::DistanceTransform),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn incremental_hazard_cost_matches_brute_force(
        width in 8usize..56,
        height in 8usize..56,
        resolution in prop_oneof![Just(0.05f64), 0.03f64..0.12],
        truncation in prop_oneof![Just(3.0f64), 1.0f64..4.0],
        method in method_strategy(),
        algorithm in algorithm_strategy(),
        ops in prop::collection::vec(op_strategy(), 1..12),
    ) {
        let mut config = MapConfig::default();
        config.gaussian.sigma = method;
        config.gaussian.truncation_sigmas = truncation;
        config.gaussian.algorithm = algorithm;
        let geometry = GridGeometry::new(width, height, resolution, 0.0, 0.0);
        let mut engine = CostMapEngine::with_geometry(config, geometry, None).unwrap();
        let labels = [
            engine.labels_mut().intern("closed door"),
            engine.labels_mut().intern("chair"),
        ];
        // Hazard cells keyed by global cell coordinates; `offset` = window origin in cells.
        // Cells the window leaves are remembered and come back with it: only the cells
        // inside the window are seen by its cost.
        let mut hazards: HashMap<(i64, i64), (u8, u16)> = HashMap::new();
        let mut offset = (0i64, 0i64);
        for op in &ops {
            match op {
                Op::Add(cells) => {
                    let mut batch = vec![];
                    for &(x, y, a) in cells {
                        let (x, y) = (x % width, y % height);
                        let label = labels[(x + y) % 2];
                        batch.push((y * width + x, a, label));
                        hazards.insert((x as i64 + offset.0, y as i64 + offset.1), (a, label));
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
                Op::Rescore(a) => {
                    engine.rescore_label("closed door", Anxiety::Level(*a));
                    for v in hazards.values_mut() {
                        if v.1 == labels[0] {
                            v.0 = *a;
                        }
                    }
                }
                Op::Shift(dx, dy) => {
                    engine.shift(*dx, *dy);
                    offset = (offset.0 + dx, offset.1 + dy);
                }
                Op::Rebuild => {
                    engine.rebuild();
                }
            }
            let in_window = |&(gx, gy): &(i64, i64)| {
                let (x, y) = (gx - offset.0, gy - offset.1);
                x >= 0 && y >= 0 && x < width as i64 && y < height as i64
            };
            let levels: HashMap<(i64, i64), u8> =
                hazards.iter().filter(|(k, _)| in_window(k)).map(|(k, v)| (*k, v.0)).collect();
            let expect = brute_force(width, height, resolution, &levels, offset, &method, truncation);
            let under_footprint = brute_force_footprint(width, height, resolution, &levels, offset, &method, truncation, 0.3);
            let planning = engine.planning_cost();
            for i in 0..width * height {
                let e = under_footprint[i].max(expect[i]);
                prop_assert!((f64::from(planning[i]) - e).abs() <= 1e-5, "planning cell {} after {:?}: {} vs {}", i, op, planning[i], e);
            }
            let got = engine.hazard_cost();
            let fused = engine.fused();
            let mut max_err = 0.0f64;
            for i in 0..width * height {
                max_err = max_err.max((f64::from(got[i]) - expect[i]).abs());
                // No obstacles or events here: the fused map equals the hazard cost.
                prop_assert!((f64::from(fused[i]) - expect[i]).abs() <= 1e-5, "fused cell {} after {:?}", i, op);
            }
            prop_assert!(max_err <= 1e-5, "max abs error {} after {:?}", max_err, op);
        }
    }
}

#[test]
fn default_kernel_values_at_known_distances() {
    // One level-3 cell at the centre of a 0.05 m grid: cost at distance d is
    // exp(-d^2 / (2 * 0.25^2)), cut beyond 0.75 m (15 cells), inclusive.
    let geometry = GridGeometry::new(41, 41, 0.05, 0.0, 0.0);
    let mut engine = CostMapEngine::with_geometry(MapConfig::default(), geometry, None).unwrap();
    engine.set_hazard_cells(&[(20 * 41 + 20, 3, 0)]).unwrap();
    let at = |e: &CostMapEngine, dx: usize| e.hazard_cost()[20 * 41 + 20 + dx];
    assert_eq!(at(&engine, 0), 1.0);
    let expect = |d: f64| (-(d * d) / (2.0 * 0.0625f64)).exp();
    assert!((f64::from(at(&engine, 4)) - expect(0.2)).abs() < 1e-6);
    assert!((f64::from(at(&engine, 15)) - expect(0.75)).abs() < 1e-6);
    assert_eq!(at(&engine, 16), 0.0);
    // Level 1 at the same place: amplitude 1/3, sigma 0.15, cut beyond 0.45 m (9 cells).
    engine.set_hazard_cells(&[(20 * 41 + 20, 1, 0)]).unwrap();
    let expect1 = |d: f64| (-(d * d) / (2.0 * 0.0225f64)).exp() / 3.0;
    assert!((f64::from(at(&engine, 0)) - 1.0 / 3.0).abs() < 1e-6);
    assert!((f64::from(at(&engine, 9)) - expect1(0.45)).abs() < 1e-6);
    assert_eq!(at(&engine, 10), 0.0);
}

#[test]
fn fusion_takes_the_max_of_obstacle_hazard_and_experience() {
    let geometry = GridGeometry::new(60, 60, 0.05, 0.0, 0.0);
    let mut engine = CostMapEngine::with_geometry(MapConfig::default(), geometry, None).unwrap();
    engine.set_hazard_cells(&[(30 * 60 + 30, 2, 0)]).unwrap();
    let event = EventGaussian::isotropic(1.0, 1.5, 0.2, 0.8);
    engine.add_event(event).unwrap();
    for y in 0..60 {
        for x in 0..60 {
            let (wx, wy) = geometry.cell_center(x, y);
            let e = event.value_at(wx, wy, 3.0);
            let d = (((x as f64 - 30.0).powi(2) + (y as f64 - 30.0).powi(2)).sqrt()) * 0.05;
            let h = if d <= 0.6 + 1e-9 { (-(d * d) / (2.0 * 0.04)).exp() * 2.0 / 3.0 } else { 0.0 };
            let got = f64::from(engine.fused()[y * 60 + x]);
            assert!((got - e.max(h)).abs() < 1e-5, "cell {x},{y}: {got} vs {}", e.max(h));
        }
    }
    let (changed, recentered) = engine.take_changes();
    assert!(!recentered);
    // Changes are reported for the planning grid (fused cost with footprint dilation).
    let nonzero = engine.planning_cost().iter().filter(|&&v| v > 0.0).count();
    assert_eq!(changed.len(), nonzero, "every raised cell is reported once");
    assert!(engine.planning_cost().iter().zip(engine.fused()).all(|(p, f)| p >= f));
    assert!(engine.take_changes().0.is_empty());
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// The planning grid is max(fused, inflation) with inflation from the nearest
    /// obstacle: lethal within the inscribed radius, 0.99 exp(-k (d - r)) out to the
    /// inflation radius.
    #[test]
    fn planning_grid_inflates_obstacles_like_brute_force(
        width in 8usize..40,
        height in 8usize..40,
        obstacles in prop::collection::vec((0usize..40, 0usize..40), 0..12),
        inscribed in 0.0f64..0.3,
        extra in 0.0f64..0.4,
        k in 0.0f64..12.0,
    ) {
        let resolution = 0.05;
        let mut cells = vec![lac_edge::map::obstacle::PRIOR_FREE; width * height];
        for &(x, y) in &obstacles {
            cells[(y % height) * width + x % width] = lac_edge::map::obstacle::PRIOR_OCCUPIED;
        }
        let prior = lac_edge::map::PriorMap { width, height, resolution, origin: [0.0, 0.0, 0.0], cells: cells.clone() };
        let mut config = MapConfig::default();
        config.inflation.inscribed_radius_m = inscribed;
        config.inflation.inflation_radius_m = inscribed + extra;
        config.inflation.cost_scaling_factor = k;
        let geometry = GridGeometry::new(width, height, resolution, 0.0, 0.0);
        let engine = CostMapEngine::with_geometry(config, geometry, Some(prior)).unwrap();
        for y in 0..height {
            for x in 0..width {
                let mut best = f64::INFINITY;
                for oy in 0..height {
                    for ox in 0..width {
                        if cells[oy * width + ox] == lac_edge::map::obstacle::PRIOR_OCCUPIED {
                            let d = ((x as f64 - ox as f64).powi(2) + (y as f64 - oy as f64).powi(2)).sqrt() * resolution;
                            best = best.min(d);
                        }
                    }
                }
                let reach = (inscribed + extra).max(inscribed);
                let inflation = if best <= inscribed * (1.0 + 1e-9) {
                    1.0
                } else if best <= reach * (1.0 + 1e-9) {
                    0.99 * (-k * (best - inscribed)).exp()
                } else {
                    0.0
                };
                let got = f64::from(engine.planning_cost()[y * width + x]);
                let fused = f64::from(engine.fused()[y * width + x]);
                prop_assert!((got - inflation.max(fused)).abs() <= 1e-5, "cell {},{}: {} vs {}", x, y, got, inflation);
            }
        }
    }
}
