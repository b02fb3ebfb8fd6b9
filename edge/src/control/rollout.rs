//! The hot loop: for each sample of a chunk, draw Gaussian noise, bound the perturbed
//! controls by the velocity box and the acceleration step, integrate the model and
//! accumulate every critic, writing the bounded controls and the total cost in place.

use lac_shared::geometry::wrapped_angle_magnitude_f32;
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
    /// Each noise draw is held for this many steps (>= 1).
    pub noise_hold: usize,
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
    /// Path following: `follow_weight * (progress_cap - min(progress, progress_cap))` of
    /// the rollout's last point (0 weight = inactive).
    pub progress_cap: f32,
    pub follow_weight: f32,
    pub smooth_weight: f32,
    /// 1 / (acceleration step) per channel.
    pub inv_step: [f32; 3],
    pub forward_weight: f32,
    pub collision_cost: f32,
}

#[inline(always)]
pub(crate) fn bound(want: f32, prev: f32, lo: f32, hi: f32, step: f32) -> f32 {
    want.max(lo).min(hi).max(prev - step).min(prev + step)
}

#[inline(always)]
pub(crate) fn dist(dx: f32, dy: f32) -> f32 {
    (dx * dx + dy * dy).sqrt()
}

/// The workspace's one angle wrap (range (-pi, pi]), in `f32`.
pub(crate) use lac_shared::geometry::wrap_angle_f32 as wrap_angle;

/// Samples advanced together, structure-of-arrays, so the per-step arithmetic runs as
/// SIMD across samples (the gathers from the fields stay scalar).
pub(crate) const LANES: usize = 8;

#[inline(always)]
fn fmin(a: f32, b: f32) -> f32 {
    if a < b { a } else { b }
}

#[inline(always)]
fn fmax(a: f32, b: f32) -> f32 {
    if a > b { a } else { b }
}

/// Branch-free `bound` for the lanes (no NaN handling: inputs are finite).
#[inline(always)]
fn bound_lane(want: f32, prev: f32, lo: f32, hi: f32, step: f32) -> f32 {
    fmin(fmax(fmin(fmax(want, lo), hi), prev - step), prev + step)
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
    let per_sample = plan.steps * if plan.holonomic { 3 } else { 2 };
    for ((ctrl, cost), hits) in controls
        .chunks_mut(LANES * per_sample)
        .zip(costs.chunks_mut(LANES))
        .zip(collisions.chunks_mut(LANES))
    {
        if plan.holonomic {
            rollout_block::<true>(plan, fields, rng, ctrl, cost, hits)
        } else {
            rollout_block::<false>(plan, fields, rng, ctrl, cost, hits)
        }
    }
}

/// Up to `LANES` samples at once (`costs.len()` of them; missing lanes are computed and
/// dropped so the noise stream does not depend on the block's fill).
fn rollout_block<const HOLO: bool>(
    plan: &RolloutPlan<'_>,
    fields: &CriticFields,
    rng: &mut SmallRng,
    controls: &mut [f32],
    costs: &mut [f32],
    collisions: &mut [u32],
) {
    const L: usize = LANES;
    let c = if HOLO { 3 } else { 2 };
    let per_sample = plan.steps * c;
    let n = costs.len();
    let b = &plan.bounds;
    let (sd, gs, inv) = (plan.noise_std, plan.gamma_scale, plan.inv_step);
    let dt = plan.dt;
    let (s0, c0) = plan.yaw0.sin_cos();
    let (width, stage_f, collide) = (fields.width, &fields.stage[..], &fields.collide[..]);
    let progress = &fields.path_progress[..];
    let mut last_near = [0usize; L];
    let (u_max, v_max) = ((fields.width - 1) as f32, (fields.height - 1) as f32);

    let mut pv = [plan.previous[0]; L];
    let mut pvy = [plan.previous[1]; L];
    let mut pw = [plan.previous[2]; L];
    let (mut x, mut y, mut yaw) = ([0.0f32; L], [0.0f32; L], [plan.yaw0; L]);
    let (mut cs, mut sn) = ([c0; L], [s0; L]);
    let mut stage = [0.0f32; L];
    let mut hits = [0u32; L];
    let (mut goal, mut head, mut smooth, mut fwd, mut gamma) =
        ([0.0f32; L], [0.0f32; L], [0.0f32; L], [0.0f32; L], [0.0f32; L]);
    let (mut nv, mut nvy, mut nw) = ([0.0f32; L], [0.0f32; L], [0.0f32; L]);
    let (mut idx, mut fx, mut fy, mut inside) = ([0usize; L], [0.0f32; L], [0.0f32; L], [false; L]);

    for t in 0..plan.steps {
        if t % plan.noise_hold == 0 {
            for l in 0..L {
                nv[l] = rng.sample(StandardNormal);
                if HOLO {
                    nvy[l] = rng.sample(StandardNormal);
                }
                nw[l] = rng.sample(StandardNormal);
            }
        }
        let u = plan.nominal[t];
        let mut v = [0.0f32; L];
        let mut vy = [0.0f32; L];
        let mut w = [0.0f32; L];
        for l in 0..L {
            v[l] = bound_lane(u[0] + nv[l] * sd[0], pv[l], b.lo[0], b.hi[0], b.step[0]);
            w[l] = bound_lane(u[2] + nw[l] * sd[2], pw[l], b.lo[2], b.hi[2], b.step[2]);
            gamma[l] += gs[0] * u[0] * (v[l] - u[0]) + gs[2] * u[2] * (w[l] - u[2]);
            let (dv, dw) = ((v[l] - pv[l]) * inv[0], (w[l] - pw[l]) * inv[2]);
            smooth[l] += dv * dv + dw * dw;
            fwd[l] += fmax(-v[l], 0.0);
            if HOLO {
                vy[l] = bound_lane(u[1] + nvy[l] * sd[1], pvy[l], b.lo[1], b.hi[1], b.step[1]);
                gamma[l] += gs[1] * u[1] * (vy[l] - u[1]);
                let dvy = (vy[l] - pvy[l]) * inv[1];
                smooth[l] += dvy * dvy;
                pvy[l] = vy[l];
                x[l] += (v[l] * cs[l] - vy[l] * sn[l]) * dt;
                y[l] += (v[l] * sn[l] + vy[l] * cs[l]) * dt;
            } else {
                x[l] += v[l] * cs[l] * dt;
                y[l] += v[l] * sn[l] * dt;
            }
            pv[l] = v[l];
            pw[l] = w[l];
            yaw[l] += w[l] * dt;
        }
        if plan.exact_trig {
            for l in 0..L {
                (sn[l], cs[l]) = yaw[l].sin_cos();
            }
        } else {
            for l in 0..L {
                (cs[l], sn[l]) = rotate_small(cs[l], sn[l], w[l] * dt);
            }
        }
        for l in 0..n {
            let o = l * per_sample + t * c;
            controls[o] = v[l];
            if HOLO {
                controls[o + 1] = vy[l];
                controls[o + 2] = w[l];
            } else {
                controls[o + 1] = w[l];
            }
        }

        // Field coordinates (vector), then gathers (scalar), then interpolation (vector).
        for l in 0..L {
            let uu = x[l] * plan.inv_res + plan.off_u;
            let vv = y[l] * plan.inv_res + plan.off_v;
            let ok = uu >= 0.0 && vv >= 0.0 && uu < u_max && vv < v_max;
            let uu = if ok { uu } else { 0.0 };
            let vv = if ok { vv } else { 0.0 };
            let (iu, iv) = (uu as i32, vv as i32);
            fx[l] = uu - iu as f32;
            fy[l] = vv - iv as f32;
            idx[l] = iv as usize * width + iu as usize;
            inside[l] = ok;
        }
        let (mut a, mut bb, mut cc, mut d) = ([0.0f32; L], [0.0f32; L], [0.0f32; L], [0.0f32; L]);
        for l in 0..L {
            let i = idx[l];
            a[l] = stage_f[i];
            bb[l] = stage_f[i + 1];
            cc[l] = stage_f[i + width];
            d[l] = stage_f[i + width + 1];
            // Branch-free: which neighbour is nearest is a coin flip per point.
            let near = i + usize::from(fx[l] >= 0.5) + width * usize::from(fy[l] >= 0.5);
            hits[l] += u32::from((collide[near] != 0) | !inside[l]);
            last_near[l] = near;
        }
        for l in 0..L {
            let top = a[l] + fx[l] * (bb[l] - a[l]);
            let bottom = cc[l] + fx[l] * (d[l] - cc[l]);
            let s = top + fy[l] * (bottom - top);
            stage[l] += if inside[l] { s } else { 0.0 };
        }
        if plan.goal_weight > 0.0 {
            for l in 0..L {
                goal[l] += dist(x[l] - plan.goal.0, y[l] - plan.goal.1);
            }
        }
        if plan.heading_weight > 0.0 {
            for l in 0..L {
                head[l] += wrapped_angle_magnitude_f32(yaw[l] - plan.goal_yaw);
            }
        }
    }
    for l in 0..n {
        let reached = if inside[l] { progress[last_near[l]] } else { 0.0 };
        let follow = plan.progress_cap - fmin(reached, plan.progress_cap);
        costs[l] = stage[l]
            + hits[l] as f32 * plan.collision_cost
            + plan.goal_weight * goal[l]
            + plan.heading_weight * head[l]
            + plan.follow_weight * follow
            + plan.smooth_weight * smooth[l]
            + plan.forward_weight * fwd[l]
            + gamma[l];
        collisions[l] = hits[l];
    }
}
