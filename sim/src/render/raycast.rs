//! Ray casting against extruded footprints ("prisms" between two heights) and the floor:
//! the nearest hit along `o + t d`, with the face it enters through.

use crate::geom::{Vec2, Vec3};
use crate::world::{Obb, PlacedShape};

/// Which face of a prism a ray entered through.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Face {
    /// A side face; for rectangles 0 = +u (front), 1 = -u (back), 2 = +v, 3 = -v.
    Side(u8),
    Top,
    Bottom,
}

/// A ray hit on a prism.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrismHit {
    pub t: f64,
    /// Outward unit normal of the face hit.
    pub normal: Vec3,
    pub face: Face,
}

/// First entry of the ray `o + t d`, `t` in `[t_min, t_max]`, into the prism of
/// `shape` between heights `z_min` and `z_max`. A ray starting inside the prism sees
/// nothing of it. Boxes and cylinders take closed-form paths; polygons the general one.
pub fn intersect_prism(
    shape: &PlacedShape,
    z_min: f64,
    z_max: f64,
    o: Vec3,
    d: Vec3,
    t_min: f64,
    t_max: f64,
) -> Option<PrismHit> {
    match shape {
        PlacedShape::Obb(b) => intersect_box(b, z_min, z_max, o, d, t_min, t_max),
        PlacedShape::Circle { center, radius } => {
            intersect_cylinder(*center, *radius, z_min, z_max, o, d, t_min, t_max)
        }
        PlacedShape::Polygon(_) => intersect_prism_general(shape, z_min, z_max, o, d, t_min, t_max),
    }
}

/// Entry and exit parameters of a ray coordinate `o + t d` through the slab
/// `lo..hi`, and whether it enters through `hi` (moving down); `None` if it misses.
#[inline]
fn slab(o: f64, d: f64, lo: f64, hi: f64) -> Option<(f64, f64, bool)> {
    if d == 0.0 {
        return (o >= lo && o <= hi).then_some((f64::NEG_INFINITY, f64::INFINITY, false));
    }
    let inv = 1.0 / d;
    let a = (lo - o) * inv;
    let b = (hi - o) * inv;
    Some(if d > 0.0 { (a, b, false) } else { (b, a, true) })
}

/// Slab test against an oriented box (the prism of a rectangle).
fn intersect_box(
    b: &Obb,
    z_min: f64,
    z_max: f64,
    o: Vec3,
    d: Vec3,
    t_min: f64,
    t_max: f64,
) -> Option<PrismHit> {
    let rel = Vec2::new(o.x - b.center.x, o.y - b.center.y);
    let d2 = Vec2::new(d.x, d.y);
    let (ux, ud) = (rel.dot(b.axis_u), d2.dot(b.axis_u));
    let (vx, vd) = (rel.dot(b.axis_v), d2.dot(b.axis_v));
    let (u_in, u_out, u_hi) = slab(ux, ud, -b.half_u, b.half_u)?;
    let (v_in, v_out, v_hi) = slab(vx, vd, -b.half_v, b.half_v)?;
    let (z_in, z_out, z_hi) = slab(o.z, d.z, z_min, z_max)?;
    let t_out = u_out.min(v_out).min(z_out).min(t_max);
    let (t_in, axis) = if u_in >= v_in && u_in >= z_in {
        (u_in, 0)
    } else if v_in >= z_in {
        (v_in, 1)
    } else {
        (z_in, 2)
    };
    if t_in > t_out || t_in < t_min {
        return None;
    }
    let (normal, face) = match (axis, u_hi, v_hi, z_hi) {
        (0, true, _, _) => (b.axis_u, Face::Side(0)),
        (0, false, _, _) => (-b.axis_u, Face::Side(1)),
        (1, _, true, _) => (b.axis_v, Face::Side(2)),
        (1, _, false, _) => (-b.axis_v, Face::Side(3)),
        (_, _, _, true) => return Some(PrismHit { t: t_in, normal: UP, face: Face::Top }),
        (_, _, _, false) => return Some(PrismHit { t: t_in, normal: -UP, face: Face::Bottom }),
    };
    Some(PrismHit { t: t_in, normal: Vec3::new(normal.x, normal.y, 0.0), face })
}

const UP: Vec3 = Vec3::new(0.0, 0.0, 1.0);

/// Closed-form ray against an upright cylinder.
#[allow(clippy::too_many_arguments)]
fn intersect_cylinder(
    center: Vec2,
    radius: f64,
    z_min: f64,
    z_max: f64,
    o: Vec3,
    d: Vec3,
    t_min: f64,
    t_max: f64,
) -> Option<PrismHit> {
    let f = Vec2::new(o.x - center.x, o.y - center.y);
    let d2 = Vec2::new(d.x, d.y);
    let a = d2.norm_squared();
    let c = f.norm_squared() - radius * radius;
    let (c_in, c_out) = if a == 0.0 {
        if c > 0.0 {
            return None;
        }
        (f64::NEG_INFINITY, f64::INFINITY)
    } else {
        let half_b = f.dot(d2);
        let disc = half_b * half_b - a * c;
        if disc < 0.0 {
            return None;
        }
        let root = disc.sqrt();
        ((-half_b - root) / a, (-half_b + root) / a)
    };
    let (z_in, z_out, z_hi) = slab(o.z, d.z, z_min, z_max)?;
    let t_out = c_out.min(z_out).min(t_max);
    let t_in = c_in.max(z_in);
    if t_in > t_out || t_in < t_min {
        return None;
    }
    if c_in >= z_in {
        let n = (f + d2 * t_in).normalized();
        Some(PrismHit { t: t_in, normal: Vec3::new(n.x, n.y, 0.0), face: Face::Side(0) })
    } else if z_hi {
        Some(PrismHit { t: t_in, normal: UP, face: Face::Top })
    } else {
        Some(PrismHit { t: t_in, normal: -UP, face: Face::Bottom })
    }
}

/// The general algorithm for any simple footprint: the hit is where the ray enters the
/// height slab if it is then over the footprint, else the first entry through the
/// outline while within the slab.
pub fn intersect_prism_general(
    shape: &PlacedShape,
    z_min: f64,
    z_max: f64,
    o: Vec3,
    d: Vec3,
    t_min: f64,
    t_max: f64,
) -> Option<PrismHit> {
    let (z_in, z_out) = if d.z.abs() < 1e-12 {
        if o.z < z_min || o.z > z_max {
            return None;
        }
        (f64::NEG_INFINITY, f64::INFINITY)
    } else {
        let a = (z_min - o.z) / d.z;
        let b = (z_max - o.z) / d.z;
        (a.min(b), a.max(b))
    };
    let lo = z_in.max(t_min);
    let hi = z_out.min(t_max);
    if lo > hi {
        return None;
    }
    let o2 = Vec2::new(o.x, o.y);
    let d2 = Vec2::new(d.x, d.y);
    if shape.contains(o2 + d2 * lo) {
        if z_in < t_min {
            return None;
        }
        let (normal, face) = if d.z < 0.0 {
            (Vec3::new(0.0, 0.0, 1.0), Face::Top)
        } else {
            (Vec3::new(0.0, 0.0, -1.0), Face::Bottom)
        };
        return Some(PrismHit { t: lo, normal, face });
    }
    let c = shape.first_entry(o2, d2, lo, hi)?;
    Some(PrismHit {
        t: c.t,
        normal: Vec3::new(c.normal.x, c.normal.y, 0.0),
        face: Face::Side(c.face),
    })
}

/// Ray parameter where `o + t d` meets the floor (z = 0), if it descends.
pub fn floor_hit(o: Vec3, d: Vec3) -> Option<f64> {
    (d.z < 0.0 && o.z > 0.0).then(|| -o.z / d.z)
}
