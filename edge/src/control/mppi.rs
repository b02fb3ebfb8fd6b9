//! The MPPI controller: warm-started nominal sequence, parallel sampled rollouts scored by
//! the critics, softmax weighting (shifted by the minimum cost) into the next optimal
//! sequence, and a command that never leaves the velocity and acceleration limits.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::config::MppiConfig;
use super::critics::{CriticCosts, FieldWeights, evaluate_sequence};
use super::error::ControlError;
use super::fields::{CostGridRef, CriticFields, FieldParams, PathSeeder};
use super::model::{ChannelBounds, Command, Pose, RobotState, clamp_to_box, limit_command};
use super::noise::{CHUNK_SAMPLES, NoiseKey, chunk_key};
use super::path::{project, rasterize, validate_path};
use super::rollout::{RolloutKernel, RolloutPlan, fused_chunk};
use super::rollout_scalar;

/// Softmax weights (best sample = 1) below this are left out of the weighted average.
const NEGLIGIBLE_WEIGHT: f32 = 1e-6;

/// Largest |w * dt| for which rollouts use the small-angle rotation instead of `sin_cos`.
const SMALL_ANGLE: f64 = 0.35;

/// One parallel work item: chunk index, its controls, costs and collision counts.
type ChunkWork<'a> = (usize, ((&'a mut [f32], &'a mut [f32]), &'a mut [u32]));

/// Summary of the sampled costs of one call.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct CostStats {
    pub samples: usize,
    pub min: f64,
    pub mean: f64,
    pub max: f64,
    /// Kish's effective sample size of the softmax weights, in [1, samples].
    pub effective_samples: f64,
    /// Samples none of whose points collide.
    pub collision_free_samples: usize,
    /// The critics on the optimal sequence.
    pub optimal: CriticCosts,
}

/// Result of one control call.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControlOutput {
    /// The velocity command to send now (within every limit).
    pub cmd: Command,
    /// World poses predicted by the optimal sequence, one per step (`steps` entries).
    pub optimal_trajectory: Vec<Pose>,
    pub stats: CostStats,
}

/// Which critics a call uses (they depend on the distance to the goal).
#[derive(Debug, Clone, Copy, PartialEq)]
struct ActiveCritics {
    path_align: bool,
    path_follow: bool,
    goal: bool,
    heading: bool,
}

/// An MPPI controller with its warm-start state and reused buffers.
pub struct Mppi {
    config: MppiConfig,
    seed: u64,
    iteration: u64,
    channels: usize,
    nominal: Vec<[f32; 3]>,
    optimal: Vec<[f32; 3]>,
    previous: Option<Command>,
    controls: Vec<f32>,
    costs: Vec<f32>,
    collisions: Vec<u32>,
    weights: Vec<f32>,
    average: Vec<f32>,
    trajectory: Vec<(f32, f32, f32)>,
    fields: CriticFields,
    pool: Option<rayon::ThreadPool>,
    kernel: RolloutKernel,
}

impl std::fmt::Debug for Mppi {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Mppi")
            .field("config", &self.config)
            .field("seed", &self.seed)
            .field("iteration", &self.iteration)
            .field("previous", &self.previous)
            .field("kernel", &self.kernel)
            .finish_non_exhaustive()
    }
}

impl Mppi {
    /// Validates `config` and allocates every buffer once.
    pub fn new(config: MppiConfig, seed: u64) -> Result<Self, ControlError> {
        config.validate()?;
        let pool = if config.threads > 1 {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(config.threads)
                .thread_name(|i| format!("mppi-{i}"))
                .build()
                .map_err(|e| ControlError::ThreadPool {
                    threads: config.threads,
                    message: e.to_string(),
                })?;
            Some(pool)
        } else {
            None
        };
        let channels = if config.model.is_holonomic() { 3 } else { 2 };
        let (k, t) = (config.samples, config.steps);
        Ok(Self {
            seed,
            iteration: 0,
            channels,
            nominal: vec![[0.0; 3]; t],
            optimal: vec![[0.0; 3]; t],
            previous: None,
            controls: vec![0.0; k * t * channels],
            costs: vec![0.0; k],
            collisions: vec![0; k],
            weights: vec![0.0; k],
            average: vec![0.0; t * channels],
            trajectory: Vec::with_capacity(t),
            fields: CriticFields::default(),
            pool,
            kernel: RolloutKernel::default(),
            config,
        })
    }

    pub fn config(&self) -> &MppiConfig {
        &self.config
    }

    /// Forgets the warm start and the previous command (e.g. after a new goal or a stop):
    /// the next call starts from the measured velocity and a zero nominal sequence.
    pub fn reset(&mut self) {
        self.nominal.iter_mut().for_each(|u| *u = [0.0; 3]);
        self.previous = None;
        self.iteration = 0;
    }

    /// Chooses the rollout implementation (the results are the same bits either way).
    pub fn set_rollout_kernel(&mut self, kernel: RolloutKernel) {
        self.kernel = kernel;
    }

    pub fn rollout_kernel(&self) -> RolloutKernel {
        self.kernel
    }

    /// The command the next call's limits are measured from.
    pub fn previous_command(&self) -> Option<Command> {
        self.previous
    }

    /// One control iteration, to be called every `dt` seconds.
    ///
    /// `path` is the reference path in world coordinates (may be empty: the goal critic
    /// then drives alone); `goal` is `(x, y, optional yaw)`.
    pub fn compute(
        &mut self,
        state: RobotState,
        cost: &CostGridRef<'_>,
        path: &[(f64, f64)],
        goal: (f64, f64, Option<f64>),
    ) -> Result<ControlOutput, ControlError> {
        validate_state(&state)?;
        validate_path(path)?;
        if !(goal.0.is_finite() && goal.1.is_finite() && goal.2.is_none_or(f64::is_finite)) {
            return Err(ControlError::NonFiniteGoal { x: goal.0, y: goal.1, yaw: goal.2 });
        }
        let cfg = &self.config;
        let cr = &cfg.critics;
        let previous = self.previous.unwrap_or_else(|| {
            clamp_to_box(Command { v: state.v, vy: state.vy, w: state.w }, cfg.model, &cfg.velocity)
        });

        // Which critics are on.
        let robot = (state.x, state.y);
        let to_goal = (goal.0 - state.x).hypot(goal.1 - state.y);
        let lookahead =
            cr.path_lookahead.unwrap_or(cfg.velocity.vx_max * cfg.dt * cfg.steps as f64);
        let projection = project(path, robot, lookahead);
        let active = ActiveCritics {
            path_align: projection.is_some()
                && to_goal > cr.path_align_off_distance
                && cr.path_align_weight > 0.0,
            path_follow: projection.is_some() && to_goal > cr.goal_activation_distance,
            goal: projection.is_none() || to_goal <= cr.goal_activation_distance,
            heading: goal.2.is_some() && to_goal <= cr.goal_heading_activation_distance,
        };

        // Fields on the window around the robot.
        let per_step = 1.0 / cfg.steps as f64;
        let weights = FieldWeights {
            hazard: (cr.hazard_weight * per_step) as f32,
            path: if active.path_align { (cr.path_align_weight * per_step) as f32 } else { 0.0 },
            clearance: (cr.clearance_weight * per_step) as f32,
        };
        let params = FieldParams {
            reach: cfg.reach(),
            footprint_radius: cfg.footprint_radius,
            lethal_cost: cfg.lethal_cost as f32,
            unknown_cost: cfg.unknown_cost as f32,
            clearance_distance: cr.clearance_distance,
            path_distance_cap: cr.path_distance_cap,
            path_hazard_threshold: cr.path_hazard_threshold as f32,
            path_blocked_ratio: cr.path_blocked_ratio,
            hazard_weight: weights.hazard,
            hazard_power: cr.hazard_power as f32,
            path_weight: weights.path,
            clearance_weight: weights.clearance,
        };
        let seed_step = cost.geometry().resolution * 0.5;
        let seeder = |bounds: [f64; 4], mark: &mut dyn FnMut(f64, f64, f64)| {
            if let Some(p) = projection {
                rasterize(path, p.segment, p.point, bounds, seed_step, &mut *mark);
            }
        };
        let seeder_ref: Option<PathSeeder<'_>> =
            if active.path_align || active.path_follow { Some(&seeder) } else { None };
        self.fields.build(cost, robot, &params, seeder_ref)?;
        let weights = FieldWeights {
            path: if self.fields.path_align_active { weights.path } else { 0.0 },
            ..weights
        };

        // The rollout plan.
        let bounds = ChannelBounds::new(cfg.model, &cfg.velocity, &cfg.accel, cfg.dt);
        let sd = [
            cfg.noise_std.v as f32,
            if self.channels == 3 { cfg.noise_std.vy as f32 } else { 0.0 },
            cfg.noise_std.w as f32,
        ];
        let gamma_scale =
            sd.map(|s| if s > 0.0 { (cfg.gamma / f64::from(s * s)) as f32 } else { 0.0 });
        let (inv_res, off_u, off_v) = self.fields.offsets(robot);
        let plan = RolloutPlan {
            steps: cfg.steps,
            holonomic: self.channels == 3,
            dt: cfg.dt as f32,
            bounds,
            noise_std: sd,
            noise_hold: cfg.noise_hold_steps.max(1),
            gamma_scale,
            nominal: &self.nominal,
            previous: [previous.v as f32, previous.vy as f32, previous.w as f32],
            yaw0: wrap(state.yaw) as f32,
            exact_trig: cfg.velocity.w_max * cfg.dt > SMALL_ANGLE,
            inv_res,
            off_u,
            off_v,
            goal: ((goal.0 - state.x) as f32, (goal.1 - state.y) as f32),
            goal_weight: if active.goal { (cr.goal_weight * per_step) as f32 } else { 0.0 },
            goal_yaw: goal.2.map_or(0.0, |g| wrap(g) as f32),
            heading_weight: if active.heading {
                (cr.goal_heading_weight * per_step) as f32
            } else {
                0.0
            },
            progress_cap: lookahead as f32,
            follow_weight: if active.path_follow { cr.path_follow_weight as f32 } else { 0.0 },
            smooth_weight: (cr.smoothness_weight * per_step) as f32,
            inv_step: bounds.step.map(|s| 1.0 / s),
            forward_weight: (cr.prefer_forward_weight * per_step) as f32,
            collision_cost: cr.collision_cost as f32,
        };

        // Rollouts, one seeded noise stream per chunk of samples.
        let per_sample = cfg.steps * self.channels;
        let (seed, iteration) = (self.seed, self.iteration);
        let fields = &self.fields;
        let kernel = self.kernel;
        let work = |(chunk, ((controls, costs), hits)): ChunkWork<'_>| {
            let key = chunk_key(seed, iteration, chunk as u64);
            rollout_chunk(kernel, &plan, fields, key, controls, costs, hits);
        };
        if cfg.threads == 1 {
            let controls = self.controls.chunks_mut(CHUNK_SAMPLES * per_sample);
            let costs = self.costs.chunks_mut(CHUNK_SAMPLES);
            let hits = self.collisions.chunks_mut(CHUNK_SAMPLES);
            controls.zip(costs).zip(hits).enumerate().for_each(work);
        } else {
            let mut run = || {
                self.controls
                    .par_chunks_mut(CHUNK_SAMPLES * per_sample)
                    .zip(self.costs.par_chunks_mut(CHUNK_SAMPLES))
                    .zip(self.collisions.par_chunks_mut(CHUNK_SAMPLES))
                    .enumerate()
                    .for_each(work)
            };
            match &self.pool {
                Some(pool) => pool.install(run),
                None => run(),
            }
        }

        // Softmax over costs, shifted by the minimum so the best sample has weight 1.
        let (mut min, mut max, mut sum) = (f32::INFINITY, f32::NEG_INFINITY, 0.0f64);
        for &c in &self.costs {
            min = min.min(c);
            max = max.max(c);
            sum += f64::from(c);
        }
        // Samples whose weight is below `NEGLIGIBLE_WEIGHT` (relative to the best, which has
        // weight 1) are left out of the average: together they weigh less than K x 1e-6 of
        // it, and the result stays a convex combination of feasible sequences.
        let inv_temp = (1.0 / cfg.temperature) as f32;
        let (mut wsum, mut wsq, mut kept) = (0.0f64, 0.0f64, 0.0f64);
        for (w, &c) in self.weights.iter_mut().zip(&self.costs) {
            *w = (-(c - min) * inv_temp).exp();
            wsum += f64::from(*w);
            wsq += f64::from(*w) * f64::from(*w);
            if *w >= NEGLIGIBLE_WEIGHT {
                kept += f64::from(*w);
            }
        }
        let norm = (1.0 / kept) as f32;
        self.average.fill(0.0);
        for (w, seq) in self.weights.iter().zip(self.controls.chunks_exact(per_sample)) {
            if *w >= NEGLIGIBLE_WEIGHT {
                let w = *w * norm;
                for (a, &u) in self.average.iter_mut().zip(seq) {
                    *a += w * u;
                }
            }
        }
        for (t, o) in self.optimal.iter_mut().enumerate() {
            let a = &self.average[t * self.channels..(t + 1) * self.channels];
            *o = if self.channels == 3 { [a[0], a[1], a[2]] } else { [a[0], 0.0, a[1]] };
        }

        // The command: first optimal control, limited again in f64 against the previous one.
        let first = self.optimal[0];
        let cmd = limit_command(
            Command { v: f64::from(first[0]), vy: f64::from(first[1]), w: f64::from(first[2]) },
            previous,
            cfg.model,
            &cfg.velocity,
            &cfg.accel,
            cfg.dt,
        );
        let breakdown =
            evaluate_sequence(&plan, fields, weights, &self.optimal, &mut self.trajectory);
        let optimal_trajectory = self
            .trajectory
            .iter()
            .map(|&(x, y, yaw)| Pose {
                x: state.x + f64::from(x),
                y: state.y + f64::from(y),
                yaw: f64::from(yaw),
            })
            .collect();
        let stats = CostStats {
            samples: cfg.samples,
            min: f64::from(min),
            mean: sum / cfg.samples as f64,
            max: f64::from(max),
            effective_samples: wsum * wsum / wsq,
            collision_free_samples: self.collisions.iter().filter(|&&h| h == 0).count(),
            optimal: breakdown,
        };

        // Warm start for the next call: shift by one step, repeat the last control.
        let t = self.nominal.len();
        self.nominal[..t - 1].copy_from_slice(&self.optimal[1..]);
        self.nominal[t - 1] = self.optimal[t - 1];
        self.previous = Some(cmd);
        self.iteration += 1;
        tracing::trace!(
            iteration = self.iteration,
            v = cmd.v,
            vy = cmd.vy,
            w = cmd.w,
            min_cost = stats.min,
            effective_samples = stats.effective_samples,
            collision_free = stats.collision_free_samples,
            path_align = self.fields.path_align_active,
            "mppi step"
        );
        Ok(ControlOutput { cmd, optimal_trajectory, stats })
    }
}

fn validate_state(s: &RobotState) -> Result<(), ControlError> {
    for (name, v) in [("x", s.x), ("y", s.y), ("yaw", s.yaw), ("v", s.v), ("vy", s.vy), ("w", s.w)]
    {
        if !v.is_finite() {
            return Err(ControlError::NonFiniteState(name));
        }
    }
    Ok(())
}

fn wrap(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    (a + PI).rem_euclid(TAU) - PI
}

/// Samples, bounds and scores every sample of one chunk with `kernel`. `controls` holds
/// `costs.len()` sequences of `steps x channels` values; `collisions` gets the
/// colliding-point count.
fn rollout_chunk(
    kernel: RolloutKernel,
    plan: &RolloutPlan<'_>,
    fields: &CriticFields,
    key: NoiseKey,
    controls: &mut [f32],
    costs: &mut [f32],
    collisions: &mut [u32],
) {
    match kernel {
        RolloutKernel::Fused => fused_chunk(plan, fields, key, controls, costs, collisions),
        RolloutKernel::Scalar => {
            rollout_scalar::rollout_chunk(plan, fields, key, controls, costs, collisions)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::config::NoiseStd;
    use crate::map::GridGeometry;

    /// With one noiseless sample the hot loop scores exactly the optimal sequence, so its
    /// fused cost must equal the sum of the separately computed critic terms.
    #[test]
    fn fused_rollout_cost_matches_the_critic_breakdown() {
        let g = GridGeometry::new(80, 60, 0.05, 0.0, 0.0);
        let mut cells = vec![0.0f32; g.len()];
        for y in 0..g.height {
            for x in 0..g.width {
                let (wx, wy) = g.cell_center(x, y);
                let d2 = (wx - 2.3).powi(2) + (wy - 1.6).powi(2);
                cells[g.index(x, y)] = (0.8 * (-d2 / 0.1).exp()) as f32;
                if (3.2..3.3).contains(&wx) && wy < 1.0 {
                    cells[g.index(x, y)] = 1.0;
                }
            }
        }
        let grid = CostGridRef::new(g, &cells).unwrap();
        let path: Vec<(f64, f64)> = (0..=25).map(|i| (1.0 + i as f64 * 0.1, 1.5)).collect();
        for (model, goal) in [
            (crate::control::MotionModel::Unicycle, (3.5, 1.5, None)),
            (crate::control::MotionModel::Holonomic, (1.9, 1.6, Some(1.0))),
        ] {
            let cfg = MppiConfig {
                model,
                samples: 1,
                threads: 1,
                noise_std: NoiseStd { v: 0.0, vy: 0.0, w: 0.0 },
                ..MppiConfig::default()
            };
            let mut m = Mppi::new(cfg, 0).unwrap();
            let mut state = RobotState { x: 1.2, y: 1.3, yaw: 0.3, v: 0.2, vy: 0.0, w: 0.1 };
            for _ in 0..5 {
                let out = m.compute(state, &grid, &path, goal).unwrap();
                let fused = out.stats.min;
                let parts = out.stats.optimal.total;
                assert!(
                    (fused - parts).abs() <= 1e-3 * (1.0 + parts.abs()),
                    "{model:?}: {fused} vs {parts}"
                );
                state.x += out.cmd.v * 0.05;
                state.v = out.cmd.v;
            }
        }
    }
}
