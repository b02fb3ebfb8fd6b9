//! MPPI configuration with Nav2-like defaults: sampling (samples, steps, dt, noise,
//! temperature, gamma), limits, footprint, cost-grid semantics and critic weights.

use serde::{Deserialize, Serialize};

use super::error::ControlError;
use super::model::{AccelLimits, MotionModel, VelocityLimits};

/// Standard deviation of the Gaussian noise added to each control channel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NoiseStd {
    pub v: f64,
    pub vy: f64,
    pub w: f64,
}

impl Default for NoiseStd {
    fn default() -> Self {
        Self { v: 0.2, vy: 0.2, w: 0.4 }
    }
}

/// Weights and parameters of the critics. Every cost term is an average over the
/// rollout's points (or a terminal value), so weights are comparable across horizons.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CriticConfig {
    /// Mean distance (m) of rollout points to the reference path.
    pub path_align_weight: f64,
    /// Path distances are capped here (m); beyond it only `path_follow` pulls.
    pub path_distance_cap: f64,
    /// Path cells whose cost is above this (the path crosses a hazard) are no targets for
    /// alignment or progress, so the hazard critic chooses the way around. Path cells where
    /// the footprint would touch a lethal cell (a path hugging a wall or cutting a corner,
    /// as a planner without inflation gives) are pushed out along the distance gradient to
    /// half the clearance distance beyond the footprint, and dropped where that fails.
    pub path_hazard_threshold: f64,
    /// Path alignment is switched off for the call when more than this fraction of the
    /// path's cells in the window are blocked that way (Nav2's `max_path_occupancy_ratio`),
    /// leaving path following, hazard and collision critics to find the way around.
    pub path_blocked_ratio: f64,
    /// Path alignment is switched off once the robot is this close (m) to the goal.
    pub path_align_off_distance: f64,
    /// Progress along the path still missing at the rollout's last point:
    /// `path_lookahead - min(s, path_lookahead)` (m), where `s` is the arc length (from the
    /// robot's projection on the path) of the path cell nearest that point, 0 when none is
    /// within 1 m. Measured along the path, it rewards going around a corner or a hazard
    /// where a distance to a target point would pull rollouts straight at the obstacle.
    pub path_follow_weight: f64,
    /// Progress that earns the full reward (m); `None` means the horizon's reach
    /// `vx_max * steps * dt`.
    pub path_lookahead: Option<f64>,
    /// Mean distance (m) of rollout points to the goal, active within
    /// `goal_activation_distance` of the goal (or always when no path is given); path
    /// following is switched off while it is active.
    pub goal_weight: f64,
    pub goal_activation_distance: f64,
    /// Mean |heading error| (rad) to the goal yaw, when one is given, within
    /// `goal_heading_activation_distance`.
    pub goal_heading_weight: f64,
    pub goal_heading_activation_distance: f64,
    /// Mean over rollout points of the cost grid's `cost^hazard_power` (the power taken per
    /// cell, then interpolated bilinearly between cell centres at each point).
    pub hazard_weight: f64,
    pub hazard_power: f64,
    /// Added for every rollout point whose footprint may touch a lethal cell (cost >=
    /// `lethal_cost`): the point's cell centre is closer than `footprint_radius +
    /// sqrt(2) * resolution` to a lethal cell centre. Conservative: a rollout free of such
    /// points keeps its whole disc off every lethal cell.
    pub collision_cost: f64,
    /// Mean of a linear ramp from 1 (footprint touching a lethal cell) to 0 at
    /// `clearance_distance` metres of free space between footprint and lethal cells.
    pub clearance_weight: f64,
    pub clearance_distance: f64,
    /// Mean over steps of the squared change of each control, normalised by its
    /// acceleration limit per step (so each channel contributes at most 1).
    pub smoothness_weight: f64,
    /// Mean of `max(0, -v)` (m/s): reversing is allowed but costs.
    pub prefer_forward_weight: f64,
}

impl Default for CriticConfig {
    fn default() -> Self {
        Self {
            path_align_weight: 10.0,
            path_distance_cap: 0.6,
            path_hazard_threshold: 0.3,
            path_blocked_ratio: 0.07,
            path_align_off_distance: 0.5,
            path_follow_weight: 10.0,
            path_lookahead: None,
            goal_weight: 5.0,
            goal_activation_distance: 1.4,
            goal_heading_weight: 3.0,
            goal_heading_activation_distance: 0.5,
            hazard_weight: 20.0,
            hazard_power: 1.0,
            collision_cost: 1.0e4,
            clearance_weight: 1.0,
            clearance_distance: 0.25,
            smoothness_weight: 0.5,
            prefer_forward_weight: 5.0,
        }
    }
}

/// Everything the controller needs; `Default` gives Nav2's sampling sizes and limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MppiConfig {
    pub model: MotionModel,
    /// Number of sampled control sequences K.
    pub samples: usize,
    /// Horizon length T in steps of `dt`.
    pub steps: usize,
    /// Model step and expected control period (s).
    pub dt: f64,
    /// Softmax temperature lambda (lower than Nav2's 0.3 because these critics are
    /// averages over the rollout, so cost differences between samples are small).
    pub temperature: f64,
    /// Weight of the control-cost term `gamma / sigma^2 * u . (v - u)` (Nav2's gamma).
    pub gamma: f64,
    pub noise_std: NoiseStd,
    /// Each Gaussian noise draw is held for this many consecutive steps (1 = independent
    /// noise per step, Nav2's sampling). Holding makes the noise low-frequency: the heading
    /// spread of a rollout grows from `std_w * dt * sqrt(T)` to `std_w * dt * sqrt(T * hold)`,
    /// so turns around corners get explored, and it draws `hold` times fewer normals.
    pub noise_hold_steps: usize,
    pub velocity: VelocityLimits,
    pub accel: AccelLimits,
    /// Radius (m) of the circular footprint.
    pub footprint_radius: f64,
    /// Cells with cost >= this are lethal (obstacles).
    pub lethal_cost: f64,
    /// Cost assumed outside the grid and for non-finite cells (1 = lethal).
    pub unknown_cost: f64,
    /// Worker threads: 1 = run on the calling thread, 0 = the ambient rayon pool (the global
    /// one, or whichever pool the caller `install`s), n > 1 = a dedicated pool of n threads.
    pub threads: usize,
    pub critics: CriticConfig,
}

impl Default for MppiConfig {
    fn default() -> Self {
        Self {
            model: MotionModel::Unicycle,
            samples: 2000,
            steps: 56,
            dt: 0.05,
            temperature: 0.05,
            gamma: 0.015,
            noise_std: NoiseStd::default(),
            noise_hold_steps: 4,
            velocity: VelocityLimits::default(),
            accel: AccelLimits::default(),
            footprint_radius: 0.3,
            lethal_cost: 1.0,
            unknown_cost: 1.0,
            threads: 0,
            critics: CriticConfig::default(),
        }
    }
}

/// Largest accepted K x T, so a typo cannot ask for gigabytes of buffers.
pub const MAX_SAMPLE_STEPS: usize = 50_000_000;

impl MppiConfig {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ControlError> {
        let bad = |field: &'static str, value: f64, reason: &'static str| {
            Err(ControlError::InvalidConfig { field, value, reason })
        };
        let positive = |field: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                bad(field, value, "must be finite and > 0")
            }
        };
        let non_negative = |field: &'static str, value: f64| {
            if value.is_finite() && value >= 0.0 {
                Ok(())
            } else {
                bad(field, value, "must be finite and >= 0")
            }
        };
        if self.samples == 0 {
            return bad("samples", 0.0, "must be >= 1");
        }
        if self.steps == 0 {
            return bad("steps", 0.0, "must be >= 1");
        }
        if self.samples.saturating_mul(self.steps) > MAX_SAMPLE_STEPS {
            return bad("samples", self.samples as f64, "samples x steps exceeds 5e7");
        }
        if self.noise_hold_steps == 0 || self.noise_hold_steps > self.steps {
            return bad("noise_hold_steps", self.noise_hold_steps as f64, "must be in 1..=steps");
        }
        if self.threads > 1024 {
            return bad("threads", self.threads as f64, "must be <= 1024");
        }
        positive("dt", self.dt)?;
        positive("temperature", self.temperature)?;
        non_negative("gamma", self.gamma)?;
        non_negative("noise_std.v", self.noise_std.v)?;
        non_negative("noise_std.vy", self.noise_std.vy)?;
        non_negative("noise_std.w", self.noise_std.w)?;
        let v = &self.velocity;
        if !(v.vx_min.is_finite() && v.vx_min <= 0.0) {
            return bad("velocity.vx_min", v.vx_min, "must be finite and <= 0");
        }
        positive("velocity.vx_max", v.vx_max)?;
        non_negative("velocity.vy_max", v.vy_max)?;
        non_negative("velocity.w_max", v.w_max)?;
        positive("accel.ax_max", self.accel.ax_max)?;
        positive("accel.ay_max", self.accel.ay_max)?;
        positive("accel.aw_max", self.accel.aw_max)?;
        non_negative("footprint_radius", self.footprint_radius)?;
        positive("lethal_cost", self.lethal_cost)?;
        if !self.unknown_cost.is_finite() {
            return bad("unknown_cost", self.unknown_cost, "must be finite");
        }
        let reach = v.vx_max.max(-v.vx_min).hypot(v.vy_max) * self.dt * self.steps as f64;
        if reach > 100.0 {
            return bad("velocity", reach, "horizon reach (max speed x steps x dt) exceeds 100 m");
        }
        let c = &self.critics;
        non_negative("critics.path_align_weight", c.path_align_weight)?;
        positive("critics.path_distance_cap", c.path_distance_cap)?;
        if c.path_distance_cap > 20.0 {
            return bad("critics.path_distance_cap", c.path_distance_cap, "must be <= 20 m");
        }
        non_negative("critics.path_hazard_threshold", c.path_hazard_threshold)?;
        non_negative("critics.path_blocked_ratio", c.path_blocked_ratio)?;
        non_negative("critics.path_align_off_distance", c.path_align_off_distance)?;
        non_negative("critics.path_follow_weight", c.path_follow_weight)?;
        if let Some(l) = c.path_lookahead {
            positive("critics.path_lookahead", l)?;
        }
        non_negative("critics.goal_weight", c.goal_weight)?;
        non_negative("critics.goal_activation_distance", c.goal_activation_distance)?;
        non_negative("critics.goal_heading_weight", c.goal_heading_weight)?;
        non_negative(
            "critics.goal_heading_activation_distance",
            c.goal_heading_activation_distance,
        )?;
        non_negative("critics.hazard_weight", c.hazard_weight)?;
        positive("critics.hazard_power", c.hazard_power)?;
        non_negative("critics.collision_cost", c.collision_cost)?;
        non_negative("critics.clearance_weight", c.clearance_weight)?;
        non_negative("critics.clearance_distance", c.clearance_distance)?;
        if c.clearance_distance > 20.0 {
            return bad("critics.clearance_distance", c.clearance_distance, "must be <= 20 m");
        }
        non_negative("critics.smoothness_weight", c.smoothness_weight)?;
        non_negative("critics.prefer_forward_weight", c.prefer_forward_weight)?;
        Ok(())
    }

    /// Largest distance (m) a rollout can travel from its start.
    pub fn reach(&self) -> f64 {
        let v = &self.velocity;
        let vy = if self.model.is_holonomic() { v.vy_max } else { 0.0 };
        v.vx_max.max(-v.vx_min).hypot(vy) * self.dt * self.steps as f64
    }
}
