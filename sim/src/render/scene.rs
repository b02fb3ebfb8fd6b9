//! Per-frame preparation of the world for one camera pose: every visible object placed in
//! the world, its screen-space bounds and nearest possible depth (so pixels test only the
//! objects that can cover them, nearest first), and its sign's text layout.

use super::camera::Intrinsics;
use crate::font::TextLayout;
use crate::geom::{Mat3, Vec2, Vec3};
use crate::world::{Obb, PlacedShape, SignFaces, World};

/// A sign face ready for texture look-ups.
#[derive(Debug, Clone)]
pub struct PreparedSign {
    pub obb: Obb,
    pub faces: SignFaces,
    /// Height range of the text panel.
    pub band: (f64, f64),
    pub layout: TextLayout,
    pub text_color: [f32; 3],
    pub background: [f32; 3],
}

impl PreparedObject {
    /// Columns of row `v` that can see the object (`None` outside its rows).
    pub fn span(&self, v: u32) -> Option<(u32, u32)> {
        let i = v.checked_sub(self.v_lo)? as usize;
        self.spans.get(i).copied().filter(|(lo, hi)| lo <= hi)
    }
}

impl PreparedSign {
    /// Whether a point on side face `face` (0 = front, 1 = back) at world (x, y, z) is on
    /// the text panel, and if so whether it is inked.
    pub fn sample(&self, face: u8, x: f64, y: f64, z: f64) -> Option<bool> {
        let front = match (face, self.faces) {
            (0, SignFaces::Front | SignFaces::Both) => true,
            (1, SignFaces::Back | SignFaces::Both) => false,
            _ => return None,
        };
        if z < self.band.0 || z > self.band.1 {
            return None;
        }
        let local = self.obb.to_local(crate::geom::Vec2::new(x, y));
        // Seen from outside the front (+u) face the viewer's right is +v; from the back, -v.
        let s = if front { local.y + self.obb.half_v } else { self.obb.half_v - local.y };
        let width = 2.0 * self.obb.half_v;
        if !(0.0..=width).contains(&s) {
            return None;
        }
        Some(self.layout.ink(s, self.band.1 - z))
    }
}

/// One object prepared for a frame.
#[derive(Debug, Clone)]
pub struct PreparedObject {
    /// Index in the world's objects.
    pub index: usize,
    /// Instance id written to the label image (that of the object it is part of).
    pub instance: u16,
    pub shape: PlacedShape,
    pub z_min: f64,
    pub z_max: f64,
    pub color: [f32; 3],
    pub sign: Option<PreparedSign>,
    /// Inclusive rows that can see the object.
    pub v_lo: u32,
    pub v_hi: u32,
    /// Per row from `v_lo`, the inclusive columns that can see it (empty when lo > hi).
    pub spans: Vec<(u32, u32)>,
    /// No point of the object is nearer than this depth.
    pub min_depth: f64,
}

/// The visible objects of a frame, nearest possible depth first.
#[derive(Debug, Clone)]
pub struct PreparedScene {
    pub objects: Vec<PreparedObject>,
}

/// Prepares `world` for a camera at `origin` with rotation `r_wc` (optical -> world).
pub fn prepare(world: &World, origin: Vec3, r_wc: &Mat3, k: &Intrinsics) -> PreparedScene {
    let r_cw = r_wc.transpose();
    let mut objects = Vec::new();
    for (index, o) in world.objects().iter().enumerate() {
        if !o.visible {
            continue;
        }
        let shape = o.placed();
        let Some(fp) = screen_footprint(&shape, o.z_min, o.z_max, origin, &r_cw, k) else {
            continue;
        };
        let sign = match (&o.sign, &shape) {
            (Some(s), PlacedShape::Obb(obb)) => {
                let band = s.band.unwrap_or((o.z_min, o.z_max));
                let layout = TextLayout::new(&s.text, 2.0 * obb.half_v, band.1 - band.0);
                Some(PreparedSign {
                    obb: *obb,
                    faces: s.faces,
                    band,
                    layout,
                    text_color: super::shade::to_f32(s.text_color),
                    background: super::shade::to_f32(s.background.unwrap_or(o.color)),
                })
            }
            _ => None,
        };
        objects.push(PreparedObject {
            index,
            instance: World::instance_id(world.root_of(index)),
            shape,
            z_min: o.z_min,
            z_max: o.z_max,
            color: super::shade::to_f32(o.color),
            sign,
            v_lo: fp.v_lo,
            v_hi: fp.v_hi,
            spans: fp.spans,
            min_depth: fp.min_depth,
        });
    }
    objects.sort_by(|a, b| a.min_depth.total_cmp(&b.min_depth));
    PreparedScene { objects }
}

/// Where a prism can appear on screen: rows `v_lo..=v_hi` and, per row, the inclusive
/// column span; with the nearest depth of any of its points.
struct ScreenFootprint {
    v_lo: u32,
    v_hi: u32,
    spans: Vec<(u32, u32)>,
    min_depth: f64,
}

/// Depth of the near plane the footprint is clipped at; rays start there.
pub const NEAR: f64 = 1e-4;

/// The screen footprint of the prism, or `None` when it cannot be seen. The prism lies in
/// the convex hull of its corners; clipped at the near plane, that hull's vertices are
/// among the corners in front and the crossings of corner-to-corner segments with the
/// plane. Their projections' convex hull bounds the image of the prism; each row's span
/// is that hull's, widened by a pixel.
fn screen_footprint(
    shape: &PlacedShape,
    z_min: f64,
    z_max: f64,
    origin: Vec3,
    r_cw: &Mat3,
    k: &Intrinsics,
) -> Option<ScreenFootprint> {
    let mut corners = Vec::with_capacity(16);
    for p in shape.hull_points() {
        for z in [z_min, z_max] {
            corners.push(r_cw.mul_vec(Vec3::new(p.x, p.y, z) - origin));
        }
    }
    let (front, behind): (Vec<Vec3>, Vec<Vec3>) = corners.iter().partition(|c| c.z >= NEAR);
    if front.is_empty() {
        return None;
    }
    let mut kept = front.clone();
    for a in &front {
        for b in &behind {
            let s = (a.z - NEAR) / (a.z - b.z);
            kept.push(*a + (*b - *a) * s);
        }
    }
    let min_depth = kept.iter().map(|c| c.z).fold(f64::INFINITY, f64::min);
    let projected: Vec<Vec2> =
        kept.iter().map(|c| Vec2::new(k.fx * c.x / c.z + k.cx, k.fy * c.y / c.z + k.cy)).collect();
    let (w, h) = (k.width, k.height);
    let hull = convex_hull(projected);
    let y_min = hull.iter().map(|p| p.y).fold(f64::INFINITY, f64::min);
    let y_max = hull.iter().map(|p| p.y).fold(f64::NEG_INFINITY, f64::max);
    let (wf, hf) = (f64::from(w), f64::from(h));
    let v0 = (y_min - 1.0).floor();
    let v1 = (y_max + 1.0).ceil();
    if v1 < 0.0 || v0 > hf - 1.0 {
        return None;
    }
    let v_lo = v0.max(0.0) as u32;
    let v_hi = v1.min(hf - 1.0) as u32;
    let mut spans = Vec::with_capacity((v_hi - v_lo + 1) as usize);
    let mut any = false;
    for v in v_lo..=v_hi {
        let y = f64::from(v).clamp(y_min, y_max);
        let (x0, x1) = hull_span(&hull, y);
        let (u0, u1) = ((x0 - 1.0).floor(), (x1 + 1.0).ceil());
        if u1 < 0.0 || u0 > wf - 1.0 {
            // An empty span: lo > hi.
            spans.push((1, 0));
        } else {
            any = true;
            spans.push((u0.max(0.0) as u32, u1.min(wf - 1.0) as u32));
        }
    }
    any.then_some(ScreenFootprint { v_lo, v_hi, spans, min_depth })
}

/// Convex hull (Andrew's monotone chain), counter-clockwise, of at least one point.
fn convex_hull(mut pts: Vec<Vec2>) -> Vec<Vec2> {
    pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let mut hull: Vec<Vec2> = Vec::with_capacity(pts.len() * 2);
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &Vec2>> =
            if pass == 0 { Box::new(pts.iter()) } else { Box::new(pts.iter().rev()) };
        for &p in iter {
            while hull.len() >= start + 2 {
                let (a, b) = (hull[hull.len() - 2], hull[hull.len() - 1]);
                if (b - a).cross(p - a) <= 0.0 {
                    hull.pop();
                } else {
                    break;
                }
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

/// Horizontal extent of the convex polygon at height `y` (within its vertical range).
fn hull_span(hull: &[Vec2], y: f64) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    let n = hull.len();
    for i in 0..n {
        let (a, b) = (hull[i], hull[(i + 1) % n]);
        if (a.y - y) * (b.y - y) <= 0.0 {
            let x = if a.y == b.y {
                lo = lo.min(a.x.min(b.x));
                hi = hi.max(a.x.max(b.x));
                continue;
            } else {
                a.x + (y - a.y) / (b.y - a.y) * (b.x - a.x)
            };
            lo = lo.min(x);
            hi = hi.max(x);
        }
    }
    if lo > hi {
        // Fewer than two hull points bracket y (degenerate hull): use all points.
        for p in hull {
            lo = lo.min(p.x);
            hi = hi.max(p.x);
        }
    }
    (lo, hi)
}
