//! Critic breakdown of one control sequence (the optimal one, for diagnostics): the same
//! terms the hot loop sums, kept apart, plus the trajectory they were scored on.

use serde::{Deserialize, Serialize};

use super::fields::CriticFields;
use super::model::rotate_small;
use super::rollout::{RolloutPlan, bound, dist, wrap_angle};

/// Each critic's weighted contribution to a sequence's cost, and raw diagnostics.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct CriticCosts {
    pub path_align: f64,
    pub path_follow: f64,
    pub goal: f64,
    pub goal_heading: f64,
    pub hazard: f64,
    pub collision: f64,
    pub clearance: f64,
    pub smoothness: f64,
    pub prefer_forward: f64,
    /// Nav2's gamma control-cost term.
    pub control: f64,
    /// Sum of all of the above.
    pub total: f64,
    /// Largest cost-grid value sampled (bilinearly) along the trajectory.
    pub max_hazard: f64,
    /// Trajectory points whose footprint may touch a lethal cell.
    pub colliding_points: u32,
}

/// Weights of the field-based critics per step (the hot loop has them folded into the
/// stage field).
#[derive(Debug, Clone, Copy)]
pub(crate) struct FieldWeights {
    pub hazard: f32,
    pub path: f32,
    pub clearance: f32,
}

/// Scores `sequence` (bounded again by the plan's limits, a no-op for feasible input) and
/// writes the robot-relative poses `(x, y, yaw)` after each step into `trajectory`.
pub(crate) fn evaluate_sequence(
    plan: &RolloutPlan<'_>,
    fields: &CriticFields,
    weights: FieldWeights,
    sequence: &[[f32; 3]],
    trajectory: &mut Vec<(f32, f32, f32)>,
) -> CriticCosts {
    let b = &plan.bounds;
    let mut prev = plan.previous;
    let (mut x, mut y, mut yaw) = (0.0f32, 0.0f32, plan.yaw0);
    let (mut sn, mut cs) = plan.yaw0.sin_cos();
    let mut k = CriticCosts::default();
    let (mut align, mut hazard, mut clear, mut goal, mut head) =
        (0.0f32, 0.0f32, 0.0f32, 0.0f32, 0.0f32);
    let (mut smooth, mut fwd, mut gamma) = (0.0f32, 0.0f32, 0.0f32);
    let mut max_hazard = 0.0f32;
    let mut reached = 0.0f32;
    trajectory.clear();
    for (t, want) in sequence.iter().enumerate().take(plan.steps) {
        let u = plan.nominal[t];
        let mut cmd = [0.0f32; 3];
        for ch in 0..3 {
            cmd[ch] = bound(want[ch], prev[ch], b.lo[ch], b.hi[ch], b.step[ch]);
            let d = (cmd[ch] - prev[ch]) * plan.inv_step[ch];
            smooth += d * d;
            gamma += plan.gamma_scale[ch] * u[ch] * (cmd[ch] - u[ch]);
        }
        let [v, vy, w] = cmd;
        fwd += (-v).max(0.0);
        prev = cmd;
        x += (v * cs - vy * sn) * plan.dt;
        y += (v * sn + vy * cs) * plan.dt;
        yaw += w * plan.dt;
        if plan.exact_trig {
            (sn, cs) = yaw.sin_cos();
        } else {
            (cs, sn) = rotate_small(cs, sn, w * plan.dt);
        }
        trajectory.push((x, y, yaw));
        let f = fields.sample(x * plan.inv_res + plan.off_u, y * plan.inv_res + plan.off_v);
        hazard += f.hazard_powered;
        align += f.path_distance;
        clear += f.clearance;
        max_hazard = max_hazard.max(f.hazard);
        reached = f.progress;
        k.colliding_points += u32::from(f.collides);
        if plan.goal_weight > 0.0 {
            goal += dist(x - plan.goal.0, y - plan.goal.1);
        }
        if plan.heading_weight > 0.0 {
            head += wrap_angle(yaw - plan.goal_yaw).abs();
        }
    }
    k.path_align = f64::from(weights.path * align);
    k.hazard = f64::from(weights.hazard * hazard);
    k.clearance = f64::from(weights.clearance * clear);
    k.collision = f64::from(plan.collision_cost) * f64::from(k.colliding_points);
    k.goal = f64::from(plan.goal_weight * goal);
    k.goal_heading = f64::from(plan.heading_weight * head);
    k.path_follow =
        f64::from(plan.follow_weight * (plan.progress_cap - reached.min(plan.progress_cap)));
    k.smoothness = f64::from(plan.smooth_weight * smooth);
    k.prefer_forward = f64::from(plan.forward_weight * fwd);
    k.control = f64::from(gamma);
    k.total = k.path_align
        + k.path_follow
        + k.goal
        + k.goal_heading
        + k.hazard
        + k.collision
        + k.clearance
        + k.smoothness
        + k.prefer_forward
        + k.control;
    k.max_hazard = f64::from(max_hazard);
    k
}
