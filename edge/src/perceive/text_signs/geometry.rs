//! Plane geometry for text boxes: convex hull, minimum-area rectangle (rotating edges
//! of the hull), corner ordering and convex-polygon fill.

/// A point in pixel coordinates.
pub type Point = [f64; 2];

/// Convex hull (counter-clockwise in image coordinates, no repeated points); Andrew's
/// monotone chain.
pub fn convex_hull(points: &[Point]) -> Vec<Point> {
    let mut pts: Vec<Point> = points.to_vec();
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: Point, a: Point, b: Point| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull: Vec<Point> = Vec::with_capacity(pts.len() * 2);
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &Point>> =
            if pass == 0 { Box::new(pts.iter()) } else { Box::new(pts.iter().rev()) };
        for &p in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

/// A rotated rectangle: centre, side lengths along `axis` and its normal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotatedRect {
    pub center: Point,
    /// Unit direction of the first side.
    pub axis: Point,
    pub width: f64,
    pub height: f64,
}

impl RotatedRect {
    pub fn area(&self) -> f64 {
        self.width * self.height
    }

    pub fn short_side(&self) -> f64 {
        self.width.min(self.height)
    }

    /// The rectangle grown by `d` on every side.
    pub fn expanded(&self, d: f64) -> RotatedRect {
        RotatedRect { width: self.width + 2.0 * d, height: self.height + 2.0 * d, ..*self }
    }

    /// Corners ordered top-left, top-right, bottom-right, bottom-left (image axes).
    pub fn corners(&self) -> [Point; 4] {
        let (u, v) = (self.axis, [-self.axis[1], self.axis[0]]);
        let (hw, hh) = (self.width / 2.0, self.height / 2.0);
        let c = self.center;
        let pts = [
            [c[0] - u[0] * hw - v[0] * hh, c[1] - u[1] * hw - v[1] * hh],
            [c[0] + u[0] * hw - v[0] * hh, c[1] + u[1] * hw - v[1] * hh],
            [c[0] + u[0] * hw + v[0] * hh, c[1] + u[1] * hw + v[1] * hh],
            [c[0] - u[0] * hw + v[0] * hh, c[1] - u[1] * hw + v[1] * hh],
        ];
        order_corners(pts)
    }
}

/// Orders four corners as top-left, top-right, bottom-right, bottom-left: the two
/// left-most points by y give top-left and bottom-left, the others the right pair.
pub fn order_corners(mut pts: [Point; 4]) -> [Point; 4] {
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let (mut l, mut r) = ([pts[0], pts[1]], [pts[2], pts[3]]);
    l.sort_by(|a, b| a[1].total_cmp(&b[1]));
    r.sort_by(|a, b| a[1].total_cmp(&b[1]));
    [l[0], r[0], r[1], l[1]]
}

/// The minimum-area rectangle around `points` (one side lies on a hull edge), or
/// `None` for fewer than one point.
pub fn min_area_rect(points: &[Point]) -> Option<RotatedRect> {
    let hull = convex_hull(points);
    let first = *hull.first()?;
    if hull.len() < 3 {
        let last = *hull.last()?;
        let (dx, dy) = (last[0] - first[0], last[1] - first[1]);
        let len = dx.hypot(dy);
        let axis = if len > 0.0 { [dx / len, dy / len] } else { [1.0, 0.0] };
        let center = [(first[0] + last[0]) / 2.0, (first[1] + last[1]) / 2.0];
        return Some(RotatedRect { center, axis, width: len, height: 0.0 });
    }
    let mut best: Option<(f64, RotatedRect)> = None;
    for i in 0..hull.len() {
        let (a, b) = (hull[i], hull[(i + 1) % hull.len()]);
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        if len == 0.0 {
            continue;
        }
        let u = [(b[0] - a[0]) / len, (b[1] - a[1]) / len];
        let v = [-u[1], u[0]];
        let (mut umin, mut umax, mut vmin, mut vmax) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for p in &hull {
            let (pu, pv) = (p[0] * u[0] + p[1] * u[1], p[0] * v[0] + p[1] * v[1]);
            umin = umin.min(pu);
            umax = umax.max(pu);
            vmin = vmin.min(pv);
            vmax = vmax.max(pv);
        }
        let area = (umax - umin) * (vmax - vmin);
        if best.as_ref().is_none_or(|(b, _)| area < *b) {
            let (cu, cv) = ((umin + umax) / 2.0, (vmin + vmax) / 2.0);
            let center = [cu * u[0] + cv * v[0], cu * u[1] + cv * v[1]];
            best = Some((
                area,
                RotatedRect { center, axis: u, width: umax - umin, height: vmax - vmin },
            ));
        }
    }
    best.map(|(_, r)| r)
}

/// Whether `p` lies inside or on the convex polygon `poly` (any orientation).
pub fn inside_convex(poly: &[Point], p: Point) -> bool {
    let mut sign = 0.0f64;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let c = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
        if c.abs() < 1e-9 {
            continue;
        }
        if sign == 0.0 {
            sign = c.signum();
        } else if c.signum() != sign {
            return false;
        }
    }
    true
}

/// Pixels `(x, y)` of a `width x height` grid whose centres lie in the convex polygon.
pub fn fill_convex(
    poly: &[Point],
    width: usize,
    height: usize,
    mut visit: impl FnMut(usize, usize),
) {
    if poly.is_empty() || width == 0 || height == 0 {
        return;
    }
    let clamp = |v: f64, hi: usize| v.max(0.0).min(hi as f64 - 1.0);
    let x0 = clamp(poly.iter().map(|p| p[0]).fold(f64::MAX, f64::min).floor(), width) as usize;
    let x1 = clamp(poly.iter().map(|p| p[0]).fold(f64::MIN, f64::max).ceil(), width) as usize;
    let y0 = clamp(poly.iter().map(|p| p[1]).fold(f64::MAX, f64::min).floor(), height) as usize;
    let y1 = clamp(poly.iter().map(|p| p[1]).fold(f64::MIN, f64::max).ceil(), height) as usize;
    for y in y0..=y1 {
        for x in x0..=x1 {
            if inside_convex(poly, [x as f64, y as f64]) {
                visit(x, y);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn axis_aligned_block_gives_its_rectangle() {
        let pts: Vec<Point> =
            (0..10).flat_map(|x| (0..4).map(move |y| [x as f64 + 5.0, y as f64 + 2.0])).collect();
        let r = min_area_rect(&pts).unwrap();
        let (w, h) = (r.width.max(r.height), r.width.min(r.height));
        assert!((w - 9.0).abs() < 1e-9 && (h - 3.0).abs() < 1e-9, "{r:?}");
        let c = r.corners();
        assert!((c[0][0] - 5.0).abs() < 1e-9 && (c[0][1] - 2.0).abs() < 1e-9, "{c:?}");
        assert!((c[2][0] - 14.0).abs() < 1e-9 && (c[2][1] - 5.0).abs() < 1e-9, "{c:?}");
    }

    #[test]
    fn rotated_square_is_found_at_its_angle() {
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let pts = vec![[0.0, 0.0], [10.0 * s, 10.0 * s], [0.0, 20.0 * s], [-10.0 * s, 10.0 * s]];
        let r = min_area_rect(&pts).unwrap();
        assert!((r.area() - 100.0).abs() < 1e-6, "{r:?}");
    }

    proptest! {
        /// Against brute force over many directions: no direction gives a smaller
        /// enclosing rectangle, and every point is inside the one found.
        #[test]
        fn min_area_rect_is_minimal_and_encloses(pts in prop::collection::vec((0.0f64..50.0, 0.0f64..50.0), 3..30)) {
            let pts: Vec<Point> = pts.into_iter().map(|(x, y)| [x, y]).collect();
            let r = min_area_rect(&pts).unwrap();
            for k in 0..720 {
                let t = k as f64 * std::f64::consts::PI / 720.0;
                let (u, v) = ([t.cos(), t.sin()], [-t.sin(), t.cos()]);
                let proj = |a: Point| (a[0] * u[0] + a[1] * u[1], a[0] * v[0] + a[1] * v[1]);
                let (mut a0, mut a1, mut b0, mut b1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
                for p in &pts {
                    let (pu, pv) = proj(*p);
                    a0 = a0.min(pu); a1 = a1.max(pu); b0 = b0.min(pv); b1 = b1.max(pv);
                }
                prop_assert!(r.area() <= (a1 - a0) * (b1 - b0) + 1e-6);
            }
            let grown = r.expanded(1e-6).corners();
            for p in &pts {
                prop_assert!(inside_convex(&grown, *p), "{p:?} outside {grown:?}");
            }
        }

        #[test]
        fn hull_contains_all_points(pts in prop::collection::vec((0.0f64..50.0, 0.0f64..50.0), 3..40)) {
            let pts: Vec<Point> = pts.into_iter().map(|(x, y)| [x, y]).collect();
            let hull = convex_hull(&pts);
            if hull.len() >= 3 {
                for p in &pts {
                    prop_assert!(inside_convex(&hull, *p));
                }
            }
        }
    }
}
