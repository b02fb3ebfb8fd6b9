//! The controller's contract at its edges: typed errors for bad input, configuration
//! decoding (defaults, unknown fields, arbitrary documents never panic), determinism for a
//! seed whatever the thread count, and reset.

mod control_support;

use control_support::World;
use lac_edge::control::{ControlError, CostGridRef, Mppi, MppiConfig, RobotState};
use lac_edge::map::GridGeometry;
use proptest::prelude::*;

#[test]
fn bad_input_gives_typed_errors() {
    let world = World::open(2.0, 2.0, 0.1);
    let grid = world.grid();
    let mut mppi = Mppi::new(MppiConfig { samples: 16, ..MppiConfig::default() }, 0).unwrap();
    let ok = RobotState::new(1.0, 1.0, 0.0);
    let goal = (1.5, 1.0, None);

    let short = vec![0.0f32; 10];
    let err = CostGridRef::new(GridGeometry::new(4, 4, 0.1, 0.0, 0.0), &short).unwrap_err();
    assert!(matches!(err, ControlError::CostGridSize { expected: 16, actual: 10, .. }), "{err}");
    let cells = vec![0.0f32; 16];
    let err = CostGridRef::new(GridGeometry::new(4, 4, 0.0, 0.0, 0.0), &cells).unwrap_err();
    assert!(matches!(err, ControlError::CostGridGeometry(_)), "{err}");
    let err = CostGridRef::new(GridGeometry::new(4, 4, 0.1, f64::NAN, 0.0), &cells).unwrap_err();
    assert!(matches!(err, ControlError::CostGridGeometry(_)), "{err}");

    let err = mppi.compute(RobotState { w: f64::INFINITY, ..ok }, &grid, &[], goal).unwrap_err();
    assert_eq!(err, ControlError::NonFiniteState("w"));
    let err = mppi.compute(ok, &grid, &[(0.0, 0.0), (f64::NAN, 1.0)], goal).unwrap_err();
    assert!(matches!(err, ControlError::NonFinitePath { index: 1, .. }), "{err}");
    let err = mppi.compute(ok, &grid, &[], (1.0, 1.0, Some(f64::NAN))).unwrap_err();
    assert!(matches!(err, ControlError::NonFiniteGoal { .. }), "{err}");

    // A resolution so fine that the horizon window would need billions of cells.
    let huge = GridGeometry::new(1, 1, 1e-6, 0.0, 0.0);
    let one = [0.0f32];
    let tiny = CostGridRef::new(huge, &one).unwrap();
    let err = mppi.compute(RobotState::new(0.0, 0.0, 0.0), &tiny, &[], goal).unwrap_err();
    assert!(matches!(err, ControlError::CostGridGeometry(_)), "{err}");

    // Non-finite cells are unknown (lethal by default), never a panic.
    let mut nan_world = World::open(2.0, 2.0, 0.1);
    nan_world.cells.iter_mut().step_by(3).for_each(|c| *c = f32::NAN);
    let out = mppi.compute(ok, &nan_world.grid(), &[], goal).unwrap();
    assert!(out.cmd.v.is_finite() && out.cmd.w.is_finite());
}

#[test]
fn invalid_configs_name_the_field() {
    type Breaker = fn(&mut MppiConfig);
    let cases: [(&str, Breaker); 6] = [
        ("samples", |c| c.samples = 0),
        ("dt", |c| c.dt = -0.1),
        ("temperature", |c| c.temperature = 0.0),
        ("velocity.vx_min", |c| c.velocity.vx_min = 0.2),
        ("noise_hold_steps", |c| c.noise_hold_steps = 0),
        ("critics.hazard_power", |c| c.critics.hazard_power = f64::NAN),
    ];
    for (field, break_it) in cases {
        let mut c = MppiConfig::default();
        break_it(&mut c);
        match Mppi::new(c, 0) {
            Err(ControlError::InvalidConfig { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: expected an invalid-config error, got {other:?}"),
        }
    }
}

#[test]
fn config_decodes_with_defaults_and_rejects_unknown_fields() {
    let c: MppiConfig = toml::from_str("samples = 500\n[critics]\nhazard_weight = 12.5\n").unwrap();
    assert_eq!(c.samples, 500);
    assert_eq!(c.critics.hazard_weight, 12.5);
    assert_eq!(c.steps, 56);
    assert_eq!(c.critics.goal_weight, MppiConfig::default().critics.goal_weight);
    assert!(toml::from_str::<MppiConfig>("sampels = 500\n").is_err());
    let round: MppiConfig = serde_json::from_str(&serde_json::to_string(&c).unwrap()).unwrap();
    assert_eq!(round, c);
}

proptest! {
    #[test]
    fn arbitrary_config_documents_never_panic(
        samples in any::<i64>(), dt in any::<f64>(), hold in any::<u32>(), model in "[a-z]{0,10}",
        std_w in any::<f64>(), radius in any::<f64>(),
    ) {
        let doc = serde_json::json!({
            "samples": samples, "dt": dt, "noise_hold_steps": hold, "model": model,
            "noise_std": { "w": std_w }, "footprint_radius": radius, "threads": 1,
        });
        if let Ok(cfg) = serde_json::from_value::<MppiConfig>(doc) {
            let small = MppiConfig { samples: cfg.samples.min(64), steps: cfg.steps.min(16), ..cfg };
            if let Ok(mut m) = Mppi::new(small, 1) {
                let world = World::open(2.0, 2.0, 0.1);
                let r = m.compute(RobotState::new(1.0, 1.0, 0.0), &world.grid(), &[], (1.5, 1.0, None));
                prop_assert!(r.is_ok());
            }
        }
    }
}

fn scenario_outputs(threads: usize, seed: u64) -> Vec<lac_edge::control::ControlOutput> {
    let mut world = World::open(4.0, 4.0, 0.05);
    world.blob(2.6, 2.0, 0.3, 0.8);
    world.wall(3.2, 0.0, 3.3, 1.5);
    let cfg = MppiConfig { samples: 300, threads, ..MppiConfig::default() };
    let mut mppi = Mppi::new(cfg.clone(), seed).unwrap();
    let path: Vec<(f64, f64)> = (0..=30).map(|i| (0.5 + i as f64 * 0.1, 2.0)).collect();
    let mut state = RobotState::new(0.5, 2.0, 0.0);
    let grid = world.grid();
    (0..15)
        .map(|_| {
            let out = mppi.compute(state, &grid, &path, (3.6, 2.0, None)).unwrap();
            state = control_support::integrate(state, out.cmd, cfg.dt);
            out
        })
        .collect()
}

#[test]
fn same_seed_gives_identical_commands_on_any_thread_count() {
    let inline = scenario_outputs(1, 5);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(3).build().unwrap();
    let ambient = pool.install(|| scenario_outputs(0, 5));
    let dedicated = scenario_outputs(2, 5);
    assert_eq!(inline, ambient);
    assert_eq!(inline, dedicated);
    let other_seed = scenario_outputs(1, 6);
    assert_ne!(inline, other_seed);
}

#[test]
fn reset_forgets_the_warm_start_and_previous_command() {
    let world = World::open(4.0, 4.0, 0.05);
    let grid = world.grid();
    let cfg = MppiConfig { samples: 200, threads: 1, ..MppiConfig::default() };
    let mut a = Mppi::new(cfg.clone(), 11).unwrap();
    let state = RobotState::new(1.0, 2.0, 0.0);
    let first = a.compute(state, &grid, &[], (3.0, 2.0, None)).unwrap();
    let _ = a.compute(state, &grid, &[], (3.0, 2.0, None)).unwrap();
    assert!(a.previous_command().is_some());
    a.reset();
    assert!(a.previous_command().is_none());
    let again = a.compute(state, &grid, &[], (3.0, 2.0, None)).unwrap();
    assert_eq!(first, again);
}
