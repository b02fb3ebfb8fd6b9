//! Every command the controller emits stays inside the velocity box and within one
//! acceleration step of the previous command, for random configurations, robot states
//! (including measured velocities outside the box), cost grids and paths.

mod control_support;

use control_support::{World, boxed_velocity, limit_violation};
use lac_edge::control::{Command, MotionModel, Mppi, MppiConfig, RobotState};
use proptest::prelude::*;

fn config_strategy() -> impl Strategy<Value = MppiConfig> {
    (
        (any::<bool>(), 8usize..80, 4usize..40, 0.02f64..0.2, 0.01f64..1.0, 1usize..6),
        (-1.0f64..0.0, 0.05f64..2.0, 0.0f64..1.0, 0.0f64..3.0),
        (0.1f64..6.0, 0.1f64..6.0, 0.1f64..8.0),
        (0.0f64..0.8, 0.0f64..0.8, 0.0f64..1.5, 0.05f64..0.5, 1usize..3),
    )
        .prop_map(
            |(
                (holo, samples, steps, dt, temperature, hold),
                (vx_min, vx_max, vy_max, w_max),
                acc,
                noise,
            )| {
                let mut c = MppiConfig {
                    model: if holo { MotionModel::Holonomic } else { MotionModel::Unicycle },
                    samples,
                    steps,
                    dt,
                    temperature,
                    noise_hold_steps: hold.min(steps),
                    footprint_radius: noise.3,
                    threads: noise.4,
                    ..MppiConfig::default()
                };
                c.velocity.vx_min = vx_min;
                c.velocity.vx_max = vx_max;
                c.velocity.vy_max = vy_max;
                c.velocity.w_max = w_max;
                (c.accel.ax_max, c.accel.ay_max, c.accel.aw_max) = acc;
                (c.noise_std.v, c.noise_std.vy, c.noise_std.w) = (noise.0, noise.1, noise.2);
                c
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn commands_stay_within_velocity_and_acceleration_limits(
        cfg in config_strategy(),
        seed in any::<u64>(),
        (x, y, yaw) in (0.5f64..3.5, 0.5f64..3.5, -4.0f64..4.0),
        (v, vy, w) in (-3.0f64..3.0, -3.0f64..3.0, -5.0f64..5.0),
        blobs in prop::collection::vec((0.0f64..4.0, 0.0f64..4.0, 0.05f64..0.6, 0.1f64..1.0), 0..4),
        walls in prop::collection::vec((0.0f64..4.0, 0.0f64..4.0, 0.05f64..1.0, 0.05f64..1.0), 0..3),
        path in prop::collection::vec((0.0f64..4.0, 0.0f64..4.0), 0..6),
        (gx, gy, gyaw) in (0.0f64..4.0, 0.0f64..4.0, prop::option::of(-3.0f64..3.0)),
        calls in 1usize..6,
    ) {
        let mut world = World::open(4.0, 4.0, 0.1);
        for &(bx, by, s, p) in &blobs {
            world.blob(bx, by, s, p);
        }
        for &(wx, wy, ww, wh) in &walls {
            world.wall(wx, wy, wx + ww, wy + wh);
        }
        let mut mppi = Mppi::new(cfg.clone(), seed).unwrap();
        let grid = world.grid();
        let mut state = RobotState { x, y, yaw, v, vy, w };
        let mut previous: Command = boxed_velocity(&cfg, &state);
        for call in 0..calls {
            let out = mppi.compute(state, &grid, &path, (gx, gy, gyaw)).unwrap();
            if let Some(v) = limit_violation(&cfg, previous, out.cmd) {
                prop_assert!(false, "call {}: {}", call, v);
            }
            prop_assert_eq!(out.optimal_trajectory.len(), cfg.steps);
            prop_assert!(out.stats.effective_samples >= 1.0 - 1e-9);
            prop_assert!(out.stats.effective_samples <= cfg.samples as f64 + 1e-6);
            previous = out.cmd;
            state = control_support::integrate(state, out.cmd, cfg.dt);
        }
    }
}

#[test]
fn a_measured_velocity_far_outside_the_box_is_brought_back_one_step_at_a_time() {
    let world = World::open(4.0, 4.0, 0.05);
    let cfg = MppiConfig { samples: 64, ..MppiConfig::default() };
    let mut mppi = Mppi::new(cfg.clone(), 9).unwrap();
    let grid = world.grid();
    let state = RobotState { x: 2.0, y: 2.0, yaw: 0.0, v: 5.0, vy: 0.0, w: -9.0 };
    let out = mppi.compute(state, &grid, &[], (3.5, 2.0, None)).unwrap();
    // The reference is the box-clamped measurement (0.5, -1.9): one step away at most.
    assert!((out.cmd.v - 0.5).abs() <= cfg.accel.ax_max * cfg.dt + 1e-9, "{:?}", out.cmd);
    assert!((out.cmd.w + 1.9).abs() <= cfg.accel.aw_max * cfg.dt + 1e-9, "{:?}", out.cmd);
}
