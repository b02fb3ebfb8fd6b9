//! Ground-truth trajectory sampled at arbitrary times: linear interpolation of position and
//! spherical linear interpolation of rotation between the two bracketing rows.

use nalgebra::{Isometry3, Translation3, UnitQuaternion};

use super::lists::StampedPose;

/// Ground-truth poses sorted by time stamp.
#[derive(Debug, Clone)]
pub struct Trajectory {
    rows: Vec<StampedPose>,
}

impl Trajectory {
    /// Sorts the rows by time stamp (the file's order is not trusted).
    pub fn new(mut rows: Vec<StampedPose>) -> Self {
        rows.sort_by(|a, b| a.stamp.total_cmp(&b.stamp));
        Self { rows }
    }

    /// First and last time stamp, or `None` when the trajectory is empty.
    pub fn time_range(&self) -> Option<(f64, f64)> {
        Some((self.rows.first()?.stamp, self.rows.last()?.stamp))
    }

    /// The pose at `stamp`, or `None` outside the trajectory's time range.
    pub fn pose_at(&self, stamp: f64) -> Option<Isometry3<f64>> {
        let (start, end) = self.time_range()?;
        if !(start..=end).contains(&stamp) {
            return None;
        }
        let after = self.rows.partition_point(|row| row.stamp < stamp);
        let upper = self.rows.get(after)?;
        if upper.stamp == stamp || after == 0 {
            return Some(upper.pose);
        }
        let lower = &self.rows[after - 1];
        let t = (stamp - lower.stamp) / (upper.stamp - lower.stamp);
        Some(interpolate(&lower.pose, &upper.pose, t))
    }
}

/// Pose a fraction `t` of the way from `a` to `b`.
fn interpolate(a: &Isometry3<f64>, b: &Isometry3<f64>, t: f64) -> Isometry3<f64> {
    let position = a.translation.vector.lerp(&b.translation.vector, t);
    let rotation = slerp(&a.rotation, &b.rotation, t);
    Isometry3::from_parts(Translation3::from(position), rotation)
}

/// Shortest-path slerp; when the two rotations are too close for the slerp formula to be
/// defined they are the same rotation to within rounding, so `a` is returned.
fn slerp(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>, t: f64) -> UnitQuaternion<f64> {
    a.try_slerp(b, t, 1e-12).unwrap_or(*a)
}
