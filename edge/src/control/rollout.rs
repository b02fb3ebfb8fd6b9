//! The hot loop: for each sample of a chunk, draw Gaussian noise, bound the perturbed
//! controls by the velocity box and the acceleration step, integrate the model and
//! accumulate every critic, writing the bounded controls and the total cost in place.
//! Eight samples advance together (structure of arrays), in AVX2 registers when the CPU
//! has it (`rollout_avx2`, `noise_avx2`); `rollout_scalar` is the same arithmetic one
//! sample at a time.

use lac_shared::geometry::wrapped_angle_magnitude_f32;
use serde::{Deserialize, Serialize};

use super::fields::CriticFields;
use super::model::{ChannelBounds, rotate_small};
use super::noise::{BLOCK_SAMPLES, NoiseKey, normals};

/// Which implementation of the rollouts a controller runs. Both give bit-identical
/// controls and costs; the scalar one is the readable statement of the arithmetic and the
/// baseline `lac-bench mppi` measures the fused one against.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RolloutKernel {
    /// Eight samples at a time with noise, model and critics fused per step.
    #[default]
    Fused,
    /// One sample at a time.
    Scalar,
}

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
pub(crate) const LANES: usize = BLOCK_SAMPLES;

#[inline(always)]
pub(crate) fn fmin(a: f32, b: f32) -> f32 {
    if a < b { a } else { b }
}

#[inline(always)]
pub(crate) fn fmax(a: f32, b: f32) -> f32 {
    if a > b { a } else { b }
}

/// Branch-free `bound` for the lanes (no NaN handling: inputs are finite).
#[inline(always)]
pub(crate) fn bound_lane(want: f32, prev: f32, lo: f32, hi: f32, step: f32) -> f32 {
    fmin(fmax(fmin(fmax(want, lo), hi), prev - step), prev + step)
}

/// The fused kernel: samples, bounds and scores every sample of one chunk.
pub(crate) fn fused_chunk(
    plan: &RolloutPlan<'_>,
    fields: &CriticFields,
    key: NoiseKey,
    controls: &mut [f32],
    costs: &mut [f32],
    collisions: &mut [u32],
) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above), the only requirement of a
            // `target_feature` function.
            return unsafe { fused_chunk_avx2(plan, fields, key, controls, costs, collisions) };
        }
    }
    fused_chunk_portable(plan, fields, key, controls, costs, collisions)
}

/// The blocks in AVX2 registers (`rollout_avx2`). No FMA: the results stay
/// bit-identical to the portable build.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn fused_chunk_avx2(
    plan: &RolloutPlan<'_>,
    fields: &CriticFields,
    key: NoiseKey,
    controls: &mut [f32],
    costs: &mut [f32],
    collisions: &mut [u32],
) {
    let view = FieldView::new(fields);
    for_each_block(plan, controls, costs, collisions, |first, ctrl, cost, hits| {
        if plan.holonomic {
            avx2::block::<true>(plan, &view, key, first, ctrl, cost, hits)
        } else {
            avx2::block::<false>(plan, &view, key, first, ctrl, cost, hits)
        }
    })
}

#[inline(always)]
fn fused_chunk_portable(
    plan: &RolloutPlan<'_>,
    fields: &CriticFields,
    key: NoiseKey,
    controls: &mut [f32],
    costs: &mut [f32],
    collisions: &mut [u32],
) {
    let view = FieldView::new(fields);
    for_each_block(plan, controls, costs, collisions, |first, ctrl, cost, hits| {
        if plan.holonomic {
            fused_block::<true>(plan, &view, key, first, ctrl, cost, hits)
        } else {
            fused_block::<false>(plan, &view, key, first, ctrl, cost, hits)
        }
    })
}

/// Splits a chunk's outputs into blocks of [`LANES`] samples and runs `block` on each with
/// the index of its first sample (inlined into each kernel's build).
#[inline(always)]
fn for_each_block(
    plan: &RolloutPlan<'_>,
    controls: &mut [f32],
    costs: &mut [f32],
    collisions: &mut [u32],
    mut block: impl FnMut(usize, &mut [f32], &mut [f32], &mut [u32]),
) {
    let per_sample = plan.steps * if plan.holonomic { 3 } else { 2 };
    for (k, ((ctrl, cost), hits)) in controls
        .chunks_mut(LANES * per_sample)
        .zip(costs.chunks_mut(LANES))
        .zip(collisions.chunks_mut(LANES))
        .enumerate()
    {
        block(k * LANES, ctrl, cost, hits);
    }
}

/// The fields as the hot loop reads them: a window of at least 2 x 2 cells whose every
/// field holds `width * height` values, checked once so the gathers need no bounds checks.
pub(crate) struct FieldView<'a> {
    stage: &'a [f32],
    collide: &'a [u8],
    progress: &'a [f32],
    pub width: usize,
    /// Largest window coordinates whose 2 x 2 neighbourhood is inside the window.
    pub u_max: f32,
    pub v_max: f32,
}

impl<'a> FieldView<'a> {
    pub fn new(fields: &'a CriticFields) -> Self {
        let (w, h) = (fields.width, fields.height);
        let n = w.saturating_mul(h);
        assert!(
            w >= 2
                && h >= 2
                && n <= i32::MAX as usize
                && fields.stage.len() == n
                && fields.collide.len() == n
                && fields.path_progress.len() == n,
            "critic fields do not match their {w} x {h} window"
        );
        Self {
            stage: &fields.stage,
            collide: &fields.collide,
            progress: &fields.path_progress,
            width: w,
            u_max: (w - 1) as f32,
            v_max: (h - 1) as f32,
        }
    }

    /// Window coordinates `(u, v)` of the lanes' points: whether each one's 2 x 2
    /// neighbourhood is inside the window (into `inside`), the index of its lower-left cell
    /// and the fractions towards the upper right; a point outside reads cell 0 with
    /// fractions 0.
    #[inline(always)]
    pub fn locate(
        &self,
        u: &[f32; LANES],
        v: &[f32; LANES],
        inside: &mut [bool; LANES],
    ) -> ([u32; LANES], [f32; LANES], [f32; LANES]) {
        let (mut idx, mut fx, mut fy) = ([0u32; LANES], [0.0f32; LANES], [0.0f32; LANES]);
        for l in 0..LANES {
            // `&`, not `&&`: no branches, so the lanes vectorise.
            let ok = (u[l] >= 0.0) & (v[l] >= 0.0) & (u[l] < self.u_max) & (v[l] < self.v_max);
            let uu = if ok { u[l] } else { 0.0 };
            let vv = if ok { v[l] } else { 0.0 };
            let (iu, iv) = (uu as i32, vv as i32);
            fx[l] = uu - iu as f32;
            fy[l] = vv - iv as f32;
            idx[l] = (iv * self.width as i32 + iu) as u32;
            inside[l] = ok;
        }
        (idx, fx, fy)
    }

    /// The cell nearest each lane's point: one of the four around its index.
    #[inline(always)]
    pub fn nearest(
        &self,
        idx: &[u32; LANES],
        fx: &[f32; LANES],
        fy: &[f32; LANES],
    ) -> [u32; LANES] {
        let mut near = [0u32; LANES];
        for l in 0..LANES {
            let right = if fx[l] >= 0.5 { 1 } else { 0 };
            let up = if fy[l] >= 0.5 { self.width as u32 } else { 0 };
            near[l] = idx[l] + right + up;
        }
        near
    }

    /// The stage field at the four cells around each index from [`Self::locate`]
    /// (`i, i + 1, i + width, i + width + 1`) and whether the footprint at each nearest
    /// cell may touch a lethal cell.
    #[inline(always)]
    pub fn gather(
        &self,
        idx: &[u32; LANES],
        near: &[u32; LANES],
    ) -> ([[f32; LANES]; 4], [bool; LANES]) {
        let w = self.width;
        let mut corners = [[0.0f32; LANES]; 4];
        let mut lethal = [false; LANES];
        for l in 0..LANES {
            let (i, k) = (idx[l] as usize, near[l] as usize);
            debug_assert!(i + w + 1 < self.stage.len() && k <= i + w + 1);
            // SAFETY: `locate` gives `i = iv * width + iu` with `iu <= width - 2` and
            // `iv <= height - 2` (or 0, and the window is at least 2 x 2), so
            // `i + width + 1 <= width * height - 1`; the nearest cell is one of these four;
            // `new` checked that `stage` and `collide` hold `width * height` values.
            unsafe {
                corners[0][l] = *self.stage.get_unchecked(i);
                corners[1][l] = *self.stage.get_unchecked(i + 1);
                corners[2][l] = *self.stage.get_unchecked(i + w);
                corners[3][l] = *self.stage.get_unchecked(i + w + 1);
                lethal[l] = *self.collide.get_unchecked(k) != 0;
            }
        }
        (corners, lethal)
    }

    pub fn progress(&self, near: u32) -> f32 {
        self.progress[near as usize]
    }
}

/// Up to `LANES` samples at once, samples `first..` of the chunk (`costs.len()` of them;
/// missing lanes are computed and dropped).
#[inline(always)]
fn fused_block<const HOLO: bool>(
    plan: &RolloutPlan<'_>,
    f: &FieldView<'_>,
    key: NoiseKey,
    first: usize,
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
    let mut last_near = [0u32; L];

    let mut pv = [plan.previous[0]; L];
    let mut pvy = [plan.previous[1]; L];
    let mut pw = [plan.previous[2]; L];
    let (mut x, mut y, mut yaw) = ([0.0f32; L], [0.0f32; L], [plan.yaw0; L]);
    let (mut cs, mut sn) = ([c0; L], [s0; L]);
    let mut stage = [0.0f32; L];
    let mut hits = [0u32; L];
    let (mut goal, mut head, mut smooth, mut fwd, mut gamma) =
        ([0.0f32; L], [0.0f32; L], [0.0f32; L], [0.0f32; L], [0.0f32; L]);
    let mut inside = [false; L];

    let hold = plan.noise_hold;
    let periods = plan.steps.div_ceil(hold);
    for period in 0..periods {
        let (mut nv, mut nvy, mut nw) = ([0.0f32; L], [0.0f32; L], [0.0f32; L]);
        for l in 0..L {
            [nv[l], nvy[l], nw[l]] = normals(key, first + l, period, HOLO);
        }
        for t in period * hold..((period + 1) * hold).min(plan.steps) {
            let u = plan.nominal[t];
            // Per-step constants of the control-cost term.
            let (g0, g1, g2) = (gs[0] * u[0], gs[1] * u[1], gs[2] * u[2]);
            let mut v = [0.0f32; L];
            let mut vy = [0.0f32; L];
            let mut w = [0.0f32; L];
            for l in 0..L {
                v[l] = bound_lane(u[0] + nv[l] * sd[0], pv[l], b.lo[0], b.hi[0], b.step[0]);
                w[l] = bound_lane(u[2] + nw[l] * sd[2], pw[l], b.lo[2], b.hi[2], b.step[2]);
                gamma[l] += g0 * (v[l] - u[0]) + g2 * (w[l] - u[2]);
                let (dv, dw) = ((v[l] - pv[l]) * inv[0], (w[l] - pw[l]) * inv[2]);
                smooth[l] += dv * dv + dw * dw;
                fwd[l] += fmax(-v[l], 0.0);
                if HOLO {
                    vy[l] = bound_lane(u[1] + nvy[l] * sd[1], pvy[l], b.lo[1], b.hi[1], b.step[1]);
                    gamma[l] += g1 * (vy[l] - u[1]);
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

            // Field coordinates (vector), then gathers (scalar), then interpolation.
            let (mut uu, mut vv) = ([0.0f32; L], [0.0f32; L]);
            for l in 0..L {
                uu[l] = x[l] * plan.inv_res + plan.off_u;
                vv[l] = y[l] * plan.inv_res + plan.off_v;
            }
            let (idx, fx, fy) = f.locate(&uu, &vv, &mut inside);
            let near = f.nearest(&idx, &fx, &fy);
            let ([a, bb, cc, d], lethal) = f.gather(&idx, &near);
            for l in 0..L {
                hits[l] += u32::from(lethal[l] | !inside[l]);
            }
            last_near = near;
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
    }
    let totals =
        BlockTotals { stage, hits, goal, head, smooth, fwd, gamma, near: last_near, inside };
    totals.write(plan, f, costs, collisions);
}

/// A block's per-lane critic sums at the end of its rollouts, with each lane's last
/// nearest path point and whether its last point lay inside the fields' window.
pub(crate) struct BlockTotals {
    pub stage: [f32; LANES],
    pub hits: [u32; LANES],
    pub goal: [f32; LANES],
    pub head: [f32; LANES],
    pub smooth: [f32; LANES],
    pub fwd: [f32; LANES],
    pub gamma: [f32; LANES],
    pub near: [u32; LANES],
    pub inside: [bool; LANES],
}

impl BlockTotals {
    /// Writes the total cost and collision count of the first `costs.len()` lanes.
    #[inline(always)]
    pub fn write(
        &self,
        plan: &RolloutPlan<'_>,
        f: &FieldView<'_>,
        costs: &mut [f32],
        collisions: &mut [u32],
    ) {
        for (l, (cost, hits)) in costs.iter_mut().zip(collisions.iter_mut()).enumerate() {
            let reached = if self.inside[l] { f.progress(self.near[l]) } else { 0.0 };
            *cost = total_cost(
                plan,
                CostTerms {
                    stage: self.stage[l],
                    hits: self.hits[l],
                    goal: self.goal[l],
                    head: self.head[l],
                    reached,
                    smooth: self.smooth[l],
                    fwd: self.fwd[l],
                    gamma: self.gamma[l],
                },
            );
            *hits = self.hits[l];
        }
    }
}

/// A sample's accumulated critic sums, before weighting.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CostTerms {
    pub stage: f32,
    pub hits: u32,
    pub goal: f32,
    pub head: f32,
    /// Path progress at the last point.
    pub reached: f32,
    pub smooth: f32,
    pub fwd: f32,
    pub gamma: f32,
}

/// The weighted sum of a sample's critics (in this order, so every kernel rounds alike).
#[inline(always)]
pub(crate) fn total_cost(plan: &RolloutPlan<'_>, k: CostTerms) -> f32 {
    let follow = plan.progress_cap - fmin(k.reached, plan.progress_cap);
    k.stage
        + k.hits as f32 * plan.collision_cost
        + plan.goal_weight * k.goal
        + plan.heading_weight * k.head
        + plan.follow_weight * follow
        + plan.smooth_weight * k.smooth
        + plan.forward_weight * k.fwd
        + k.gamma
}

#[cfg(target_arch = "x86_64")]
#[path = "rollout_avx2.rs"]
mod avx2;

#[cfg(test)]
#[path = "rollout_tests.rs"]
mod tests;
