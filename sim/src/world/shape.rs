//! Footprints of world objects: shapes in an object's own frame, the same shapes placed
//! in the world, signed distances from points (for collision and triggers) and the
//! crossings of a ray's floor projection with their outline (for rendering).

use crate::geom::{PlanarPose, Pose2, Vec2};

/// An object's footprint in its own frame (metres).
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// Axis-aligned rectangle `min..max` in the object frame. Boxes are centred on the
    /// origin; doors run from the hinge at the origin along +x.
    Rect { min: Vec2, max: Vec2 },
    /// Circle of `radius` around `center`.
    Circle { center: Vec2, radius: f64 },
    /// Simple polygon (counter-clockwise after construction), convex or not.
    Polygon { vertices: Vec<Vec2> },
}

impl Shape {
    /// A rectangle of `size` (x, y) centred on the origin.
    pub fn centered_box(size_x: f64, size_y: f64) -> Shape {
        let h = Vec2::new(0.5 * size_x, 0.5 * size_y);
        Shape::Rect { min: -h, max: h }
    }

    /// A door leaf: hinge at the origin, `width` along +x, `thickness` across.
    pub fn door(width: f64, thickness: f64) -> Shape {
        Shape::Rect {
            min: Vec2::new(0.0, -0.5 * thickness),
            max: Vec2::new(width, 0.5 * thickness),
        }
    }

    pub fn circle(radius: f64) -> Shape {
        Shape::Circle { center: Vec2::ZERO, radius }
    }

    /// A polygon with its vertices put in counter-clockwise order.
    pub fn polygon(mut vertices: Vec<Vec2>) -> Shape {
        if signed_area(&vertices) < 0.0 {
            vertices.reverse();
        }
        Shape::Polygon { vertices }
    }

    /// This footprint placed at `pose` in the world.
    pub fn place(&self, pose: Pose2) -> PlacedShape {
        match self {
            Shape::Rect { min, max } => {
                let center_local = (*min + *max) * 0.5;
                let axis_u = Vec2::from_angle(pose.yaw);
                PlacedShape::Obb(Obb {
                    center: pose.transform_point(center_local),
                    axis_u,
                    axis_v: axis_u.perp(),
                    half_u: 0.5 * (max.x - min.x),
                    half_v: 0.5 * (max.y - min.y),
                })
            }
            Shape::Circle { center, radius } => {
                PlacedShape::Circle { center: pose.transform_point(*center), radius: *radius }
            }
            Shape::Polygon { vertices } => PlacedShape::Polygon(PlacedPolygon::new(
                vertices.iter().map(|v| pose.transform_point(*v)).collect(),
            )),
        }
    }
}

/// Twice-signed area over two; positive for counter-clockwise vertex order.
pub fn signed_area(vertices: &[Vec2]) -> f64 {
    let n = vertices.len();
    (0..n).map(|i| vertices[i].cross(vertices[(i + 1) % n])).sum::<f64>() * 0.5
}

/// True when no two non-adjacent edges of the closed polygon touch.
pub fn is_simple_polygon(vertices: &[Vec2]) -> bool {
    let n = vertices.len();
    if n < 3 {
        return false;
    }
    for i in 0..n {
        let (a, b) = (vertices[i], vertices[(i + 1) % n]);
        for j in (i + 1)..n {
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            if adjacent {
                continue;
            }
            let (c, d) = (vertices[j], vertices[(j + 1) % n]);
            if segments_touch(a, b, c, d) {
                return false;
            }
        }
    }
    true
}

fn segments_touch(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> bool {
    let o1 = (b - a).cross(c - a);
    let o2 = (b - a).cross(d - a);
    let o3 = (d - c).cross(a - c);
    let o4 = (d - c).cross(b - c);
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        return true;
    }
    let on = |p: Vec2, q: Vec2, r: Vec2, o: f64| {
        o == 0.0
            && r.x >= p.x.min(q.x)
            && r.x <= p.x.max(q.x)
            && r.y >= p.y.min(q.y)
            && r.y <= p.y.max(q.y)
    };
    on(a, b, c, o1) || on(a, b, d, o2) || on(c, d, a, o3) || on(c, d, b, o4)
}

/// An oriented rectangle in the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Obb {
    pub center: Vec2,
    /// Unit vector of the object's local +x axis.
    pub axis_u: Vec2,
    /// Unit vector of the object's local +y axis.
    pub axis_v: Vec2,
    pub half_u: f64,
    pub half_v: f64,
}

impl Obb {
    pub fn to_local(&self, p: Vec2) -> Vec2 {
        let d = p - self.center;
        Vec2::new(d.dot(self.axis_u), d.dot(self.axis_v))
    }

    pub fn corners(&self) -> [Vec2; 4] {
        let u = self.axis_u * self.half_u;
        let v = self.axis_v * self.half_v;
        [self.center - u - v, self.center + u - v, self.center + u + v, self.center - u + v]
    }
}

/// A polygon in the world with its outward edge normals.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacedPolygon {
    pub vertices: Vec<Vec2>,
    pub normals: Vec<Vec2>,
}

impl PlacedPolygon {
    fn new(vertices: Vec<Vec2>) -> Self {
        let n = vertices.len();
        let normals = (0..n)
            .map(|i| {
                let e = vertices[(i + 1) % n] - vertices[i];
                Vec2::new(e.y, -e.x).normalized()
            })
            .collect();
        Self { vertices, normals }
    }

    /// Even-odd point-in-polygon test.
    pub fn contains(&self, p: Vec2) -> bool {
        let n = self.vertices.len();
        let mut inside = false;
        let mut j = n - 1;
        for i in 0..n {
            let (a, b) = (self.vertices[i], self.vertices[j]);
            if (a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x {
                inside = !inside;
            }
            j = i;
        }
        inside
    }
}

/// A footprint placed in the world.
#[derive(Debug, Clone, PartialEq)]
pub enum PlacedShape {
    Obb(Obb),
    Circle { center: Vec2, radius: f64 },
    Polygon(PlacedPolygon),
}

/// Where a ray's floor projection enters a footprint's outline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    /// Ray parameter of the crossing.
    pub t: f64,
    /// Outward unit normal of the outline at the crossing.
    pub normal: Vec2,
    /// For rectangles the face entered: 0 = +u, 1 = -u, 2 = +v, 3 = -v; edge index for
    /// polygons; 0 for circles.
    pub face: u8,
}

impl PlacedShape {
    /// Signed distance from `p` to the outline: negative inside.
    pub fn signed_distance(&self, p: Vec2) -> f64 {
        match self {
            PlacedShape::Obb(b) => {
                let l = b.to_local(p);
                let qx = l.x.abs() - b.half_u;
                let qy = l.y.abs() - b.half_v;
                let outside = Vec2::new(qx.max(0.0), qy.max(0.0)).norm();
                outside + qx.max(qy).min(0.0)
            }
            PlacedShape::Circle { center, radius } => p.distance(*center) - radius,
            PlacedShape::Polygon(poly) => {
                let n = poly.vertices.len();
                let mut best = f64::INFINITY;
                for i in 0..n {
                    let a = poly.vertices[i];
                    let b = poly.vertices[(i + 1) % n];
                    best = best.min(point_segment_distance(p, a, b));
                }
                if poly.contains(p) { -best } else { best }
            }
        }
    }

    pub fn contains(&self, p: Vec2) -> bool {
        match self {
            PlacedShape::Polygon(poly) => poly.contains(p),
            _ => self.signed_distance(p) < 0.0,
        }
    }

    /// Axis-aligned bounds (min, max).
    pub fn bounds(&self) -> (Vec2, Vec2) {
        let fold = |pts: &mut dyn Iterator<Item = Vec2>| {
            let mut lo = Vec2::new(f64::INFINITY, f64::INFINITY);
            let mut hi = Vec2::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
            for p in pts {
                lo = Vec2::new(lo.x.min(p.x), lo.y.min(p.y));
                hi = Vec2::new(hi.x.max(p.x), hi.y.max(p.y));
            }
            (lo, hi)
        };
        match self {
            PlacedShape::Obb(b) => fold(&mut b.corners().into_iter()),
            PlacedShape::Circle { center, radius } => {
                let r = Vec2::new(*radius, *radius);
                (*center - r, *center + r)
            }
            PlacedShape::Polygon(poly) => fold(&mut poly.vertices.iter().copied()),
        }
    }

    /// Points whose convex hull contains the footprint (for screen-space bounds).
    pub fn hull_points(&self) -> Vec<Vec2> {
        match self {
            PlacedShape::Obb(b) => b.corners().to_vec(),
            PlacedShape::Circle { center, radius } => {
                let r = *radius;
                [(-r, -r), (r, -r), (r, r), (-r, r)]
                    .iter()
                    .map(|&(x, y)| *center + Vec2::new(x, y))
                    .collect()
            }
            PlacedShape::Polygon(poly) => poly.vertices.clone(),
        }
    }

    /// The first point, with ray parameter in `[t_lo, t_hi]`, where the ray `o + t d`
    /// (floor projection) passes from outside to inside the outline.
    pub fn first_entry(&self, o: Vec2, d: Vec2, t_lo: f64, t_hi: f64) -> Option<Crossing> {
        match self {
            PlacedShape::Obb(b) => obb_entry(b, o, d, t_lo, t_hi),
            PlacedShape::Circle { center, radius } => {
                let f = o - *center;
                let a = d.norm_squared();
                if a <= 0.0 {
                    return None;
                }
                let half_b = f.dot(d);
                let c = f.norm_squared() - radius * radius;
                let disc = half_b * half_b - a * c;
                if disc < 0.0 {
                    return None;
                }
                let t = (-half_b - disc.sqrt()) / a;
                if t < t_lo || t > t_hi {
                    return None;
                }
                let normal = (o + d * t - *center).normalized();
                Some(Crossing { t, normal, face: 0 })
            }
            PlacedShape::Polygon(poly) => {
                let n = poly.vertices.len();
                let mut best: Option<Crossing> = None;
                for i in 0..n {
                    let normal = poly.normals[i];
                    let dn = d.dot(normal);
                    if dn >= 0.0 {
                        continue;
                    }
                    let a = poly.vertices[i];
                    let e = poly.vertices[(i + 1) % n] - a;
                    let denom = d.cross(e);
                    if denom == 0.0 {
                        continue;
                    }
                    let w = a - o;
                    let t = w.cross(e) / denom;
                    let s = w.cross(d) / denom;
                    if !(0.0..=1.0).contains(&s) || t < t_lo || t > t_hi {
                        continue;
                    }
                    if best.is_none_or(|b| t < b.t) {
                        best = Some(Crossing { t, normal, face: i as u8 });
                    }
                }
                best
            }
        }
    }
}

fn obb_entry(b: &Obb, o: Vec2, d: Vec2, t_lo: f64, t_hi: f64) -> Option<Crossing> {
    let lo = b.to_local(o);
    let ld = Vec2::new(d.dot(b.axis_u), d.dot(b.axis_v));
    let mut best: Option<Crossing> = None;
    let mut consider = |t: f64, other: f64, other_half: f64, normal: Vec2, face: u8| {
        if t >= t_lo && t <= t_hi && other.abs() <= other_half && best.is_none_or(|c| t < c.t) {
            best = Some(Crossing { t, normal, face });
        }
    };
    if ld.x < 0.0 {
        let t = (b.half_u - lo.x) / ld.x;
        consider(t, lo.y + t * ld.y, b.half_v, b.axis_u, 0);
    } else if ld.x > 0.0 {
        let t = (-b.half_u - lo.x) / ld.x;
        consider(t, lo.y + t * ld.y, b.half_v, -b.axis_u, 1);
    }
    if ld.y < 0.0 {
        let t = (b.half_v - lo.y) / ld.y;
        consider(t, lo.x + t * ld.x, b.half_u, b.axis_v, 2);
    } else if ld.y > 0.0 {
        let t = (-b.half_v - lo.y) / ld.y;
        consider(t, lo.x + t * ld.x, b.half_u, -b.axis_v, 3);
    }
    best
}

/// Distance from `p` to the segment `a..b`.
pub fn point_segment_distance(p: Vec2, a: Vec2, b: Vec2) -> f64 {
    let e = b - a;
    let len2 = e.norm_squared();
    let s = if len2 > 0.0 { ((p - a).dot(e) / len2).clamp(0.0, 1.0) } else { 0.0 };
    p.distance(a + e * s)
}
