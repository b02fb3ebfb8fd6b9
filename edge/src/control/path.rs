//! The reference path as the critics use it: projection of the robot onto the polyline,
//! the lookahead point ahead of that projection, and rasterisation of the remaining path
//! into grid cells (the seeds of the path-distance field).

use super::error::ControlError;

/// Where the robot is along the path and where the path-follow critic pulls it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathProjection {
    /// Index of the segment (`path[i] -> path[i + 1]`) holding the projection; 0 for a
    /// one-point path.
    pub segment: usize,
    /// The projected point.
    pub point: (f64, f64),
    /// Distance from the robot to the projected point (m).
    pub distance: f64,
    /// The point `lookahead` metres of arc length further along (clamped to the path end).
    pub lookahead_point: (f64, f64),
}

/// Rejects non-finite points, naming the first.
pub fn validate_path(path: &[(f64, f64)]) -> Result<(), ControlError> {
    match path.iter().enumerate().find(|(_, p)| !(p.0.is_finite() && p.1.is_finite())) {
        Some((index, &(x, y))) => Err(ControlError::NonFinitePath { index, x, y }),
        None => Ok(()),
    }
}

/// Projects `robot` onto the nearest segment of `path` (first one on ties) and walks
/// `lookahead` metres forward from there. `None` for an empty path.
pub fn project(path: &[(f64, f64)], robot: (f64, f64), lookahead: f64) -> Option<PathProjection> {
    let first = *path.first()?;
    let mut best = PathProjection {
        segment: 0,
        point: first,
        distance: dist(first, robot),
        lookahead_point: first,
    };
    for (i, pair) in path.windows(2).enumerate() {
        let q = closest_on_segment(pair[0], pair[1], robot);
        let d = dist(q, robot);
        if d < best.distance {
            best.segment = i;
            best.point = q;
            best.distance = d;
        }
    }
    best.lookahead_point = walk(path, best.segment, best.point, lookahead);
    Some(best)
}

/// The point `length` metres of arc length after `from` (lying on segment `segment`),
/// clamped to the path's end.
pub fn walk(path: &[(f64, f64)], segment: usize, from: (f64, f64), length: f64) -> (f64, f64) {
    let mut left = length;
    let mut at = from;
    for next in path.iter().skip(segment + 1) {
        let d = dist(at, *next);
        if d >= left && d > 0.0 {
            let t = left / d;
            return (at.0 + (next.0 - at.0) * t, at.1 + (next.1 - at.1) * t);
        }
        left -= d;
        at = *next;
    }
    at
}

/// Calls `mark(x, y, s)` at world points along the path from `from` (on segment
/// `segment`) to its end, at most `step` metres apart, with `s` the arc length from `from`,
/// for the parts inside the box `[x0, y0, x1, y1]` (segments are clipped first, so long
/// segments cost nothing).
pub fn rasterize(
    path: &[(f64, f64)],
    segment: usize,
    from: (f64, f64),
    bounds: [f64; 4],
    step: f64,
    mut mark: impl FnMut(f64, f64, f64),
) {
    let mut at = from;
    if path.len() == 1 {
        if inside(at, bounds) {
            mark(at.0, at.1, 0.0);
        }
        return;
    }
    let mut s_at = 0.0;
    for next in path.iter().skip(segment + 1) {
        if let Some((a, b)) = clip(at, *next, bounds) {
            let s_a = s_at + dist(at, a);
            let len = dist(a, b);
            let n = (len / step).ceil() as usize;
            for k in 0..=n {
                let t = if n == 0 { 0.0 } else { k as f64 / n as f64 };
                mark(a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t, s_a + len * t);
            }
        }
        s_at += dist(at, *next);
        at = *next;
    }
}

fn inside(p: (f64, f64), [x0, y0, x1, y1]: [f64; 4]) -> bool {
    p.0 >= x0 && p.0 <= x1 && p.1 >= y0 && p.1 <= y1
}

/// Liang-Barsky clipping of segment `a -> b` to the box.
fn clip(
    a: (f64, f64),
    b: (f64, f64),
    [x0, y0, x1, y1]: [f64; 4],
) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [(-dx, a.0 - x0), (dx, x1 - a.0), (-dy, a.1 - y0), (dy, y1 - a.1)] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 <= t1).then_some(((a.0 + dx * t0, a.1 + dy * t0), (a.0 + dx * t1, a.1 + dy * t1)))
}

fn dist(a: (f64, f64), b: (f64, f64)) -> f64 {
    (a.0 - b.0).hypot(a.1 - b.1)
}

fn closest_on_segment(a: (f64, f64), b: (f64, f64), p: (f64, f64)) -> (f64, f64) {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    if len2 <= 0.0 {
        return a;
    }
    let t = (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0);
    (a.0 + dx * t, a.1 + dy * t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn projection_and_lookahead_on_an_l_shaped_path() {
        let path = [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0)];
        let p = project(&path, (1.0, 0.3), 1.5).unwrap();
        assert_eq!(p.segment, 0);
        assert!((p.point.0 - 1.0).abs() < 1e-12 && p.point.1.abs() < 1e-12);
        assert!((p.distance - 0.3).abs() < 1e-12);
        assert!((p.lookahead_point.0 - 2.0).abs() < 1e-12);
        assert!((p.lookahead_point.1 - 0.5).abs() < 1e-12);
        let end = project(&path, (1.0, 0.3), 10.0).unwrap();
        assert_eq!(end.lookahead_point, (2.0, 2.0));
        assert!(project(&[], (0.0, 0.0), 1.0).is_none());
    }

    #[test]
    fn rasterisation_touches_every_cell_on_a_diagonal_and_clips() {
        let mut cells = std::collections::BTreeSet::new();
        let path = [(0.05, 0.05), (1.05, 1.05), (1e9, 1.05)];
        rasterize(&path, 0, (0.05, 0.05), [0.0, 0.0, 2.0, 2.0], 0.05, |x, y, s| {
            assert!((0.0..=2.0).contains(&x) && (0.0..=2.0).contains(&y));
            let along = if x <= 1.05 + 1e-9 {
                (x - 0.05) * std::f64::consts::SQRT_2
            } else {
                2f64.sqrt() + x - 1.05
            };
            assert!((s - along).abs() < 1e-9, "arc length {s} at ({x}, {y}), expected {along}");
            cells.insert(((x / 0.1).floor() as i64, (y / 0.1).floor() as i64));
        });
        for i in 0..=10 {
            assert!(cells.contains(&(i, i)), "missing cell {i}");
        }
        assert!(cells.contains(&(19, 10)));
        assert_eq!(clip((5.0, 5.0), (6.0, 6.0), [0.0, 0.0, 2.0, 2.0]), None);
    }

    #[test]
    fn non_finite_points_are_named() {
        let err = validate_path(&[(0.0, 0.0), (f64::NAN, 1.0)]).unwrap_err();
        assert!(matches!(err, ControlError::NonFinitePath { index: 1, .. }));
    }
}
