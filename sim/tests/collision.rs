//! Collision of the robot's circular footprint with boxes (rotated), cylinders, convex
//! and concave polygons and a door mid-swing, against closed-form distances; and which
//! objects count (height, solidity, visibility).

mod common;

use common::scenario;
use lac_sim::collision::{clearance_to, contacts, first_contact, min_clearance};
use lac_sim::{Pose2, Vec2};

const R: f64 = 0.3;
const H: f64 = 0.5;

fn one(shape: &str, position: [f64; 2], yaw_deg: f64) -> lac_sim::Scenario {
    scenario(&format!(
        r#"
[[objects]]
name = "thing"
label = "thing"
shape = {shape}
position = [{}, {}]
yaw_deg = {yaw_deg}
z = [0.0, 1.0]
color = [9, 9, 9]
"#,
        position[0], position[1]
    ))
}

#[test]
fn circle_against_a_rotated_box_uses_face_and_corner_distances() {
    // A 2 x 1 box at (1, 2) turned 30 degrees.
    let s = one(r#"{ type = "box", size = [2.0, 1.0] }"#, [1.0, 2.0], 30.0);
    let o = s.world.object(s.world.find("thing").unwrap()).unwrap();
    let (c, sn) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
    let to_world = |lx: f64, ly: f64| Vec2::new(1.0 + c * lx - sn * ly, 2.0 + sn * lx + c * ly);
    // Along the local +y face normal at 0.5 + gap.
    for gap in [0.5, 0.31, 0.29, 0.1, 0.0] {
        let p = to_world(0.3, 0.5 + gap);
        assert!((clearance_to(o, p, R) - (gap - R)).abs() < 1e-12);
        assert_eq!(first_contact(&s.world, p, R, H).is_some(), gap < R, "face gap {gap}");
    }
    // Diagonal from the (1, 0.5) corner.
    let p = to_world(1.0 + 0.2, 0.5 + 0.2);
    let expected = (0.08f64).sqrt() - R;
    assert!((clearance_to(o, p, R) - expected).abs() < 1e-12);
    assert!(first_contact(&s.world, p, R, H).is_some(), "0.283 m from the corner");
    let p = to_world(1.0 + 0.22, 0.5 + 0.22);
    assert!(first_contact(&s.world, p, R, H).is_none(), "0.311 m from the corner");
    // Inside: penetration is radius plus depth inside.
    let contact = first_contact(&s.world, to_world(0.0, 0.3), R, H).unwrap();
    assert!((contact.penetration - (R + 0.2)).abs() < 1e-12);
    assert_eq!(contact.label, "thing");
}

#[test]
fn circle_against_a_cylinder_is_centre_distance_minus_radii() {
    let s = one(r#"{ type = "cylinder", radius = 0.4 }"#, [0.0, 0.0], 0.0);
    for d in [0.69, 0.699, 0.701, 0.71, 1.5] {
        let p = Vec2::new(d * 0.6, d * 0.8);
        let o = s.world.object(0).unwrap();
        assert!((clearance_to(o, p, R) - (d - 0.7)).abs() < 1e-12);
        assert_eq!(first_contact(&s.world, p, R, H).is_some(), d < 0.7, "distance {d}");
    }
}

#[test]
fn circle_against_a_concave_polygon_respects_the_notch() {
    // An L shape: the unit square [0,2]x[0,2] minus [1,2]x[1,2].
    let s = one(
        r#"{ type = "polygon", vertices = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0], [1.0, 2.0], [0.0, 2.0]] }"#,
        [0.0, 0.0],
        0.0,
    );
    let o = s.world.object(0).unwrap();
    // In the notch, 0.5 from both inner edges: the inner corner (1, 1) is 0.707 away.
    let p = Vec2::new(1.5, 1.5);
    assert!((clearance_to(o, p, R) - (0.5 - R)).abs() < 1e-12, "nearest inner edges are 0.5 away");
    assert!(first_contact(&s.world, p, R, H).is_none());
    let p = Vec2::new(1.25, 1.6);
    assert!((clearance_to(o, p, R) - (0.25 - R)).abs() < 1e-12);
    assert!(first_contact(&s.world, p, R, H).is_some());
    // Inside the arm: negative distance to the nearest edge.
    let p = Vec2::new(0.5, 1.8);
    assert!((clearance_to(o, p, R) - (-0.2 - R)).abs() < 1e-12);
    // Winding given clockwise works the same.
    let cw = one(
        r#"{ type = "polygon", vertices = [[0.0, 2.0], [1.0, 2.0], [1.0, 1.0], [2.0, 1.0], [2.0, 0.0], [0.0, 0.0]] }"#,
        [0.0, 0.0],
        0.0,
    );
    assert!(
        (clearance_to(cw.world.object(0).unwrap(), Vec2::new(1.25, 1.6), R) - (0.25 - R)).abs()
            < 1e-12
    );
}

#[test]
fn door_mid_swing_collides_where_the_leaf_is_now() {
    let s = scenario(
        r#"
[[objects]]
name = "door"
label = "door"
shape = { type = "door", width = 1.0, thickness = 0.04 }
position = [0.0, 0.0]
z = [0.0, 2.0]
color = [100, 60, 30]

[[events]]
name = "open"
trigger = { type = "time", at = 0.0 }

[[events.actions]]
type = "rotate"
object = "door"
to_yaw_deg = 90.0
speed_deg_s = 90.0
"#,
    );
    let mut w = s.world;
    w.advance_to(0.5, Pose2::new(-40.0, -40.0, 0.0), 0.05); // 45 degrees
    let (c, sn) = (45f64.to_radians().cos(), 45f64.to_radians().sin());
    // A point 0.6 along the leaf and `gap` off its face (leaf half thickness 0.02).
    for gap in [0.25, 0.27, 0.29, 0.35] {
        let along = Vec2::new(c, sn) * 0.6;
        let normal = Vec2::new(sn, -c);
        let p = along + normal * (0.02 + gap);
        let clearance = clearance_to(w.object(0).unwrap(), p, R);
        assert!((clearance - (gap - R)).abs() < 1e-9, "gap {gap}: {clearance}");
        assert_eq!(first_contact(&w, p, R, H).is_some(), gap < R);
    }
    // The closed position (along +x) is free now: 0.6 along x, 0.35 off the axis, is
    // 0.6 * sin 45 - 0.35 * cos 45 = 0.177 from the leaf's centre line.
    let p = Vec2::new(0.6, -0.35);
    assert!(first_contact(&w, p, 0.1, H).is_none());
    w.advance_to(1.0, Pose2::new(-40.0, -40.0, 0.0), 0.05); // 90 degrees
    assert!(first_contact(&w, Vec2::new(0.33, 0.5), R, H).is_none(), "0.31 from the open leaf");
    assert!(first_contact(&w, Vec2::new(0.3, 0.5), R, H).is_some(), "0.28 from the open leaf");
}

#[test]
fn only_visible_solid_objects_within_the_robot_height_collide() {
    let s = scenario(
        r#"
[[objects]]
name = "shelf"
label = "overhead shelf"
shape = { type = "box", size = [1.0, 1.0] }
position = [0.0, 0.0]
z = [1.2, 1.5]
color = [1, 1, 1]

[[objects]]
name = "puddle"
label = "wet floor"
shape = { type = "cylinder", radius = 1.0 }
position = [3.0, 0.0]
z = [0.0, 0.005]
color = [1, 1, 1]
solid = false

[[objects]]
name = "ghost"
label = "ghost"
shape = { type = "cylinder", radius = 1.0 }
position = [6.0, 0.0]
z = [0.0, 1.0]
color = [1, 1, 1]
visible = false

[[objects]]
name = "low table"
label = "low table"
shape = { type = "box", size = [1.0, 1.0] }
position = [9.0, 0.0]
z = [0.45, 0.7]
color = [1, 1, 1]
"#,
    );
    for x in [0.0, 3.0, 6.0] {
        assert!(first_contact(&s.world, Vec2::new(x, 0.0), R, H).is_none(), "x {x}");
    }
    assert_eq!(first_contact(&s.world, Vec2::new(9.0, 0.0), R, H).unwrap().name, "low table");
    assert!(first_contact(&s.world, Vec2::new(9.0, 0.0), R, 0.4).is_none(), "a lower robot passes");
    assert_eq!(first_contact(&s.world, Vec2::new(0.0, 0.0), R, 1.3).unwrap().name, "shelf");
    let (i, c) = min_clearance(&s.world, Vec2::new(9.0, 2.0), R, H).unwrap();
    assert_eq!(s.world.object(i).unwrap().name, "low table");
    assert!((c - (1.5 - R)).abs() < 1e-12);
}

#[test]
fn contacts_lists_every_overlap_deepest_first() {
    let s = scenario(
        r#"
[[objects]]
name = "a"
label = "a"
shape = { type = "cylinder", radius = 0.5 }
position = [0.0, 0.0]
z = [0.0, 1.0]
color = [1, 1, 1]

[[objects]]
name = "b"
label = "b"
shape = { type = "cylinder", radius = 0.5 }
position = [1.2, 0.0]
z = [0.0, 1.0]
color = [1, 1, 1]
"#,
    );
    let c = contacts(&s.world, Vec2::new(0.7, 0.0), R, H);
    let names: Vec<&str> = c.iter().map(|c| c.name.as_str()).collect();
    // 0.5 from b's centre (0.3 deep), 0.7 from a's (0.1 deep).
    assert_eq!(names, ["b", "a"]);
    assert!((c[0].penetration - 0.3).abs() < 1e-12 && (c[1].penetration - 0.1).abs() < 1e-12);
}
