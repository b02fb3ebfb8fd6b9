//! The edge core uses the reach a hazard report gives (`reach_m`): with
//! `[map.gaussian] reach = "on"` the hazard cost after the report is, cell by cell, the
//! brute-force max over every hazard cell of the Gaussian of the distance beyond its
//! reach (the reported one for its label, else its cluster's extent); with reach off a
//! reported reach changes nothing.

use lac_edge::core::{Counter, EdgeConfig, EdgeCore};
use lac_edge::map::{
    CostMapEngine, GridGeometry, MapConfig, PropagationAlgorithm, ReachMode, SigmaMethod,
};
use lac_edge::perceive::LabelImageSegmenter;
use lac_shared::{Hazard, HazardReport};
use proptest::prelude::*;

const SIGMAS: [f64; 3] = [0.15, 0.20, 0.25];
const RES: f64 = 0.05;
const W: usize = 60;
const H: usize = 50;
const MAX_REACH_M: f64 = 1.5;

fn config(reach: ReachMode) -> EdgeConfig {
    let mut map = MapConfig::default();
    map.gaussian.sigma = SigmaMethod::Fixed { sigmas_m: SIGMAS };
    map.gaussian.algorithm = PropagationAlgorithm::Auto;
    map.gaussian.reach = reach;
    map.gaussian.max_reach_m = MAX_REACH_M;
    map.inflation.enabled = false;
    let mut config = EdgeConfig { map, ..EdgeConfig::default() };
    config.keyframe.enabled = false;
    config
}

/// One hazard object: its label, anxiety and cells (x, y).
struct Object {
    label: &'static str,
    anxiety: u8,
    cells: Vec<(usize, usize)>,
}

/// A door leaf along a wall and a chair's square seat, apart from each other.
fn scene(door_len: usize, chair_side: usize) -> Vec<Object> {
    vec![
        Object {
            label: "closed door",
            anxiety: 2,
            cells: (0..door_len).flat_map(|dx| (0..2).map(move |dy| (10 + dx, 5 + dy))).collect(),
        },
        Object {
            label: "chair",
            anxiety: 3,
            cells: (0..chair_side)
                .flat_map(|dx| (0..chair_side).map(move |dy| (40 + dx, 30 + dy)))
                .collect(),
        },
    ]
}

/// A core whose map holds `objects`, placed before any report.
fn core_with(reach: ReachMode, objects: &[Object]) -> EdgeCore {
    let config = config(reach);
    let geometry = GridGeometry::new(W, H, RES, 0.0, 0.0);
    let mut engine = CostMapEngine::with_geometry(config.map.clone(), geometry, None).unwrap();
    for o in objects {
        let id = engine.labels_mut().intern(o.label);
        let batch: Vec<_> = o.cells.iter().map(|&(x, y)| (y * W + x, o.anxiety, id)).collect();
        engine.set_hazard_cells(&batch).unwrap();
    }
    let mut core = EdgeCore::new(config, Box::new(LabelImageSegmenter::new())).unwrap();
    core.install_map(engine);
    core
}

fn report(seq: u64, hazards: &[(&str, u8, Option<f32>)]) -> HazardReport {
    HazardReport {
        robot_id: "go1".into(),
        keyframe_seq: seq,
        hazards: hazards
            .iter()
            .map(|&(label, anxiety, reach_m)| Hazard { reach_m, ..Hazard::new(label, anxiety, "") })
            .collect(),
        ..Default::default()
    }
}

/// Reach in metres of one object: the reported one rounded to whole cells and cut at the
/// maximum, else the largest distance between two of its cell centres plus one cell.
fn brute_reach(object: &Object, reported: Option<f32>) -> f64 {
    let metres = match reported {
        Some(r) => f64::from(r),
        None => {
            let mut d2 = 0usize;
            for a in &object.cells {
                for b in &object.cells {
                    d2 = d2.max(a.0.abs_diff(b.0).pow(2) + a.1.abs_diff(b.1).pow(2));
                }
            }
            ((d2 as f64).sqrt() + 1.0) * RES
        }
    };
    (metres / RES).round().min((MAX_REACH_M / RES).round()) * RES
}

/// Every cell's cost: the max over every object cell of `(a/3) exp(-d^2 / 2 sigma^2)`,
/// `d` the distance beyond the object's reach, cut at 3 sigma.
fn brute_cost(objects: &[Object], reaches: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0f64; W * H];
    for (o, &reach) in objects.iter().zip(reaches) {
        let s = SIGMAS[usize::from(o.anxiety) - 1];
        for &(hx, hy) in &o.cells {
            for y in 0..H {
                for x in 0..W {
                    let dist =
                        ((x.abs_diff(hx).pow(2) + y.abs_diff(hy).pow(2)) as f64).sqrt() * RES;
                    let d = (dist - reach).max(0.0);
                    if d <= 3.0 * s * (1.0 + 1e-9) {
                        let v = f64::from(o.anxiety) / 3.0 * (-(d * d) / (2.0 * s * s)).exp();
                        out[y * W + x] = out[y * W + x].max(v);
                    }
                }
            }
        }
    }
    out
}

fn assert_cost(core: &EdgeCore, expect: &[f64], what: &str) -> Result<(), TestCaseError> {
    let got = core.map().unwrap().hazard_cost();
    for i in 0..W * H {
        prop_assert!(
            (f64::from(got[i]) - expect[i]).abs() <= 1e-5,
            "{what}: cell {},{}: {} vs {}",
            i % W,
            i / W,
            got[i],
            expect[i]
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Reports with and without reaches, in sequence: after each, the cost is the brute
    /// force of the reach the latest report gave each label (or its extent).
    #[test]
    fn reported_reach_shapes_the_cost_as_brute_force_predicts(
        door_len in 4usize..18,
        chair_side in 2usize..10,
        reaches in prop::collection::vec(
            (proptest::option::of(0.0f32..=2.0), proptest::option::of(0.0f32..=2.0)),
            1..4,
        ),
    ) {
        let objects = scene(door_len, chair_side);
        let mut core = core_with(ReachMode::On, &objects);
        let extents: Vec<f64> = objects.iter().map(|o| brute_reach(o, None)).collect();
        assert_cost(&core, &brute_cost(&objects, &extents), "before any report")?;
        for (seq, &(door, chair)) in reaches.iter().enumerate() {
            core.on_report(report(seq as u64, &[("closed door", 2, door), ("chair", 3, chair)]), 0.0)
                .unwrap();
            let expected = [brute_reach(&objects[0], door), brute_reach(&objects[1], chair)];
            assert_cost(&core, &brute_cost(&objects, &expected), &format!("report {seq}"))?;
        }
    }
}

#[test]
fn a_reach_beyond_the_extent_widens_the_full_cost_disc() {
    // A 0.5 m chair seat reaches its extent (about 0.69 m) without a report; a reported
    // 1.0 m roll puts full cost 1.0 m out from every seat cell.
    let objects = scene(16, 10);
    let mut core = core_with(ReachMode::On, &objects);
    // West of the seat's west edge (x = 40), `dx` cells out.
    let seat_edge = (40usize, 34usize);
    let probe = |core: &EdgeCore, dx: usize| {
        core.map().unwrap().hazard_cost()[seat_edge.1 * W + seat_edge.0 - dx]
    };
    assert!(probe(&core, 18) < 1.0, "beyond the extent, before the report");
    core.on_report(report(1, &[("chair", 3, Some(1.0))]), 0.0).unwrap();
    assert_eq!(probe(&core, 18), 1.0, "0.9 m out, inside the reported roll");
    assert_eq!(probe(&core, 20), 1.0, "1.0 m out");
    assert!(probe(&core, 21) < 1.0, "beyond the roll the Gaussian falls off");
}

#[test]
fn a_report_before_the_map_exists_is_applied_when_it_is_installed() {
    let objects = scene(16, 6);
    let config = config(ReachMode::On);
    let mut core = EdgeCore::new(config.clone(), Box::new(LabelImageSegmenter::new())).unwrap();
    core.on_report(report(1, &[("closed door", 2, Some(1.2)), ("chair", 3, None)]), 0.0).unwrap();
    let geometry = GridGeometry::new(W, H, RES, 0.0, 0.0);
    let mut engine = CostMapEngine::with_geometry(config.map, geometry, None).unwrap();
    for o in &objects {
        let id = engine.labels_mut().intern(o.label);
        let batch: Vec<_> = o.cells.iter().map(|&(x, y)| (y * W + x, o.anxiety, id)).collect();
        engine.set_hazard_cells(&batch).unwrap();
    }
    core.install_map(engine);
    let expected = [brute_reach(&objects[0], Some(1.2)), brute_reach(&objects[1], None)];
    assert_cost(&core, &brute_cost(&objects, &expected), "installed after the report").unwrap();
}

#[test]
fn with_reach_off_a_reported_reach_changes_nothing() {
    let objects = scene(16, 6);
    let mut core = core_with(ReachMode::Off, &objects);
    core.on_report(report(1, &[("closed door", 2, Some(1.2)), ("chair", 3, Some(1.0))]), 0.0)
        .unwrap();
    assert_cost(&core, &brute_cost(&objects, &[0.0, 0.0]), "the paper's formula").unwrap();
}

#[test]
fn a_reach_outside_the_contract_is_rejected_and_counted() {
    let objects = scene(16, 6);
    let mut core = core_with(ReachMode::On, &objects);
    let before = core.map().unwrap().hazard_cost().to_vec();
    let err = core.on_report(report(1, &[("closed door", 2, Some(7.5))]), 0.0).unwrap_err();
    assert!(err.to_string().contains("hazards[0].reach_m"), "{err}");
    assert!(err.to_string().contains("closed door"), "{err}");
    assert_eq!(core.map().unwrap().hazard_cost(), &before[..]);
    assert_eq!(core.counter(Counter::ReportsRejected), 1);
}
