//! Renderer geometry against closed forms: depth of walls and floor per pixel (including
//! off-centre and pitched cameras), top faces, cylinders, label images against an
//! independent ray-box test, and the intrinsics and poses each frame reports.

mod common;

use common::{camera, camera_origin, mount, normalized, ray, scenario};
use lac_sim::{Pose2, Pose3, Renderer, RigidPose, Vec3, World};

const WALL: &str = r#"
[[walls]]
name = "far wall"
from = [5.0, -30.0]
to = [5.0, 30.0]
thickness = 0.2
z = [0.0, 10.0]
"#;

/// Depth in millimetres the renderer should write for a true depth `t`.
fn mm(t: f64) -> u16 {
    (t * 1000.0).round() as u16
}

#[test]
fn wall_and_floor_depth_match_closed_form_for_every_pixel() {
    let s = scenario(WALL);
    let wall_id = World::instance_id(s.world.find("far wall").unwrap());
    // Wall face at x = 4.9 (centre line 5.0, half thickness 0.1).
    for &(yaw_deg, pitch_deg, height) in
        &[(0.0, 0.0, 1.0), (20.0, 0.0, 0.8), (-25.0, 15.0, 1.2), (10.0, -8.0, 0.5)]
    {
        let cfg = camera(64, 48, 70.0);
        let m = mount(0.3, height, pitch_deg);
        let base = Pose2::new(0.5, -0.4, f64::to_radians(yaw_deg));
        let frame = Renderer::new(cfg).unwrap().render_at(&s.world, base, m.camera_to_base(), 7);
        let o = camera_origin(base, &m);
        let mut wall_pixels = 0;
        for v in 0..cfg.height {
            for u in 0..cfg.width {
                let (xn, yn) = normalized(&cfg, u, v);
                let d = ray(base.yaw, pitch_deg.to_radians(), xn, yn);
                let t_wall = (d.x > 0.0).then(|| (4.9 - o.x) / d.x).filter(|t| {
                    let z = o.z + t * d.z;
                    (0.0..=10.0).contains(&z)
                });
                let t_floor = (d.z < 0.0).then(|| o.z / -d.z);
                let (want_t, want_label) = match (t_wall, t_floor) {
                    (Some(w), Some(f)) if (w - f).abs() < 1e-3 => continue, // the wall's foot
                    (Some(w), Some(f)) if w < f => (Some(w), wall_id),
                    (_, Some(f)) => (Some(f), 0),
                    (Some(w), None) => (Some(w), wall_id),
                    (None, None) => (None, 0),
                };
                let i = (v * cfg.width + u) as usize;
                let want_mm = want_t.filter(|t| *t >= 0.1 && *t <= 60.0).map_or(0, mm);
                let got = frame.depth_mm[i];
                assert!(
                    got.abs_diff(want_mm) <= 1,
                    "yaw {yaw_deg} pitch {pitch_deg}: pixel ({u},{v}) depth {got} mm, want {want_mm}"
                );
                assert_eq!(frame.labels[i], want_label, "label at ({u},{v})");
                if want_label == wall_id {
                    wall_pixels += 1;
                }
            }
        }
        assert!(wall_pixels > 500, "the wall fills much of the view ({wall_pixels} px)");
    }
}

#[test]
fn centre_pixel_of_a_facing_wall_reads_the_perpendicular_distance() {
    let s = scenario(WALL);
    // Odd size: the centre pixel looks exactly along the optical axis.
    let cfg = camera(33, 25, 60.0);
    let m = mount(0.0, 1.0, 0.0);
    let frame = Renderer::new(cfg).unwrap().render_at(
        &s.world,
        Pose2::new(1.9, 0.0, 0.0),
        m.camera_to_base(),
        0,
    );
    assert_eq!(frame.depth_m(16, 12), Some(3.0));
    // Off-centre pixels of a plane facing the camera read the same depth (z, not range).
    assert_eq!(frame.depth_m(0, 0), Some(3.0));
    assert_eq!(frame.depth_m(32, 3), Some(3.0));
}

#[test]
fn top_faces_are_seen_from_above_at_the_closed_form_depth() {
    let s = scenario(
        r#"
[[objects]]
name = "table"
label = "table"
shape = { type = "box", size = [4.0, 4.0] }
position = [3.0, 0.0]
z = [0.0, 0.4]
color = [200, 100, 50]
"#,
    );
    let table = World::instance_id(s.world.find("table").unwrap());
    let cfg = camera(40, 30, 60.0);
    let pitch = 35f64.to_radians();
    let m = mount(0.0, 1.5, 35.0);
    let base = Pose2::new(0.0, 0.0, 0.0);
    let frame = Renderer::new(cfg).unwrap().render_at(&s.world, base, m.camera_to_base(), 0);
    let mut top = 0;
    for v in 0..cfg.height {
        for u in 0..cfg.width {
            let (xn, yn) = normalized(&cfg, u, v);
            let d = ray(0.0, pitch, xn, yn);
            let t = (1.5 - 0.4) / -d.z;
            let p = Vec3::new(t * d.x, t * d.y, 0.4);
            let inside = p.x > 1.0 + 1e-3 && p.x < 5.0 - 1e-3 && p.y.abs() < 2.0 - 1e-3;
            if !inside {
                continue;
            }
            top += 1;
            let i = (v * cfg.width + u) as usize;
            assert_eq!(frame.labels[i], table, "pixel ({u},{v}) sees the table top");
            assert!(frame.depth_mm[i].abs_diff(mm(t)) <= 1, "depth at ({u},{v})");
        }
    }
    assert!(top > 300, "most of the view is the table top ({top} px)");
}

#[test]
fn cylinder_front_is_at_centre_distance_minus_radius() {
    let s = scenario(
        r#"
[[objects]]
name = "pole"
label = "pole"
shape = { type = "cylinder", radius = 0.5 }
position = [4.0, 0.0]
z = [0.0, 3.0]
color = [50, 50, 200]
"#,
    );
    let cfg = camera(41, 31, 60.0);
    let m = mount(0.0, 1.0, 0.0);
    let frame =
        Renderer::new(cfg).unwrap().render_at(&s.world, Pose2::default(), m.camera_to_base(), 0);
    assert_eq!(frame.depth_m(20, 15), Some(3.5));
    // A pixel to the side: the ray (1, -xn, 0) meets the circle at the smaller root.
    let (xn, _) = normalized(&cfg, 24, 15);
    let a = 1.0 + xn * xn;
    let half_b = -4.0;
    let c = 16.0 - 0.25;
    let t = (-half_b - (half_b * half_b - a * c).sqrt()) / a;
    assert!(frame.depth_mm[(15 * cfg.width + 24) as usize].abs_diff(mm(t)) <= 1);
}

/// Independent slab test for an axis-aligned box.
fn ray_hits_aabb(o: Vec3, d: Vec3, lo: [f64; 3], hi: [f64; 3]) -> Option<f64> {
    let (o, d) = ([o.x, o.y, o.z], [d.x, d.y, d.z]);
    let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
    for k in 0..3 {
        if d[k] == 0.0 {
            if o[k] < lo[k] || o[k] > hi[k] {
                return None;
            }
            continue;
        }
        let (a, b) = ((lo[k] - o[k]) / d[k], (hi[k] - o[k]) / d[k]);
        t0 = t0.max(a.min(b));
        t1 = t1.min(a.max(b));
    }
    (t0 <= t1).then_some(t0)
}

#[test]
fn label_image_matches_an_independent_ray_box_test() {
    let s = scenario(
        r#"
[[objects]]
name = "crate"
label = "crate"
shape = { type = "box", size = [1.0, 0.6] }
position = [3.0, 0.5]
z = [0.2, 1.1]
color = [200, 150, 50]
attributes = { weight = "heavy", fragile = true }

[[objects]]
name = "lid"
label = "lid"
shape = { type = "box", size = [0.4, 0.4] }
position = [3.0, -1.0]
z = [0.0, 0.5]
color = [50, 150, 200]
part_of = "crate"
"#,
    );
    let crate_id = World::instance_id(s.world.find("crate").unwrap());
    let cfg = camera(80, 60, 75.0);
    let m = mount(0.0, 0.7, 5.0);
    let base = Pose2::new(0.2, 0.1, 0.05);
    let frame = Renderer::new(cfg).unwrap().render_at(&s.world, base, m.camera_to_base(), 0);
    let o = camera_origin(base, &m);
    let (mut count, mut disagree) = (0u32, 0u32);
    let mut bbox = [u32::MAX, u32::MAX, 0, 0];
    for v in 0..cfg.height {
        for u in 0..cfg.width {
            let (xn, yn) = normalized(&cfg, u, v);
            let d = ray(base.yaw, 5f64.to_radians(), xn, yn);
            let floor = if d.z < 0.0 { o.z / -d.z } else { f64::INFINITY };
            let a = ray_hits_aabb(o, d, [2.5, 0.2, 0.2], [3.5, 0.8, 1.1]).filter(|t| *t < floor);
            let b = ray_hits_aabb(o, d, [2.8, -1.2, 0.0], [3.2, -0.8, 0.5]).filter(|t| *t < floor);
            let want = if a.is_some() || b.is_some() { crate_id } else { 0 };
            let got = frame.labels[(v * cfg.width + u) as usize];
            if got != want {
                disagree += 1;
            }
            if want == crate_id {
                count += 1;
                bbox = [bbox[0].min(u), bbox[1].min(v), bbox[2].max(u), bbox[3].max(v)];
            }
        }
    }
    assert!(count > 100, "the crate is in view ({count} px)");
    assert_eq!(disagree, 0, "label pixels that disagree with the ray-box test");
    let ann = frame.annotation(crate_id).expect("crate annotated");
    assert_eq!(ann.label, "crate");
    assert_eq!(ann.pixel_count, count);
    assert_eq!(ann.bbox, bbox);
    assert_eq!(ann.attributes.get("weight").map(String::as_str), Some("heavy"));
    assert_eq!(ann.attributes.get("fragile").map(String::as_str), Some("true"));
    assert_eq!(frame.annotations.len(), 1, "the lid is part of the crate, not its own instance");
    assert_eq!(frame.instances, vec![(crate_id, "crate".to_string())]);
}

/// Rotates `p` by unit quaternion (w, x, y, z), written out independently.
fn rotate(q: lac_sim::Quat, p: Vec3) -> Vec3 {
    let u = Vec3::new(q.x, q.y, q.z);
    let t = u.cross(p) * 2.0;
    p + t * q.w + u.cross(t)
}

fn apply(pose: &Pose3, p: Vec3) -> Vec3 {
    rotate(pose.rotation_quat(), p) + pose.translation_vec()
}

#[test]
fn depth_unprojected_with_the_reported_intrinsics_and_poses_lands_on_the_surfaces() {
    let s = scenario(WALL);
    let cfg = camera(48, 36, 70.0);
    let m = lac_sim::CameraMount { x: 0.25, y: -0.1, z: 0.6, pitch_deg: 12.0, yaw_deg: 8.0 };
    let base = Pose2::new(-0.7, 1.3, 0.4);
    let frame = Renderer::new(cfg).unwrap().render_at(&s.world, base, m.camera_to_base(), 0);
    let k = frame.intrinsics;
    assert_eq!((k.width, k.height), (48, 36));
    assert!((k.cx - 23.5).abs() < 1e-12 && (k.cy - 17.5).abs() < 1e-12);
    assert!((k.fx - 24.0 / 35f64.to_radians().tan()).abs() < 1e-9 && k.fx == k.fy);
    let q = frame.camera_to_base.rotation_quat();
    assert!(((q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z) - 1.0).abs() < 1e-12);
    assert_eq!(frame.base_in_world.translation_vec(), Vec3::new(-0.7, 1.3, 0.0));
    let (mut on_wall, mut on_floor) = (0, 0);
    for v in 0..k.height {
        for u in 0..k.width {
            let Some(z) = frame.depth_m(u, v) else { continue };
            let pc =
                Vec3::new((f64::from(u) - k.cx) / k.fx * z, (f64::from(v) - k.cy) / k.fy * z, z);
            let pw = apply(&frame.base_in_world, apply(&frame.camera_to_base, pc));
            // Millimetre rounding of z moves the point by at most ~1 mm per metre of slant.
            if frame.label(u, v) == Some(0) {
                assert!(pw.z.abs() < 3e-3, "floor point at height {}", pw.z);
                on_floor += 1;
            } else {
                assert!((pw.x - 4.9).abs() < 3e-3, "wall point at x {}", pw.x);
                on_wall += 1;
            }
        }
    }
    assert!(on_wall > 100 && on_floor > 100, "{on_wall} wall and {on_floor} floor points");
}

#[test]
fn depth_beyond_max_range_or_before_min_range_reads_zero() {
    let s = scenario(WALL);
    let mut cfg = camera(21, 15, 60.0);
    cfg.max_range_m = 3.0;
    let m = mount(0.0, 1.0, 0.0);
    let r = Renderer::new(cfg).unwrap();
    let far = r.render_at(&s.world, Pose2::new(0.0, 0.0, 0.0), m.camera_to_base(), 0);
    assert_eq!(far.depth_m(10, 7), None, "wall 4.9 m away is beyond 3 m");
    assert_ne!(far.label(10, 7), Some(0), "but it is still seen and labelled");
    let near = r.render_at(&s.world, Pose2::new(4.85, 0.0, 0.0), m.camera_to_base(), 0);
    assert_eq!(near.depth_m(10, 7), None, "wall 0.05 m away is inside the minimum range");
}

#[test]
fn invisible_objects_are_not_rendered() {
    let s = scenario(
        r#"
[[objects]]
name = "ghost"
label = "ghost"
shape = { type = "box", size = [1.0, 1.0] }
position = [3.0, 0.0]
z = [0.0, 2.0]
color = [255, 0, 0]
visible = false
"#,
    );
    let cfg = camera(21, 15, 60.0);
    let frame = Renderer::new(cfg).unwrap().render_at(
        &s.world,
        Pose2::default(),
        mount(0.0, 1.0, 0.0).camera_to_base(),
        0,
    );
    assert!(frame.labels.iter().all(|&l| l == 0));
    assert!(frame.annotations.is_empty());
}
