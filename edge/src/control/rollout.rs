//! The hot loop: for each sample of a chunk, draw Gaussian noise, bound the perturbed
//! controls by the velocity box and the acceleration step, integrate the model and
//! accumulate every critic, writing the bounded controls and the total cost in place.

use rand::Rng;
use rand::rngs::SmallRng;
use rand_distr::StandardNormal;

use super::fields::CriticFields;
use super::model::{ChannelBounds, rotate_small};

/// Everything a rollout needs, fixed for one control call (f32, robot-relative positions).
#[derive(Debug, Clone, Copy)]
pub(crate) struct RolloutPlan<'a> {
    pub steps: usize,
    pub holonomic: bool,
    pub dt: f32,
    pub bounds: ChannelBounds,
    pub noise_std: [f32; 3],
    /// `gamma / sigma^2` per channel (0 for a noiseless channel).
    pub gamma_scale: [f32; 3],
    /// Nominal (warm-started) sequence, `steps` entries of (v, vy, w).
    pub nominal: &'a [[f32; 3]],
    /// Command the sequence starts from.
    pub previous: [f32; 3],
    pub yaw0: f32,
    /// Use `sin_cos` instead of the small-angle rotation (large `w_max * dt`).
    pub exact_trig: bool,
    pub inv_res: f32,
    pub off_u: f32,
    pub off_v: f32,
    /// Goal relative to the robot, per-step weight (0 = inactive).
    pub goal: (f32, f32),
    pub goal_weight: f32,
    pub goal_yaw: f32,
    pub heading_weight: f32,
    /// Lookahead path point relative to the robot, terminal weight (0 = inactive).
    pub follow: (f32, f32),
    pub follow_weight: f32,
    pub smooth_weight: f32,
    /// 1 / (acceleration step) per channel.
    pub inv_step: [f32; 3],
    pub forward_weight: f32,
    pub collision_cost: f32,
}

impl RolloutPlan<'_> {
    pub fn channels(&self) -> usize {
        if self.holonomic { 3 } else { 2 }
    }
}

#[inline(always)]
pub(crate) fn bound(want: f32, prev: f32, lo: f32, hi: f32, step: f32) -> f32 {
    want.max(lo).min(hi).max(prev - step).min(prev + step)
}

#[inline(always)]
pub(crate) fn dist(dx: f32, dy: f32) -> f32 {
    (dx * dx + dy * dy).sqrt()
}

#[inline(always)]
pub(crate) fn wrap_angle(a: f32) -> f32 {
    use std::f32::consts::TAU;
    a - TAU * (a * (1.0 / TAU)).round()
}

/// Samples, bounds and scores every sample of one chunk. `controls` holds `costs.len()`
/// sequences of `steps x channels` values; `collisions` gets the colliding-point count.
pub(crate) fn rollout_chunk(
    plan: &RolloutPlan<'_>,
    fields: &CriticFields,
    rng: &mut SmallRng,
    controls: &mut [f32],
    costs: &mut [f32],
    collisions: &mut [u32],
) {
    if plan.holonomic {
        rollout_chunk_impl::<true>(plan, fields, rng, controls, costs, collisions)
    } else {
        rollout_chunk_impl::<false>(plan, fields, rng, controls, costs, collisions)
    }
}

fn rollout_chunk_impl<const HOLO: bool>(
    plan: &RolloutPlan<'_>,
    fields: &CriticFields,
    rng: &mut SmallRng,
    controls: &mut [f32],
    costs: &mut [f32],
    collisions: &mut [u32],
) {
    let c = if HOLO { 3 } else { 2 };
    let per_sample = plan.steps * c;
    let b = &plan.bounds;
    let (sd, gs, inv) = (plan.noise_std, plan.gamma_scale, plan.inv_step);
    let (yaw_s0, yaw_c0) = plan.yaw0.sin_cos();
    for ((seq, cost), coll) in controls.chunks_exact_mut(per_sample).zip(costs.iter_mut()).zip(collisions.iter_mut()) {
        let mut prev = plan.previous;
        let (mut x, mut y, mut yaw) = (0.0f32, 0.0f32, plan.yaw0);
        let (mut cs, mut sn) = (yaw_c0, yaw_s0);
        let mut stage = 0.0f32;
        let mut hits = 0u32;
        let (mut goal, mut head, mut smooth, mut fwd, mut gamma) = (0.0f32, 0.0f32, 0.0f32, 0.0f32, 0.0f32);
        for (t, out) in seq.chunks_exact_mut(c).enumerate() {
            let u = plan.nominal[t];
            let n0: f32 = rng.sample(StandardNormal);
            let v = bound(u[0] + n0 * sd[0], prev[0], b.lo[0], b.hi[0], b.step[0]);
            let vy = if HOLO {
                let n1: f32 = rng.sample(StandardNormal);
                bound(u[1] + n1 * sd[1], prev[1], b.lo[1], b.hi[1], b.step[1])
            } else {
                0.0
            };
            let n2: f32 = rng.sample(StandardNormal);
            let w = bound(u[2] + n2 * sd[2], prev[2], b.lo[2], b.hi[2], b.step[2]);
            out[0] = v;
            if HOLO {
                out[1] = vy;
                out[2] = w;
            } else {
                out[1] = w;
            }
            gamma += gs[0] * u[0] * (v - u[0]) + gs[2] * u[2] * (w - u[2]);
            let (dv, dw) = ((v - prev[0]) * inv[0], (w - prev[2]) * inv[2]);
            smooth += dv * dv + dw * dw;
            if HOLO {
                gamma += gs[1] * u[1] * (vy - u[1]);
                let dvy = (vy - prev[1]) * inv[1];
                smooth += dvy * dvy;
            }
            fwd += (-v).max(0.0);
            prev = [v, vy, w];

            if HOLO {
                x += (v * cs - vy * sn) * plan.dt;
                y += (v * sn + vy * cs) * plan.dt;
            } else {
                x += v * cs * plan.dt;
                y += v * sn * plan.dt;
            }
            yaw += w * plan.dt;
            if plan.exact_trig {
                (sn, cs) = yaw.sin_cos();
            } else {
                (cs, sn) = rotate_small(cs, sn, w * plan.dt);
            }

            let (s, hit) = fields.sample_stage(x * plan.inv_res + plan.off_u, y * plan.inv_res + plan.off_v);
            stage += s;
            hits += u32::from(hit);
            if plan.goal_weight > 0.0 {
                goal += dist(x - plan.goal.0, y - plan.goal.1);
            }
            if plan.heading_weight > 0.0 {
                head += wrap_angle(yaw - plan.goal_yaw).abs();
            }
        }
        let follow = dist(x - plan.follow.0, y - plan.follow.1);
        *cost = stage
            + hits as f32 * plan.collision_cost
            + plan.goal_weight * goal
            + plan.heading_weight * head
            + plan.follow_weight * follow
            + plan.smooth_weight * smooth
            + plan.forward_weight * fwd
            + gamma;
        *coll = hits;
    }
}
