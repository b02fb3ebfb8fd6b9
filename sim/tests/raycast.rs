//! The renderer's closed-form box and cylinder intersections against the general
//! footprint algorithm (entry through the height slab over the footprint, else first
//! outline crossing), on random rays; and screen-space culling never hides a hit.

mod common;

use lac_sim::geom::{Pose2, Vec2, Vec3};
use lac_sim::render::raycast::{Face, intersect_prism, intersect_prism_general};
use lac_sim::world::Shape;
use proptest::prelude::*;

fn vec3() -> impl Strategy<Value = Vec3> {
    (-6.0f64..6.0, -6.0f64..6.0, 0.0f64..3.0).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn dir() -> impl Strategy<Value = Vec3> {
    (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0)
        .prop_filter("non-zero", |(x, y, z)| x * x + y * y + z * z > 1e-3)
        .prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn shape() -> impl Strategy<Value = Shape> {
    prop_oneof![
        (0.1f64..3.0, 0.1f64..3.0).prop_map(|(a, b)| Shape::centered_box(a, b)),
        (0.1f64..2.0, 0.02f64..0.2).prop_map(|(w, t)| Shape::door(w, t)),
        (0.05f64..2.0).prop_map(Shape::circle),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4000))]

    #[test]
    fn closed_forms_agree_with_the_general_algorithm(
        s in shape(),
        px in -3.0f64..3.0, py in -3.0f64..3.0, yaw in -4.0f64..4.0,
        z0 in 0.0f64..1.0, h in 0.05f64..2.0,
        o in vec3(), d in dir(),
    ) {
        let placed = s.place(Pose2::new(px, py, yaw));
        let (z_min, z_max) = (z0, z0 + h);
        let fast = intersect_prism(&placed, z_min, z_max, o, d, 1e-4, 100.0);
        let slow = intersect_prism_general(&placed, z_min, z_max, o, d, 1e-4, 100.0);
        match (fast, slow) {
            (None, None) => {}
            (Some(a), Some(b)) => {
                prop_assert!((a.t - b.t).abs() < 1e-7, "t {} vs {}", a.t, b.t);
                let p = o + d * a.t;
                prop_assert!(p.z >= z_min - 1e-7 && p.z <= z_max + 1e-7);
                // Faces may differ only on an edge, where both normals are valid.
                if a.face != b.face {
                    let near_edge = (p.z - z_min).abs() < 1e-6 || (p.z - z_max).abs() < 1e-6
                        || placed.signed_distance(Vec2::new(p.x, p.y)).abs() < 1e-6;
                    prop_assert!(near_edge, "faces {:?} vs {:?}", a.face, b.face);
                }
                if matches!(a.face, Face::Top) {
                    prop_assert!((p.z - z_max).abs() < 1e-7 && d.z < 0.0);
                }
            }
            (a, b) => {
                // Allowed only for grazing rays that touch the prism's boundary.
                let t = a.or(b).unwrap().t;
                let p = o + d * t;
                let on_edge = placed.signed_distance(Vec2::new(p.x, p.y)).abs() < 1e-6
                    || (p.z - z_min).abs() < 1e-6 || (p.z - z_max).abs() < 1e-6;
                prop_assert!(on_edge, "fast {a:?} slow {b:?}");
            }
        }
    }

    #[test]
    fn general_algorithm_hits_polygons_where_a_sampled_march_enters(
        n in 3usize..9, radius in 0.3f64..2.0, wobble in proptest::collection::vec(0.5f64..1.0, 9),
        o in vec3(), d in dir(),
    ) {
        // A star-shaped (possibly concave) polygon around the origin.
        let verts: Vec<Vec2> = (0..n)
            .map(|i| {
                let a = i as f64 / n as f64 * std::f64::consts::TAU;
                Vec2::from_angle(a) * (radius * wobble[i])
            })
            .collect();
        let placed = Shape::polygon(verts).place(Pose2::new(0.5, -0.5, 0.3));
        let (z_min, z_max) = (0.2, 1.4);
        let inside = |t: f64| {
            let p = o + d * t;
            p.z >= z_min && p.z <= z_max && placed.contains(Vec2::new(p.x, p.y))
        };
        if inside(1e-4) {
            return Ok(());
        }
        let hit = intersect_prism(&placed, z_min, z_max, o, d, 1e-4, 20.0);
        // March in small steps: the first inside sample must be just after the hit.
        let step = 1e-3;
        let first = (1..20_000).map(|i| i as f64 * step).find(|&t| inside(t));
        match (hit, first) {
            (Some(h), Some(t)) => prop_assert!(t >= h.t - 1e-9 && t - h.t <= step + 1e-9, "hit {} march {}", h.t, t),
            (Some(h), None) => {
                // The ray only grazes the prism between samples.
                prop_assert!(!inside(h.t + step), "hit at {} but never inside", h.t)
            }
            (None, Some(t)) => prop_assert!(false, "march enters at {t}, no hit"),
            (None, None) => {}
        }
    }
}

#[test]
fn culling_never_hides_a_hit_from_awkward_poses() {
    use lac_sim::{CameraMount, Renderer, World};
    // A camera right next to, and looking along, a long wall: the wall straddles the
    // camera plane and must still be found.
    let s = common::scenario(
        r#"
[[walls]]
name = "long"
from = [-10.0, 0.5]
to = [10.0, 0.5]
thickness = 0.1
z = [0.0, 2.0]
"#,
    );
    let wall = World::instance_id(0);
    let cfg = common::camera(64, 48, 90.0);
    let r = Renderer::new(cfg).unwrap();
    for yaw_deg in [-60.0f64, 0.0, 30.0, 80.0, 100.0, 179.0] {
        let m = CameraMount { x: 0.0, y: 0.0, z: 1.0, pitch_deg: 0.0, yaw_deg: 0.0 };
        let base = Pose2::new(0.0, 0.2, yaw_deg.to_radians());
        let frame = r.render_at(&s.world, base, m.camera_to_base(), 0);
        for v in 0..cfg.height {
            for u in 0..cfg.width {
                let (xn, yn) = common::normalized(&cfg, u, v);
                let d = common::ray(base.yaw, 0.0, xn, yn);
                let o = Vec3::new(0.0, 0.2, 1.0);
                // Face at y = 0.45; hit if the ray climbs in y and meets it within the wall.
                let t = (d.y > 0.0).then(|| (0.45 - o.y) / d.y).filter(|t| {
                    let p = o + d * *t;
                    p.x.abs() <= 10.05 && (0.0..=2.0).contains(&p.z)
                });
                let floor = (d.z < 0.0).then(|| o.z / -d.z);
                let want = match (t, floor) {
                    (Some(a), Some(b)) if (a - b).abs() < 1e-3 => continue,
                    (Some(a), Some(b)) => a < b,
                    (Some(_), None) => true,
                    _ => false,
                };
                let got = frame.label(u, v) == Some(wall);
                assert_eq!(got, want, "yaw {yaw_deg}: pixel ({u},{v})");
            }
        }
    }
}
