//! Each perception error with a fixed seed has the expected statistics over many draws
//! (rates within a binomial confidence band, anxiety kept within 1..3, morphology equal
//! to a brute-force definition, depth noise growing with range squared, odometry error
//! growing with distance), and `perfect` leaves a frame exactly as rendered.

use lac_reason::oracle_answer::{Finding, SceneReading};
use lac_sim::perception::PerceptionProfile;
use lac_sim::perception::depth_errors;
use lac_sim::perception::mask_errors::{self, LabelImageMut, head_noun, morph_instance};
use lac_sim::perception::odometry::DriftingOdometry;
use lac_sim::perception::profile::{
    DepthErrorParams, LatencyModel, MaskErrorParams, OdometryParams, VlmErrorParams,
};
use lac_sim::perception::vlm_errors::{off_by_one, perturb, sample_latency};
use lac_sim::{Pose2, Renderer, Scenario};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

const DRAWS: usize = 20_000;

/// |observed rate - p| within 4.5 standard errors of a binomial(n, p).
fn assert_rate(hits: usize, n: usize, p: f64, what: &str) {
    let observed = hits as f64 / n as f64;
    let band = 4.5 * (p * (1.0 - p) / n as f64).sqrt() + 1e-12;
    assert!((observed - p).abs() <= band, "{what}: {observed} vs {p} (band {band})");
}

fn finding(label: &str, anxiety: u8, synonyms: &[&str]) -> Finding {
    Finding {
        label: label.into(),
        anxiety,
        reasoning: "r".into(),
        synonyms: synonyms.iter().map(|s| s.to_string()).collect(),
        reach_m: None,
    }
}

fn reading() -> SceneReading {
    SceneReading {
        object_list: vec!["closed door".into(), "desk".into(), "plant".into()],
        hazards: vec![
            finding("closed door", 2, &["door", "closed doors"]),
            finding("chair", 3, &[]),
        ],
        harmless: vec!["desk".into(), "plant".into()],
    }
}

#[test]
fn vlm_misses_and_false_hazards_happen_at_their_rates() {
    let params = VlmErrorParams { miss_rate: 0.15, false_hazard_rate: 0.1, ..Default::default() };
    let mut rng = SmallRng::seed_from_u64(1);
    let (mut missed, mut false_named) = (0, 0);
    for _ in 0..DRAWS {
        let (seen, _) = perturb(&params, &reading(), &mut rng);
        missed += 2 - seen
            .hazards
            .iter()
            .filter(|h| h.label == "closed door" || h.label == "chair")
            .count();
        let extra: Vec<_> =
            seen.hazards.iter().filter(|h| h.label == "desk" || h.label == "plant").collect();
        assert!(extra.len() <= 1);
        assert!(extra.iter().all(|h| (1..=3).contains(&h.anxiety)));
        false_named += extra.len();
    }
    assert_rate(missed, 2 * DRAWS, 0.15, "miss");
    assert_rate(false_named, DRAWS, 0.1, "false hazard");
}

#[test]
fn anxiety_off_by_one_stays_within_one_to_three() {
    assert_eq!([off_by_one(1, true), off_by_one(1, false)], [2, 2]);
    assert_eq!([off_by_one(2, true), off_by_one(2, false)], [3, 1]);
    assert_eq!([off_by_one(3, true), off_by_one(3, false)], [2, 2]);
    let params = VlmErrorParams { anxiety_off_by_one_rate: 0.2, ..Default::default() };
    let mut rng = SmallRng::seed_from_u64(2);
    let mut changed = 0;
    for _ in 0..DRAWS {
        let (seen, _) = perturb(&params, &reading(), &mut rng);
        for (before, after) in reading().hazards.iter().zip(&seen.hazards) {
            assert!((1..=3).contains(&after.anxiety));
            let d = i32::from(after.anxiety) - i32::from(before.anxiety);
            assert!(d.abs() <= 1);
            changed += usize::from(d != 0);
        }
    }
    assert_rate(changed, 2 * DRAWS, 0.2, "off by one");
}

#[test]
fn paraphrases_come_from_the_synonyms() {
    let params = VlmErrorParams { paraphrase_rate: 0.3, ..Default::default() };
    let mut rng = SmallRng::seed_from_u64(3);
    let mut paraphrased = 0;
    for _ in 0..DRAWS {
        let (seen, _) = perturb(&params, &reading(), &mut rng);
        let door = &seen.hazards[0].label;
        assert!(["closed door", "door", "closed doors"].contains(&door.as_str()), "{door}");
        paraphrased += usize::from(door != "closed door");
        assert_eq!(seen.hazards[1].label, "chair", "no synonyms, no paraphrase");
    }
    assert_rate(paraphrased, DRAWS, 0.3, "paraphrase");
}

#[test]
fn latency_is_uniform_or_lognormal_around_the_median() {
    let mut rng = SmallRng::seed_from_u64(4);
    let uniform = VlmErrorParams::default();
    let draws: Vec<f64> =
        (0..DRAWS).map(|_| sample_latency(&uniform, 4.0, 0.5, &mut rng)).collect();
    assert!(draws.iter().all(|l| (3.5..=4.5).contains(l)));
    let lognormal = VlmErrorParams {
        latency: LatencyModel::Lognormal,
        latency_log_sigma: 0.35,
        ..Default::default()
    };
    let mut logs: Vec<f64> =
        (0..DRAWS).map(|_| sample_latency(&lognormal, 4.0, 0.5, &mut rng).ln()).collect();
    logs.sort_by(f64::total_cmp);
    let median = logs[DRAWS / 2].exp();
    let mean = logs.iter().sum::<f64>() / DRAWS as f64;
    let std = (logs.iter().map(|l| (l - mean).powi(2)).sum::<f64>() / DRAWS as f64).sqrt();
    assert!((median - 4.0).abs() < 0.05, "median {median}");
    assert!((std - 0.35).abs() < 0.01, "log std {std}");
}

/// Erosion or dilation by the definition: a square window of half-width k clipped at
/// the image border.
fn brute_force_morph(ids: &[u16], w: usize, h: usize, id: u16, offset: i32) -> Vec<u16> {
    let k = offset.unsigned_abs() as i64;
    let mut out = ids.to_vec();
    for v in 0..h as i64 {
        for u in 0..w as i64 {
            let mut all = true;
            let mut any = false;
            for dv in -k..=k {
                for du in -k..=k {
                    let (x, y) = (u + du, v + dv);
                    if x < 0 || y < 0 || x >= w as i64 || y >= h as i64 {
                        continue;
                    }
                    let is = ids[y as usize * w + x as usize] == id;
                    all &= is;
                    any |= is;
                }
            }
            let p = v as usize * w + u as usize;
            if offset < 0 && ids[p] == id && !all {
                out[p] = 0;
            }
            if offset > 0 && ids[p] == 0 && any {
                out[p] = id;
            }
        }
    }
    out
}

#[test]
fn erosion_and_dilation_equal_the_brute_force_definition() {
    let mut rng = SmallRng::seed_from_u64(5);
    for case in 0..300 {
        let (w, h) = (rng.random_range(1..30usize), rng.random_range(1..24usize));
        // Random rectangles of ids 1..3 over a background of 0.
        let mut ids = vec![0u16; w * h];
        for _ in 0..rng.random_range(0..6) {
            let id = rng.random_range(1..=3u16);
            let (u0, v0) = (rng.random_range(0..w), rng.random_range(0..h));
            let (u1, v1) = (rng.random_range(u0..w), rng.random_range(v0..h));
            for v in v0..=v1 {
                for u in u0..=u1 {
                    if rng.random_bool(0.9) {
                        ids[v * w + u] = id;
                    }
                }
            }
        }
        let id = rng.random_range(1..=3u16);
        let offset = rng.random_range(-4..=4);
        let expected = brute_force_morph(&ids, w, h, id, offset);
        morph_instance(&mut ids, w, h, id, offset);
        assert_eq!(ids, expected, "case {case}: {w}x{h}, id {id}, offset {offset}");
    }
}

fn label_image(w: usize, h: usize) -> (Vec<u16>, Vec<(u16, String)>) {
    let mut ids = vec![0u16; w * h];
    for v in 10..30 {
        for u in 10..40 {
            ids[v * w + u] = 1;
        }
    }
    (ids, vec![(1, "closed door".to_string()), (2, "chair with a seated person".to_string())])
}

#[test]
fn segmentation_misses_frames_and_renames_instances_at_their_rates() {
    assert_eq!(head_noun("closed door"), "door");
    assert_eq!(head_noun("chair with a seated person"), "chair");
    assert_eq!(head_noun("Danger Sign"), "sign");
    assert_eq!(head_noun("desk"), "desk");
    let params = MaskErrorParams {
        frame_miss_rate: 0.1,
        label_mismatch_rate: 0.25,
        false_blob_rate: 0.05,
        false_blob_radius_px: 3,
        ..Default::default()
    };
    let mut rng = SmallRng::seed_from_u64(6);
    let (n, mut missed, mut renamed, mut renames_possible, mut blobs) = (4000, 0, 0, 0, 0);
    for _ in 0..n {
        let (mut ids, mut names) = label_image(64, 48);
        let before = ids.clone();
        mask_errors::apply(
            &params,
            LabelImageMut { ids: &mut ids, width: 64, height: 48, names: &mut names },
            &mut rng,
        );
        if ids.iter().all(|&i| i == 0) {
            missed += 1;
            continue;
        }
        renames_possible += 2;
        renamed += usize::from(names[0].1 == "door") + usize::from(names[1].1 == "chair");
        let changed = ids.iter().zip(&before).filter(|(a, b)| a != b).count();
        // A disc of radius 3 has 29 pixels; inside the door rectangle it changes none.
        assert!(changed <= 29, "{changed}");
        blobs += usize::from(changed > 0);
    }
    assert_rate(missed, n, 0.1, "frame miss");
    assert_rate(renamed, renames_possible, 0.25, "label mismatch");
    // A blob is seen unless it lands wholly on pixels that already carry its id.
    assert!(blobs as f64 <= (n - missed) as f64 * 0.05 + 4.5 * (n as f64 * 0.05).sqrt());
    assert!(blobs as f64 >= (n - missed) as f64 * 0.05 * 0.5);
}

#[test]
fn depth_noise_grows_with_range_squared_and_holes_appear_at_their_rate() {
    let params =
        DepthErrorParams { noise_base_m: 0.0012, noise_quadratic_per_m: 0.0019, hole_rate: 0.03 };
    let mut rng = SmallRng::seed_from_u64(7);
    for z in [1.0f64, 2.0, 3.0, 4.0, 6.0] {
        let mut depth = vec![(z * 1000.0) as u16; 50_000];
        depth_errors::apply(&params, &mut depth, &mut rng);
        let holes = depth.iter().filter(|&&d| d == 0).count();
        assert_rate(holes, depth.len(), 0.03, "holes");
        let valid: Vec<f64> =
            depth.iter().filter(|&&d| d > 0).map(|&d| f64::from(d) / 1000.0).collect();
        let mean = valid.iter().sum::<f64>() / valid.len() as f64;
        let std =
            (valid.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / valid.len() as f64).sqrt();
        let expected = 0.0012 + 0.0019 * z * z;
        // Millimetre rounding adds 1/12 mm^2 of variance.
        let expected = (expected * expected + 1e-6 / 12.0).sqrt();
        assert!((std / expected - 1.0).abs() < 0.03, "z {z}: std {std} vs {expected}");
        assert!((mean - z).abs() < 4.0 * expected / (valid.len() as f64).sqrt() + 5e-4);
    }
}

#[test]
fn odometry_error_grows_with_distance() {
    // Fixed errors: closed forms along a straight line.
    let mut odometry = DriftingOdometry::with_errors(0.02, 0.0);
    let mut last = Pose2::default();
    for i in 0..=1000 {
        last = odometry.update(Pose2::new(i as f64 * 0.01, 0.0, 0.0));
    }
    assert!((last.x - 10.0 * 1.02).abs() < 1e-9 && last.y.abs() < 1e-12);
    let mut odometry = DriftingOdometry::with_errors(0.0, 0.01);
    for i in 0..=1000 {
        last = odometry.update(Pose2::new(i as f64 * 0.01, 0.0, 0.0));
    }
    assert!((last.yaw - 0.1).abs() < 1e-9, "heading error = drift x distance: {}", last.yaw);
    // Drawn errors: the spread of the relative error is the scale error's std.
    let params = OdometryParams { scale_error_std: 0.02, heading_drift_std_rad_per_m: 0.0 };
    let mut rng = SmallRng::seed_from_u64(8);
    let n = 4000;
    let errors: Vec<f64> = (0..n)
        .map(|_| {
            let mut odometry = DriftingOdometry::new(&params, &mut rng);
            let mut p = Pose2::default();
            for i in 0..=50 {
                p = odometry.update(Pose2::new(0.5 + i as f64 * 0.1, 1.0, 0.0));
            }
            (p.x - 5.5) / 5.0
        })
        .collect();
    let std = (errors.iter().map(|e| e * e).sum::<f64>() / n as f64).sqrt();
    assert!((std / 0.02 - 1.0).abs() < 0.05, "relative error std {std}");
}

#[test]
fn perfect_leaves_a_frame_as_rendered() {
    let scenario = Scenario::builtin("dynamic_door").unwrap();
    let stepper = lac_sim::stepper::WorldStepper::new(&scenario, 0, Default::default()).unwrap();
    let renderer = Renderer::new(Default::default()).unwrap();
    let rendered = renderer.render_robot(stepper.world(), stepper.robot(), 3);
    let mut degraded = rendered.clone();
    let perception = lac_sim::perception::RunPerception::new(&PerceptionProfile::perfect(), 9);
    perception.degrade_frame(&mut degraded);
    assert_eq!(degraded, rendered);
    let mut realistic = rendered.clone();
    lac_sim::perception::RunPerception::new(&PerceptionProfile::realistic(), 9)
        .degrade_frame(&mut realistic);
    assert_ne!(realistic.depth_mm, rendered.depth_mm);
    assert_eq!(realistic.annotations, rendered.annotations, "ground truth stays exact");
}
