//! The fused kernel's block of eight samples written with AVX2 intrinsics: one register
//! per quantity, the window lookup and the bilinear gathers vectorised, and the arithmetic
//! of `rollout_scalar` operation for operation (no FMA), so the results are the same bits.

use std::arch::x86_64::*;

use lac_shared::geometry::wrapped_angle_magnitude_f32;

use super::{BlockTotals, FieldView, LANES, RolloutPlan};
use crate::control::noise::NoiseKey;
use crate::control::noise_avx2;

/// Lanes of a register as an array.
#[inline(always)]
fn lanes(a: __m256) -> [f32; LANES] {
    // SAFETY: `__m256` and `[f32; 8]` have the same size and every bit pattern is valid.
    unsafe { std::mem::transmute::<__m256, [f32; LANES]>(a) }
}

#[inline(always)]
fn int_lanes(a: __m256i) -> [u32; LANES] {
    // SAFETY: as for `lanes`.
    unsafe { std::mem::transmute::<__m256i, [u32; LANES]>(a) }
}

#[inline(always)]
fn from_lanes(a: [f32; LANES]) -> __m256 {
    // SAFETY: as for `lanes`.
    unsafe { std::mem::transmute::<[f32; LANES], __m256>(a) }
}

/// `bound_lane` on eight lanes: `max_ps(a, b)` is `if a > b { a } else { b }` and
/// `min_ps(a, b)` is `if a < b { a } else { b }`, exactly `fmax` and `fmin`.
#[inline]
#[target_feature(enable = "avx2")]
fn bound(want: __m256, prev: __m256, lo: __m256, hi: __m256, step: __m256) -> __m256 {
    let boxed = _mm256_min_ps(_mm256_max_ps(want, lo), hi);
    _mm256_min_ps(_mm256_max_ps(boxed, _mm256_sub_ps(prev, step)), _mm256_add_ps(prev, step))
}

/// `rotate_small` on eight lanes.
#[inline]
#[target_feature(enable = "avx2")]
fn rotate(c: __m256, s: __m256, a: __m256) -> (__m256, __m256) {
    let (mul, add, sub, set) = (_mm256_mul_ps, _mm256_add_ps, _mm256_sub_ps, _mm256_set1_ps);
    let one = set(1.0);
    let a2 = mul(a, a);
    let ca =
        sub(one, mul(a2, sub(set(0.5), mul(a2, sub(set(1.0 / 24.0), mul(a2, set(1.0 / 720.0)))))));
    let sa = mul(
        a,
        sub(
            one,
            mul(
                a2,
                sub(set(1.0 / 6.0), mul(a2, sub(set(1.0 / 120.0), mul(a2, set(1.0 / 5040.0))))),
            ),
        ),
    );
    (sub(mul(c, ca), mul(s, sa)), add(mul(s, ca), mul(c, sa)))
}

/// Writes each lane's `(v, w)` at step `t` of its sequence (`out + lane * per_sample + 2 t`),
/// two lanes per 128-bit half, as 64-bit stores.
///
/// # Safety
/// `out` must be valid for writes of eight sequences of `per_sample >= 2 (t + 1)` values.
#[inline]
#[target_feature(enable = "avx2")]
unsafe fn store_pairs(out: *mut f32, per_sample: usize, t: usize, v: __m256, w: __m256) {
    // v0 w0 v1 w1 | v4 w4 v5 w5 and v2 w2 v3 w3 | v6 w6 v7 w7.
    let (lo, hi) = (_mm256_unpacklo_ps(v, w), _mm256_unpackhi_ps(v, w));
    let halves = [
        _mm256_castps256_ps128(lo),
        _mm256_castps256_ps128(hi),
        _mm256_extractf128_ps::<1>(lo),
        _mm256_extractf128_ps::<1>(hi),
    ];
    for (k, h) in halves.into_iter().enumerate() {
        let d = _mm_castps_pd(h);
        let (first, second) = (_mm_cvtsd_f64(d), _mm_cvtsd_f64(_mm_unpackhi_pd(d, d)));
        // SAFETY: lanes `2k` and `2k + 1` are below eight, `2 t + 1 < per_sample`.
        unsafe {
            let p = out.add(2 * k * per_sample + 2 * t);
            std::ptr::write_unaligned(p.cast::<f64>(), first);
            std::ptr::write_unaligned(p.add(per_sample).cast::<f64>(), second);
        }
    }
}

/// Up to eight samples at once, samples `first..` of the chunk, as `fused_block`.
#[target_feature(enable = "avx2")]
pub(super) fn block<const HOLO: bool>(
    plan: &RolloutPlan<'_>,
    f: &FieldView<'_>,
    key: NoiseKey,
    first: usize,
    controls: &mut [f32],
    costs: &mut [f32],
    collisions: &mut [u32],
) {
    let (mul, add, sub, set) = (_mm256_mul_ps, _mm256_add_ps, _mm256_sub_ps, _mm256_set1_ps);
    let c = if HOLO { 3 } else { 2 };
    let per_sample = plan.steps * c;
    let n = costs.len().min(LANES);
    let full = n == LANES && controls.len() >= LANES * per_sample;
    let b = &plan.bounds;
    let (sd, gs, inv) = (plan.noise_std, plan.gamma_scale, plan.inv_step);
    let dt = set(plan.dt);
    let splat = |a: [f32; 3]| [set(a[0]), set(a[1]), set(a[2])];
    let (lo, hi, step) = (splat(b.lo), splat(b.hi), splat(b.step));
    let (sdv, invv) = (splat(sd), splat(inv));
    let (inv_res, off_u, off_v) = (set(plan.inv_res), set(plan.off_u), set(plan.off_v));
    let (u_max, v_max) = (set(f.u_max), set(f.v_max));
    let width = _mm256_set1_epi32(f.width as i32);
    let half = set(0.5);
    let one_i = _mm256_set1_epi32(1);
    let neg_zero = set(-0.0);
    let zero = _mm256_setzero_ps();
    let (goal_x, goal_y) = (set(plan.goal.0), set(plan.goal.1));
    let (s0, c0) = plan.yaw0.sin_cos();

    let (mut pv, mut pvy, mut pw) =
        (set(plan.previous[0]), set(plan.previous[1]), set(plan.previous[2]));
    let (mut x, mut y, mut yaw) = (zero, zero, set(plan.yaw0));
    let (mut cs, mut sn) = (set(c0), set(s0));
    let (mut stage, mut goal, mut head, mut smooth, mut fwd, mut gamma) =
        (zero, zero, zero, zero, zero, zero);
    let mut hits = _mm256_setzero_si256();
    let mut inside = zero;
    let mut near = _mm256_setzero_si256();
    let stage_ptr = f.stage.as_ptr();
    let w_us = f.width;

    let hold = plan.noise_hold;
    let periods = plan.steps.div_ceil(hold);
    for period in 0..periods {
        let [nv, nvy, nw] = noise_avx2::normals(key, first, period, HOLO);
        for t in period * hold..((period + 1) * hold).min(plan.steps) {
            let u = plan.nominal[t];
            let (u0, u1, u2) = (set(u[0]), set(u[1]), set(u[2]));
            let (g0, g1, g2) = (set(gs[0] * u[0]), set(gs[1] * u[1]), set(gs[2] * u[2]));
            let v = bound(add(u0, mul(nv, sdv[0])), pv, lo[0], hi[0], step[0]);
            let w = bound(add(u2, mul(nw, sdv[2])), pw, lo[2], hi[2], step[2]);
            gamma = add(gamma, add(mul(g0, sub(v, u0)), mul(g2, sub(w, u2))));
            let (dv, dw) = (mul(sub(v, pv), invv[0]), mul(sub(w, pw), invv[2]));
            smooth = add(smooth, add(mul(dv, dv), mul(dw, dw)));
            fwd = add(fwd, _mm256_max_ps(_mm256_xor_ps(v, neg_zero), zero));
            let mut vy = zero;
            if HOLO {
                vy = bound(add(u1, mul(nvy, sdv[1])), pvy, lo[1], hi[1], step[1]);
                gamma = add(gamma, mul(g1, sub(vy, u1)));
                let dvy = mul(sub(vy, pvy), invv[1]);
                smooth = add(smooth, mul(dvy, dvy));
                pvy = vy;
                x = add(x, mul(sub(mul(v, cs), mul(vy, sn)), dt));
                y = add(y, mul(add(mul(v, sn), mul(vy, cs)), dt));
            } else {
                x = add(x, mul(mul(v, cs), dt));
                y = add(y, mul(mul(v, sn), dt));
            }
            pv = v;
            pw = w;
            let wdt = mul(w, dt);
            yaw = add(yaw, wdt);
            if plan.exact_trig {
                let (mut s, mut co) = ([0.0f32; LANES], [0.0f32; LANES]);
                for (l, a) in lanes(yaw).into_iter().enumerate() {
                    (s[l], co[l]) = a.sin_cos();
                }
                (sn, cs) = (from_lanes(s), from_lanes(co));
            } else {
                (cs, sn) = rotate(cs, sn, wdt);
            }
            if !HOLO && full {
                // SAFETY: `full`: `controls` holds eight sequences of `per_sample` values.
                unsafe { store_pairs(controls.as_mut_ptr(), per_sample, t, v, w) };
            } else {
                let (va, vya, wa) = (lanes(v), lanes(vy), lanes(w));
                for l in 0..n {
                    let o = l * per_sample + t * c;
                    controls[o] = va[l];
                    if HOLO {
                        controls[o + 1] = vya[l];
                        controls[o + 2] = wa[l];
                    } else {
                        controls[o + 1] = wa[l];
                    }
                }
            }

            // The window cell and fractions, as `FieldView::locate` and `nearest`.
            let uu = add(mul(x, inv_res), off_u);
            let vv = add(mul(y, inv_res), off_v);
            let ok = _mm256_and_ps(
                _mm256_and_ps(
                    _mm256_cmp_ps::<_CMP_GE_OQ>(uu, zero),
                    _mm256_cmp_ps::<_CMP_GE_OQ>(vv, zero),
                ),
                _mm256_and_ps(
                    _mm256_cmp_ps::<_CMP_LT_OQ>(uu, u_max),
                    _mm256_cmp_ps::<_CMP_LT_OQ>(vv, v_max),
                ),
            );
            let (uu, vv) = (_mm256_and_ps(ok, uu), _mm256_and_ps(ok, vv));
            // In range [0, width - 1) and [0, height - 1): truncation is `as i32`.
            let (iu, iv) = (_mm256_cvttps_epi32(uu), _mm256_cvttps_epi32(vv));
            let fx = sub(uu, _mm256_cvtepi32_ps(iu));
            let fy = sub(vv, _mm256_cvtepi32_ps(iv));
            let idx = _mm256_add_epi32(_mm256_mullo_epi32(iv, width), iu);
            let right =
                _mm256_and_si256(_mm256_castps_si256(_mm256_cmp_ps::<_CMP_GE_OQ>(fx, half)), one_i);
            let up =
                _mm256_and_si256(_mm256_castps_si256(_mm256_cmp_ps::<_CMP_GE_OQ>(fy, half)), width);
            near = _mm256_add_epi32(_mm256_add_epi32(idx, right), up);
            inside = ok;

            // SAFETY: as in `FieldView::gather`: every index `i` has `i + width + 1` inside
            // the stage field, which `FieldView::new` checked holds `width * height` values,
            // and the nearest cell is one of the four around `i`.
            let (a, bb, cc, d, lethal) = unsafe {
                // Each lane's four corners as (i, i + 1, i + width, i + width + 1): two
                // 64-bit loads per lane (cheaper than four gathers), then a transpose.
                let ix = int_lanes(idx);
                let quad = |l: usize| {
                    let p = stage_ptr.add(ix[l] as usize);
                    let low = std::ptr::read_unaligned(p.cast::<f64>());
                    let high = std::ptr::read_unaligned(p.add(w_us).cast::<f64>());
                    _mm_castpd_ps(_mm_set_pd(high, low))
                };
                let (r0, r1) =
                    (_mm256_set_m128(quad(4), quad(0)), _mm256_set_m128(quad(5), quad(1)));
                let (r2, r3) =
                    (_mm256_set_m128(quad(6), quad(2)), _mm256_set_m128(quad(7), quad(3)));
                let (t0, t1) = (_mm256_unpacklo_ps(r0, r1), _mm256_unpacklo_ps(r2, r3));
                let (t2, t3) = (_mm256_unpackhi_ps(r0, r1), _mm256_unpackhi_ps(r2, r3));
                let a = _mm256_castpd_ps(_mm256_unpacklo_pd(
                    _mm256_castps_pd(t0),
                    _mm256_castps_pd(t1),
                ));
                let bb = _mm256_castpd_ps(_mm256_unpackhi_pd(
                    _mm256_castps_pd(t0),
                    _mm256_castps_pd(t1),
                ));
                let cc = _mm256_castpd_ps(_mm256_unpacklo_pd(
                    _mm256_castps_pd(t2),
                    _mm256_castps_pd(t3),
                ));
                let d = _mm256_castpd_ps(_mm256_unpackhi_pd(
                    _mm256_castps_pd(t2),
                    _mm256_castps_pd(t3),
                ));
                let k = int_lanes(near);
                let mut lethal = [0i32; LANES];
                for l in 0..LANES {
                    lethal[l] = -i32::from(*f.collide.get_unchecked(k[l] as usize) != 0);
                }
                (a, bb, cc, d, _mm256_loadu_si256(lethal.as_ptr().cast()))
            };
            let bad = _mm256_or_si256(
                lethal,
                _mm256_andnot_si256(_mm256_castps_si256(ok), _mm256_set1_epi32(-1)),
            );
            hits = _mm256_sub_epi32(hits, bad);
            let top = add(a, mul(fx, sub(bb, a)));
            let bottom = add(cc, mul(fx, sub(d, cc)));
            let s = add(top, mul(fy, sub(bottom, top)));
            stage = add(stage, _mm256_and_ps(ok, s));
            if plan.goal_weight > 0.0 {
                let (dx, dy) = (sub(x, goal_x), sub(y, goal_y));
                goal = add(goal, _mm256_sqrt_ps(add(mul(dx, dx), mul(dy, dy))));
            }
            if plan.heading_weight > 0.0 {
                let mut e = lanes(yaw);
                for a in &mut e {
                    *a = wrapped_angle_magnitude_f32(*a - plan.goal_yaw);
                }
                head = add(head, from_lanes(e));
            }
        }
    }
    let (stage, goal, head, smooth, fwd, gamma) =
        (lanes(stage), lanes(goal), lanes(head), lanes(smooth), lanes(fwd), lanes(gamma));
    let (hits, near) = (int_lanes(hits), int_lanes(near));
    let inside = int_lanes(_mm256_castps_si256(inside)).map(|mask| mask != 0);
    let totals = BlockTotals { stage, hits, goal, head, smooth, fwd, gamma, near, inside };
    totals.write(plan, f, &mut costs[..n], &mut collisions[..n]);
}
