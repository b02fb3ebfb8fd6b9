//! Whether a straight move of the robot's centre meets a line segment drawn across the
//! floor: exact segment-segment intersection of the step's path with the segment, so a
//! step that jumps over the segment counts as much as one that ends on it.

use crate::geom::Vec2;

/// Which side of the line through `a` and `b` point `p` lies on: positive to the left,
/// negative to the right, zero on the line.
fn orientation(a: Vec2, b: Vec2, p: Vec2) -> f64 {
    (b - a).cross(p - a)
}

/// Whether the closed segments `p0`–`p1` (a step, possibly of zero length) and `a`–`b`
/// share at least one point: the step crosses the segment in either direction, ends or
/// starts on it, touches one of its endpoints, or runs along it.
pub fn step_meets_segment(p0: Vec2, p1: Vec2, a: Vec2, b: Vec2) -> bool {
    let d0 = orientation(a, b, p0);
    let d1 = orientation(a, b, p1);
    if d0 == 0.0 && d1 == 0.0 {
        // The step lies on the segment's line: they meet when their spans along it overlap.
        let axis = b - a;
        let (s0, s1) = (axis.dot(p0 - a), axis.dot(p1 - a));
        let (lo, hi) = (s0.min(s1), s0.max(s1));
        return hi >= 0.0 && lo <= axis.norm_squared();
    }
    if (d0 > 0.0 && d1 > 0.0) || (d0 < 0.0 && d1 < 0.0) {
        return false;
    }
    let e0 = orientation(p0, p1, a);
    let e1 = orientation(p0, p1, b);
    !((e0 > 0.0 && e1 > 0.0) || (e0 < 0.0 && e1 < 0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    const A: Vec2 = Vec2::new(2.0, 0.0);
    const B: Vec2 = Vec2::new(2.0, 4.0);

    fn v(x: f64, y: f64) -> Vec2 {
        Vec2::new(x, y)
    }

    #[test]
    fn crossing_in_either_direction_meets() {
        assert!(step_meets_segment(v(1.9, 1.0), v(2.1, 1.0), A, B));
        assert!(step_meets_segment(v(2.1, 1.0), v(1.9, 1.0), A, B));
        // Diagonal steps, and the segment given the other way round.
        assert!(step_meets_segment(v(1.5, 0.5), v(2.5, 1.5), A, B));
        assert!(step_meets_segment(v(2.5, 3.9), v(1.5, 3.0), B, A));
    }

    #[test]
    fn a_step_that_jumps_across_within_one_step_meets() {
        // Both ends are far from the segment, on opposite sides: sampling the ends alone
        // would never see the robot near it.
        assert!(step_meets_segment(v(0.0, 2.0), v(4.0, 2.0), A, B));
        assert!(step_meets_segment(v(4.0, 3.0), v(0.0, 1.0), A, B));
    }

    #[test]
    fn steps_on_one_side_or_past_the_ends_do_not_meet() {
        assert!(!step_meets_segment(v(0.0, 1.0), v(1.99, 1.0), A, B));
        assert!(!step_meets_segment(v(3.0, 1.0), v(2.01, 3.0), A, B));
        // Crossing the segment's line beyond its ends is not crossing the segment.
        assert!(!step_meets_segment(v(1.0, 4.5), v(3.0, 4.5), A, B));
        assert!(!step_meets_segment(v(1.0, -0.1), v(3.0, -0.1), A, B));
    }

    #[test]
    fn touching_counts_at_the_endpoints_and_at_the_step_ends() {
        // Through an endpoint of the segment.
        assert!(step_meets_segment(v(1.0, 4.0), v(3.0, 4.0), A, B));
        assert!(step_meets_segment(v(1.0, -1.0), v(3.0, 1.0), A, B));
        // A step that ends on the segment, starts on it, or stands on it.
        assert!(step_meets_segment(v(1.0, 2.0), v(2.0, 2.0), A, B));
        assert!(step_meets_segment(v(2.0, 2.0), v(1.0, 2.0), A, B));
        assert!(step_meets_segment(v(2.0, 2.0), v(2.0, 2.0), A, B));
        // A step ending on the segment's line just past its end does not touch it.
        assert!(!step_meets_segment(v(1.0, 4.01), v(2.0, 4.01), A, B));
        assert!(!step_meets_segment(v(2.0, 4.01), v(2.0, 4.01), A, B));
    }

    #[test]
    fn parallel_motion_meets_only_along_the_segment_itself() {
        // Parallel, beside the segment: never.
        assert!(!step_meets_segment(v(1.9, 0.0), v(1.9, 4.0), A, B));
        assert!(!step_meets_segment(v(2.1, -1.0), v(2.1, 5.0), A, B));
        // On its line: only where the spans overlap (touching at an end included).
        assert!(step_meets_segment(v(2.0, 1.0), v(2.0, 3.0), A, B));
        assert!(step_meets_segment(v(2.0, -1.0), v(2.0, 5.0), A, B));
        assert!(step_meets_segment(v(2.0, 5.0), v(2.0, 4.0), A, B));
        assert!(!step_meets_segment(v(2.0, 4.5), v(2.0, 6.0), A, B));
        assert!(!step_meets_segment(v(2.0, -0.5), v(2.0, -2.0), A, B));
    }

    /// Brute force: the two segments meet when some sampled point of the step is within
    /// a hair of the segment (only used away from touching cases).
    fn sampled(p0: Vec2, p1: Vec2, a: Vec2, b: Vec2) -> bool {
        let ab = b - a;
        (0..=10_000).any(|i| {
            let p = p0 + (p1 - p0) * (i as f64 / 10_000.0);
            let s = (ab.dot(p - a) / ab.norm_squared()).clamp(0.0, 1.0);
            p.distance(a + ab * s) < 1e-3
        })
    }

    #[test]
    fn agrees_with_dense_sampling_on_a_grid_of_steps() {
        let pts: Vec<Vec2> = (0..7)
            .flat_map(|i| (0..7).map(move |j| v(0.37 + 0.61 * i as f64, -0.83 + 0.93 * j as f64)))
            .collect();
        for &p0 in &pts {
            for &p1 in &pts {
                assert_eq!(
                    step_meets_segment(p0, p1, A, B),
                    sampled(p0, p1, A, B),
                    "{p0:?} -> {p1:?}"
                );
            }
        }
    }
}
