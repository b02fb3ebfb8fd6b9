//! The rollouts one sample at a time: the arithmetic of the fused kernel written out per
//! sample (same operations in the same order, so the same bits), with each draw taken from
//! the scalar noise stream. The baseline the fused kernel is tested and measured against.

use lac_shared::geometry::wrapped_angle_magnitude_f32;

use super::fields::CriticFields;
use super::model::rotate_small;
use super::noise::{NoiseKey, normals};
use super::rollout::{CostTerms, RolloutPlan, bound_lane, dist, fmax, total_cost};

/// Where one sample is and what it has accumulated so far.
#[derive(Debug, Clone, Copy)]
struct SampleState {
    /// Previous command (v, vy, w).
    prev: [f32; 3],
    x: f32,
    y: f32,
    yaw: f32,
    cos: f32,
    sin: f32,
    terms: CostTerms,
    /// Whether the last point was inside the window, and its nearest cell.
    inside: bool,
    near: usize,
}

impl SampleState {
    fn start(plan: &RolloutPlan<'_>) -> Self {
        let (sin, cos) = plan.yaw0.sin_cos();
        Self {
            prev: plan.previous,
            x: 0.0,
            y: 0.0,
            yaw: plan.yaw0,
            cos,
            sin,
            terms: CostTerms {
                stage: 0.0,
                hits: 0,
                goal: 0.0,
                head: 0.0,
                reached: 0.0,
                smooth: 0.0,
                fwd: 0.0,
                gamma: 0.0,
            },
            inside: false,
            near: 0,
        }
    }

    /// Step `t` with the held noise `noise` (v, vy, w); returns the bounded command.
    fn step(
        &mut self,
        plan: &RolloutPlan<'_>,
        fields: &CriticFields,
        t: usize,
        noise: [f32; 3],
    ) -> [f32; 3] {
        let (b, sd, gs, inv, dt) =
            (&plan.bounds, plan.noise_std, plan.gamma_scale, plan.inv_step, plan.dt);
        let u = plan.nominal[t];
        let p = self.prev;
        let k = &mut self.terms;
        let v = bound_lane(u[0] + noise[0] * sd[0], p[0], b.lo[0], b.hi[0], b.step[0]);
        let w = bound_lane(u[2] + noise[2] * sd[2], p[2], b.lo[2], b.hi[2], b.step[2]);
        k.gamma += gs[0] * u[0] * (v - u[0]) + gs[2] * u[2] * (w - u[2]);
        let (dv, dw) = ((v - p[0]) * inv[0], (w - p[2]) * inv[2]);
        k.smooth += dv * dv + dw * dw;
        k.fwd += fmax(-v, 0.0);
        let mut vy = 0.0;
        if plan.holonomic {
            vy = bound_lane(u[1] + noise[1] * sd[1], p[1], b.lo[1], b.hi[1], b.step[1]);
            k.gamma += gs[1] * u[1] * (vy - u[1]);
            let dvy = (vy - p[1]) * inv[1];
            k.smooth += dvy * dvy;
            self.x += (v * self.cos - vy * self.sin) * dt;
            self.y += (v * self.sin + vy * self.cos) * dt;
        } else {
            self.x += v * self.cos * dt;
            self.y += v * self.sin * dt;
        }
        self.prev = [v, vy, w];
        self.yaw += w * dt;
        if plan.exact_trig {
            (self.sin, self.cos) = self.yaw.sin_cos();
        } else {
            (self.cos, self.sin) = rotate_small(self.cos, self.sin, w * dt);
        }

        // The point in the window: bilinear stage cost and the nearest cell's collision.
        let uu = self.x * plan.inv_res + plan.off_u;
        let vv = self.y * plan.inv_res + plan.off_v;
        let width = fields.width;
        let inside =
            uu >= 0.0 && vv >= 0.0 && uu < (width - 1) as f32 && vv < (fields.height - 1) as f32;
        let (uu, vv) = if inside { (uu, vv) } else { (0.0, 0.0) };
        let (iu, iv) = (uu as usize, vv as usize);
        let (fx, fy) = (uu - iu as f32, vv - iv as f32);
        let i = iv * width + iu;
        let f = &fields.stage;
        let top = f[i] + fx * (f[i + 1] - f[i]);
        let bottom = f[i + width] + fx * (f[i + width + 1] - f[i + width]);
        let s = top + fy * (bottom - top);
        k.stage += if inside { s } else { 0.0 };
        let near = i + usize::from(fx >= 0.5) + if fy >= 0.5 { width } else { 0 };
        k.hits += u32::from(fields.collide[near] != 0 || !inside);
        (self.inside, self.near) = (inside, near);
        if plan.goal_weight > 0.0 {
            k.goal += dist(self.x - plan.goal.0, self.y - plan.goal.1);
        }
        if plan.heading_weight > 0.0 {
            k.head += wrapped_angle_magnitude_f32(self.yaw - plan.goal_yaw);
        }
        [v, vy, w]
    }

    fn cost(mut self, plan: &RolloutPlan<'_>, fields: &CriticFields) -> (f32, u32) {
        self.terms.reached = if self.inside { fields.path_progress[self.near] } else { 0.0 };
        (total_cost(plan, self.terms), self.terms.hits)
    }
}

/// As the fused kernel: every sample of one chunk, one after the other.
pub(crate) fn rollout_chunk(
    plan: &RolloutPlan<'_>,
    fields: &CriticFields,
    key: NoiseKey,
    controls: &mut [f32],
    costs: &mut [f32],
    collisions: &mut [u32],
) {
    let c = if plan.holonomic { 3 } else { 2 };
    let hold = plan.noise_hold;
    let periods = plan.steps.div_ceil(hold);
    let sequences = controls.chunks_mut(plan.steps * c);
    for (s, ((seq, cost), hits)) in sequences.zip(costs.iter_mut()).zip(collisions).enumerate() {
        let mut sample = SampleState::start(plan);
        for period in 0..periods {
            let held = normals(key, s, period, plan.holonomic);
            for t in period * hold..((period + 1) * hold).min(plan.steps) {
                let [v, vy, w] = sample.step(plan, fields, t, held);
                let o = t * c;
                seq[o] = v;
                if plan.holonomic {
                    seq[o + 1] = vy;
                    seq[o + 2] = w;
                } else {
                    seq[o + 1] = w;
                }
            }
        }
        (*cost, *hits) = sample.cost(plan, fields);
    }
}
