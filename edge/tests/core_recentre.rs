//! The core across rolling-window recentres: the frame that moves the map's window and the
//! next one, which shifts the planner's search, drive on the last path; the frame after
//! plans exactly what a planner started from scratch on the moved window plans (or, when
//! its expansion budget runs out, drives on the last path until a later frame does).

use lac_edge::core::{Counter, EdgeCore, PlanState};
use lac_edge::map::{CostMapEngine, GridGeometry};
use lac_edge::plan::{DStarLite, PlanOutcome, PlannerConfig, nearest_cell_below};
use lac_shared::Pose3;

mod node_support;

const SIZE: usize = 160;
const RESOLUTION: f64 = 0.05;

/// The least cost from `pose` to `goal` on the core's current map, from a planner started
/// from scratch with no expansion budget, between the cells the core snaps them to (the
/// nearest known cell below the lethal cost, within 20 cells).
fn from_scratch(
    core: &EdgeCore,
    planner: PlannerConfig,
    pose: (f64, f64),
    goal: (f64, f64),
) -> f64 {
    let map = core.map().expect("the core has a map");
    let g = *map.geometry();
    let costs = map.planning_cost();
    let cell = |(x, y): (f64, f64)| {
        let inside = g.world_to_cell(x, y).expect("inside the window");
        nearest_cell_below(&g, costs, inside, planner.lethal_cost, 20).expect("a free cell")
    };
    let config = PlannerConfig { max_expansions: None, ..planner };
    let mut fresh = DStarLite::new(g, costs, cell(pose), cell(goal), config).expect("a valid grid");
    match fresh.compute() {
        PlanOutcome::Found { cost, .. } => cost,
        other => panic!("no path from scratch: {other:?}"),
    }
}

#[test]
fn a_recentre_spreads_over_two_frames_on_the_last_path_and_the_next_plans_as_from_scratch() {
    let config = node_support::rolling_window_config(SIZE, 0.6, (64, 10));
    let planner_config = config.planner;
    let start = (0.0, 0.0);
    let goal = (3.5, 0.4);
    // Two level-3 hazards across the straight line, so the route bends around them.
    let geometry = GridGeometry::centered(SIZE, SIZE, RESOLUTION, start.0, start.1);
    let engine = CostMapEngine::with_geometry(config.map.clone(), geometry, None).unwrap();
    let discs = [(1.6, 0.1, 0.35), (2.6, 0.5, 0.35)];
    let mut core = node_support::core_with_hazard_discs(config, engine, &discs, goal);

    let mut previous: Option<(f64, Vec<(f64, f64)>)> = None;
    let mut origin = (geometry.origin_x, geometry.origin_y);
    let (mut recentres, mut checked_after) = (0, 0);
    // Frames since the window last moved; `None` before it first does.
    let mut since_move: Option<u32> = None;
    let mut check_pending = false;
    for seq in 0..50u64 {
        let t = seq as f64 * 0.1;
        // The robot drives straight at 0.05 m per frame, past the recentre distance.
        let pose = (start.0 + 0.05 * seq as f64, start.1 + 0.004 * seq as f64);
        let mut frame = node_support::frame_with_labels("go1", seq, t, None);
        frame.header.base_in_world = Pose3::from_xyz_yaw(pose.0, pose.1, 0.0, 0.0);
        let deferred_before = core.counter(Counter::PlanDeferred);
        let incomplete_before = core.counter(Counter::PlanIncomplete);
        let out = core.on_frame(&frame, t).unwrap();
        let PlanState::Following { cost, path } = out.plan else {
            panic!("frame {seq}: no plan: {:?}", out.plan);
        };
        let g = *core.map().unwrap().geometry();
        let moved = (g.origin_x, g.origin_y) != origin;
        origin = (g.origin_x, g.origin_y);
        let deferred = core.counter(Counter::PlanDeferred) - deferred_before;
        let incomplete = core.counter(Counter::PlanIncomplete) - incomplete_before;
        since_move = if moved { Some(0) } else { since_move.map(|n| n + 1) };
        let assert_last_plan = || {
            let (last_cost, last_path) = previous.as_ref().expect("a plan before this frame");
            assert_eq!((cost, &path), (*last_cost, last_path), "frame {seq}: not the last path");
        };
        if since_move.is_some_and(|n| n <= 1) {
            // The window moved in this frame (0) or the last one (1, the planner's shift).
            recentres += usize::from(moved);
            check_pending = true;
            assert_eq!(deferred, 1, "frame {seq}: {since_move:?} after a move; the plan waits");
            assert_last_plan();
        } else if incomplete == 1 {
            assert_last_plan();
        } else {
            assert_eq!((deferred, incomplete), (0, 0), "frame {seq}: a plan step that waited");
            let expected = from_scratch(&core, planner_config, pose, goal);
            assert!(
                (cost - expected).abs() <= 1e-9 * expected,
                "frame {seq}: planned {cost}, from scratch {expected}"
            );
            checked_after += usize::from(std::mem::take(&mut check_pending));
        }
        previous = Some((cost, path));
    }
    assert!(recentres >= 2, "the drive recentred {recentres} times");
    // Each recentre is followed by a checked frame, but one too close to the drive's end.
    let pending = usize::from(check_pending);
    assert_eq!(checked_after + pending, recentres, "a recentre without a checked frame after");
    assert!(checked_after >= 2, "{checked_after} recentres were checked");
}
