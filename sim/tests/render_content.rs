//! What the camera shows beyond geometry: sign text readable from both sides (sampled at
//! the font's cell centres against the bitmap itself), shading, and depth noise
//! statistics and reproducibility.

mod common;

use common::{camera, mount, scenario};
use font8x8::legacy::BASIC_LEGACY;
use lac_sim::{Pose2, RenderedFrame, Renderer};

const SIGN: &str = r#"
[[objects]]
name = "sign"
label = "sign"
shape = { type = "box", size = [0.1, 0.8] }
position = [3.0, 0.0]
yaw_deg = 180.0
z = [0.2, 1.0]
color = [235, 235, 235]
sign = { text = "FR", text_color = [0, 0, 0], faces = "both" }
"#;

fn luminance(frame: &RenderedFrame, u: f64, v: f64) -> f64 {
    let c = frame.rgb_at(u.round() as u32, v.round() as u32).unwrap();
    (f64::from(c[0]) + f64::from(c[1]) + f64::from(c[2])) / 3.0
}

/// Checks every font cell of "FR" on the sign face at world x = `face_x`, seen by a level
/// camera at height 0.6 on the x axis looking towards the sign.
fn check_text(frame: &RenderedFrame, face_x: f64, cam_x: f64, looking_positive_x: bool) {
    // Layout: 2 glyphs of 8 columns; module = min(0.88 * 0.8 / 16, 0.88 * 0.8 / 8).
    let module = 0.88 * 0.8 / 16.0;
    let left_margin = 0.5 * (0.8 - 16.0 * module);
    let top_margin = 0.5 * (0.8 - 8.0 * module);
    let k = frame.intrinsics;
    let depth = (face_x - cam_x).abs();
    let (mut ink, mut paper) = (0, 0);
    for (ci, ch) in ['F', 'R'].into_iter().enumerate() {
        let glyph = BASIC_LEGACY[ch as usize];
        for (row, bits) in glyph.iter().enumerate() {
            for col in 0..8 {
                let s = left_margin + ((ci * 8 + col) as f64 + 0.5) * module;
                let z = 1.0 - top_margin - (row as f64 + 0.5) * module;
                // The reader's right is -y when looking along +x, +y when looking along -x.
                let y_world = if looking_positive_x { 0.4 - s } else { -0.4 + s };
                let x_cam = if looking_positive_x { -y_world } else { y_world };
                let u = k.fx * x_cam / depth + k.cx;
                let v = k.fy * (0.6 - z) / depth + k.cy;
                let lum = luminance(frame, u, v);
                if bits >> col & 1 == 1 {
                    assert!(lum < 60.0, "{ch} row {row} col {col}: ink reads {lum}");
                    ink += 1;
                } else {
                    assert!(lum > 120.0, "{ch} row {row} col {col}: paper reads {lum}");
                    paper += 1;
                }
            }
        }
    }
    assert!(ink > 20 && paper > 60);
}

#[test]
fn sign_text_matches_the_font_bitmap_on_the_front_face() {
    let s = scenario(SIGN);
    let cfg = camera(320, 240, 40.0);
    let frame = Renderer::new(cfg).unwrap().render_at(
        &s.world,
        Pose2::new(0.0, 0.0, 0.0),
        mount(0.0, 0.6, 0.0).camera_to_base(),
        0,
    );
    check_text(&frame, 2.95, 0.0, true);
}

#[test]
fn sign_text_reads_left_to_right_from_behind_too() {
    let s = scenario(SIGN);
    let cfg = camera(320, 240, 40.0);
    let frame = Renderer::new(cfg).unwrap().render_at(
        &s.world,
        Pose2::new(6.0, 0.0, std::f64::consts::PI),
        mount(0.0, 0.6, 0.0).camera_to_base(),
        0,
    );
    check_text(&frame, 3.05, 6.0, false);
}

#[test]
fn front_only_signs_leave_the_back_plain() {
    let s = scenario(&SIGN.replace("faces = \"both\"", "faces = \"front\""));
    let cfg = camera(160, 120, 40.0);
    let frame = Renderer::new(cfg).unwrap().render_at(
        &s.world,
        Pose2::new(6.0, 0.0, std::f64::consts::PI),
        mount(0.0, 0.6, 0.0).camera_to_base(),
        0,
    );
    let id = frame.annotation_by_label("sign").unwrap().instance_id;
    let colors: std::collections::HashSet<[u8; 3]> = (0..frame.labels.len())
        .filter(|&i| frame.labels[i] == id)
        .map(|i| [frame.rgb[3 * i], frame.rgb[3 * i + 1], frame.rgb[3 * i + 2]])
        .collect();
    assert!(colors.iter().all(|c| c[0] > 100), "no dark text on the back: {colors:?}");
}

#[test]
fn faces_turned_to_the_light_are_brighter_and_distance_darkens() {
    let s = scenario(
        r#"
[[objects]]
name = "block"
label = "block"
shape = { type = "box", size = [1.0, 1.0] }
position = [3.0, 0.0]
z = [0.0, 0.5]
color = [200, 200, 200]
"#,
    );
    let cfg = camera(200, 150, 60.0);
    let r = Renderer::new(cfg).unwrap();
    // From above and in front: the top face (facing the light) and the -x side face.
    let frame = r.render_at(&s.world, Pose2::default(), mount(0.0, 1.5, 30.0).camera_to_base(), 0);
    let id = frame.annotation_by_label("block").unwrap().instance_id;
    let k = frame.intrinsics;
    let lum_at = |x: f64, y: f64, z: f64| {
        let (xc, yc, zc) = (-y, -(z - 1.5), x);
        // Level camera pitched 30 deg down: rotate (x forward, z up) into the optical frame.
        let p = 30f64.to_radians();
        let depth = zc * p.cos() + yc * p.sin();
        let down = -zc * p.sin() + yc * p.cos();
        let (u, v) = (k.fx * xc / depth + k.cx, k.fy * down / depth + k.cy);
        assert_eq!(frame.label(u.round() as u32, v.round() as u32), Some(id));
        luminance(&frame, u, v)
    };
    let top = lum_at(3.0, 0.0, 0.5);
    let side = lum_at(2.5, 0.0, 0.25);
    assert!(top > side, "top {top} should be brighter than the side {side}");
    let near =
        r.render_at(&s.world, Pose2::new(1.0, 0.0, 0.0), mount(0.0, 0.25, 0.0).camera_to_base(), 0);
    let far = r.render_at(
        &s.world,
        Pose2::new(-4.0, 0.0, 0.0),
        mount(0.0, 0.25, 0.0).camera_to_base(),
        0,
    );
    let centre = |f: &RenderedFrame| luminance(f, k.cx, k.cy);
    assert!(centre(&near) > centre(&far), "distance falloff");
}

const WALL: &str = r#"
[[walls]]
from = [3.1, -20.0]
to = [3.1, 20.0]
thickness = 0.2
z = [0.0, 20.0]
"#;

fn depth_errors(noise_std: f64, quadratic: f64, seed: u64, seq: u64) -> (Vec<f64>, RenderedFrame) {
    let s = scenario(WALL);
    let mut cfg = camera(96, 64, 40.0);
    cfg.noise_std_m = noise_std;
    cfg.noise_quadratic = quadratic;
    cfg.seed = seed;
    let frame = Renderer::new(cfg).unwrap().render_at(
        &s.world,
        Pose2::default(),
        mount(0.0, 10.0, 0.0).camera_to_base(),
        seq,
    );
    let errors = frame.depth_mm.iter().map(|&mm| f64::from(mm) / 1000.0 - 3.0).collect();
    (errors, frame)
}

fn mean_std(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

#[test]
fn depth_noise_has_the_configured_standard_deviation() {
    let (errors, _) = depth_errors(0.02, 0.0, 11, 0);
    let (mean, std) = mean_std(&errors);
    assert!(mean.abs() < 0.002, "mean error {mean}");
    assert!((std - 0.02).abs() < 0.002, "std {std}");
    // sigma = 0.005 + 0.01 z^2 at z = 3 is 0.095.
    let (errors, _) = depth_errors(0.005, 0.01, 11, 0);
    let (_, std) = mean_std(&errors);
    assert!((std - 0.095).abs() < 0.008, "quadratic std {std}");
    let (errors, _) = depth_errors(0.0, 0.0, 11, 0);
    assert!(errors.iter().all(|e| e.abs() < 1e-9), "no noise when disabled");
}

#[test]
fn depth_noise_is_reproducible_from_seed_and_sequence_number() {
    let (_, a) = depth_errors(0.02, 0.0, 5, 3);
    let (_, b) = depth_errors(0.02, 0.0, 5, 3);
    assert_eq!(a, b, "same seed and frame number, same frame");
    let (_, c) = depth_errors(0.02, 0.0, 5, 4);
    let (_, d) = depth_errors(0.02, 0.0, 6, 3);
    assert_ne!(a.depth_mm, c.depth_mm, "another frame number draws other noise");
    assert_ne!(a.depth_mm, d.depth_mm, "another seed draws other noise");
    assert_eq!(a.labels, c.labels, "noise leaves labels alone");
}

#[test]
fn annotations_carry_the_sign_text_top_panel_first() {
    let s = lac_sim::Scenario::builtin("danger_sign").unwrap();
    let mut w = s.world.clone();
    w.advance_to(1.5, s.routes[0].start, 0.05);
    let robot = lac_sim::Robot::new(s.robot, s.routes[0].start);
    let frame =
        Renderer::new(lac_sim::CameraConfig::default()).unwrap().render_robot(&w, &robot, 0);
    let sign = frame.annotation_by_label("danger sign").unwrap();
    assert_eq!(sign.attributes.get("text").map(String::as_str), Some("DANGER / WET FLOOR"));
    assert_eq!(sign.attributes.get("message").map(String::as_str), Some("DANGER WET FLOOR"));
}

#[test]
fn wire_frame_validates_and_survives_the_binary_codec() {
    let s = lac_sim::Scenario::builtin("seated_chair").unwrap();
    let robot = lac_sim::Robot::new(s.robot, s.routes[1].start);
    let cfg =
        lac_sim::CameraConfig { noise_std_m: 0.01, seed: 3, ..lac_sim::CameraConfig::default() };
    let frame = Renderer::new(cfg).unwrap().render_robot(&s.world, &robot, 17);
    let wire = frame.to_rgbd("go1");
    let limits = lac_shared::Limits::default();
    wire.validate(&limits).expect("valid wire frame");
    let bytes = lac_shared::codec::encode(&wire).unwrap();
    let back: lac_shared::RgbdFrame = lac_shared::codec::decode(&bytes, &limits).unwrap();
    assert_eq!(back, wire);
    assert_eq!(back.header.seq, 17);
    assert_eq!(back.header.intrinsics.fx, frame.intrinsics.fx);
    assert_eq!(back.header.camera_to_base.rotation, frame.camera_to_base.rotation);
    let labels = back.labels.unwrap();
    assert_eq!(labels.ids, frame.labels);
    let chair = frame.annotation_by_label("chair with a seated person").unwrap();
    assert_eq!(labels.label_of(chair.instance_id), Some("chair with a seated person"));
    // Depth in metres agrees pixel by pixel.
    for i in (0..frame.depth_mm.len()).step_by(97) {
        let want = (frame.depth_mm[i] > 0).then(|| f32::from(frame.depth_mm[i]) * 0.001);
        assert_eq!(back.depth.depth_m(i), want);
    }
}
