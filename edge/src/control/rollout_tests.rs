//! The fused kernel (portable and AVX2 builds) against the scalar kernel on random
//! fields and plans: the same controls, costs and collision counts, bit for bit, for both
//! models, both rotations, every hold length, short blocks and points leaving the window.

use rand::{Rng, SeedableRng, rngs::SmallRng};

use crate::control::noise::{CHUNK_SAMPLES, chunk_key};

use super::*;
use crate::control::model::{AccelLimits, MotionModel, VelocityLimits};
use crate::control::rollout_scalar;

fn random_fields(rng: &mut SmallRng) -> CriticFields {
    let mut f = CriticFields::default();
    f.width = rng.random_range(2..40);
    f.height = rng.random_range(2..40);
    let n = f.width * f.height;
    f.stage = (0..n).map(|_| rng.random_range(0.0..2.0)).collect();
    f.collide = (0..n).map(|_| u8::from(rng.random_bool(0.1))).collect();
    f.path_progress = (0..n).map(|_| rng.random_range(0.0..3.0)).collect();
    f
}

/// A random plan whose robot starts anywhere in (or a little outside) the window.
fn random_plan<'a>(
    rng: &mut SmallRng,
    fields: &CriticFields,
    nominal: &'a mut Vec<[f32; 3]>,
) -> RolloutPlan<'a> {
    let holonomic = rng.random_bool(0.5);
    let model = if holonomic { MotionModel::Holonomic } else { MotionModel::Unicycle };
    let dt: f64 = rng.random_range(0.02..0.2);
    let velocity = VelocityLimits {
        vx_min: -rng.random_range(0.0..0.5),
        vx_max: rng.random_range(0.1..1.0),
        vy_max: rng.random_range(0.0..0.6),
        w_max: rng.random_range(0.5..5.0),
    };
    let accel = AccelLimits {
        ax_max: rng.random_range(0.5..5.0),
        ay_max: rng.random_range(0.5..5.0),
        aw_max: rng.random_range(0.5..8.0),
    };
    let bounds = ChannelBounds::new(model, &velocity, &accel, dt);
    let steps = rng.random_range(1..90);
    nominal.clear();
    let in_box = |rng: &mut SmallRng| -> [f32; 3] {
        std::array::from_fn(|ch| rng.random_range(bounds.lo[ch]..=bounds.hi[ch]))
    };
    nominal.extend((0..steps).map(|_| in_box(rng)));
    let previous = in_box(rng);
    let res: f32 = rng.random_range(0.02..0.2);
    let weight =
        |rng: &mut SmallRng| if rng.random_bool(0.3) { 0.0 } else { rng.random_range(0.0..5.0) };
    RolloutPlan {
        steps,
        holonomic,
        dt: dt as f32,
        bounds,
        noise_std: [
            rng.random_range(0.0..0.5),
            if holonomic { rng.random_range(0.0..0.5) } else { 0.0 },
            rng.random_range(0.0..1.0),
        ],
        noise_hold: rng.random_range(1..=steps.min(7)),
        gamma_scale: [
            rng.random_range(0.0..1.0),
            rng.random_range(0.0..1.0),
            rng.random_range(0.0..1.0),
        ],
        nominal,
        previous,
        yaw0: rng.random_range(-3.1..3.1),
        exact_trig: rng.random_bool(0.3),
        inv_res: 1.0 / res,
        off_u: rng.random_range(-2.0..fields.width as f32 + 1.0),
        off_v: rng.random_range(-2.0..fields.height as f32 + 1.0),
        goal: (rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0)),
        goal_weight: weight(rng),
        goal_yaw: rng.random_range(-3.1..3.1),
        heading_weight: weight(rng),
        progress_cap: rng.random_range(0.1..3.0),
        follow_weight: weight(rng),
        smooth_weight: weight(rng),
        inv_step: bounds.step.map(|s| 1.0 / s),
        forward_weight: weight(rng),
        collision_cost: rng.random_range(0.0..1e4),
    }
}

/// Controls, costs and collisions of `samples` samples of one chunk, as bits.
type ChunkResult = (Vec<u32>, Vec<u32>, Vec<u32>);

fn run(
    plan: &RolloutPlan<'_>,
    fields: &CriticFields,
    samples: usize,
    seed: u64,
    kernel: impl Fn(&RolloutPlan<'_>, &CriticFields, NoiseKey, &mut [f32], &mut [f32], &mut [u32]),
) -> ChunkResult {
    let c = if plan.holonomic { 3 } else { 2 };
    let mut controls = vec![f32::NAN; samples * plan.steps * c];
    let mut costs = vec![f32::NAN; samples];
    let mut collisions = vec![u32::MAX; samples];
    kernel(plan, fields, chunk_key(seed, 0, 1), &mut controls, &mut costs, &mut collisions);
    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    (bits(&controls), bits(&costs), collisions)
}

#[test]
fn fused_kernel_matches_the_scalar_kernel_bit_for_bit() {
    let mut rng = SmallRng::seed_from_u64(17);
    let mut nominal = Vec::new();
    let mut outside = 0usize;
    for case in 0..300 {
        let fields = random_fields(&mut rng);
        let plan = random_plan(&mut rng, &fields, &mut nominal);
        let samples = rng.random_range(1..=CHUNK_SAMPLES);
        let seed = rng.random();
        let scalar = run(&plan, &fields, samples, seed, rollout_scalar::rollout_chunk);
        let portable = run(&plan, &fields, samples, seed, fused_chunk_portable);
        assert_eq!(portable, scalar, "case {case}: portable build of the fused kernel");
        let dispatched = run(&plan, &fields, samples, seed, fused_chunk);
        assert_eq!(dispatched, scalar, "case {case}: fused kernel as dispatched");
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2.
            let avx2 = run(&plan, &fields, samples, seed, |p, f, r, c, k, h| unsafe {
                fused_chunk_avx2(p, f, r, c, k, h)
            });
            assert_eq!(avx2, scalar, "case {case}: AVX2 build of the fused kernel");
        }
        // Every sample's controls were written, and its cost is a number.
        assert!(scalar.0.iter().chain(&scalar.1).all(|&b| !f32::from_bits(b).is_nan()));
        outside += usize::from(scalar.2.iter().any(|&h| h as usize == plan.steps));
    }
    // Some cases had samples with every point outside the window or colliding.
    assert!(outside > 0);
}
