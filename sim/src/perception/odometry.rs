//! Drift of the pose the edge is given: odometry integrated from the robot's true motion
//! with a distance scale error and a heading drift per metre, both drawn once per run,
//! so the pose error grows with the distance travelled as wheel or leg odometry does.

use lac_shared::Pose2;
use lac_shared::geometry::wrap_angle;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use super::profile::OdometryParams;

/// Odometry of one run.
#[derive(Debug, Clone)]
pub struct DriftingOdometry {
    /// Fractional error of every distance travelled.
    pub scale_error: f64,
    /// Heading error added per metre travelled (rad/m).
    pub heading_drift_rad_per_m: f64,
    last_true: Option<Pose2>,
    estimate: Pose2,
}

impl DriftingOdometry {
    /// Draws the run's scale error and heading drift.
    pub fn new(params: &OdometryParams, rng: &mut impl Rng) -> Self {
        let a: f64 = StandardNormal.sample(rng);
        let b: f64 = StandardNormal.sample(rng);
        Self::with_errors(params.scale_error_std * a, params.heading_drift_std_rad_per_m * b)
    }

    /// Odometry with fixed errors.
    pub fn with_errors(scale_error: f64, heading_drift_rad_per_m: f64) -> Self {
        Self { scale_error, heading_drift_rad_per_m, last_true: None, estimate: Pose2::default() }
    }

    /// The odometry pose after the robot moved to `true_pose`; the first call starts
    /// the odometry at the true pose.
    pub fn update(&mut self, true_pose: Pose2) -> Pose2 {
        let Some(last) = self.last_true.replace(true_pose) else {
            self.estimate = true_pose;
            return true_pose;
        };
        // The motion in the previous base frame.
        let (dx, dy) = (true_pose.x - last.x, true_pose.y - last.y);
        let (s, c) = last.yaw.sin_cos();
        let (fx, fy) = (c * dx + s * dy, -s * dx + c * dy);
        let distance = fx.hypot(fy);
        let turn = wrap_angle(true_pose.yaw - last.yaw);
        let (es, ec) = self.estimate.yaw.sin_cos();
        let k = 1.0 + self.scale_error;
        self.estimate.x += k * (ec * fx - es * fy);
        self.estimate.y += k * (es * fx + ec * fy);
        self.estimate.yaw =
            wrap_angle(self.estimate.yaw + turn + self.heading_drift_rad_per_m * distance);
        self.estimate
    }
}
