//! The simulated robot: a Go1-sized circular footprint driven by velocity commands under
//! velocity and acceleration limits (unicycle or holonomic), and the camera mounted on it.

use crate::geom::{Mat3, PlanarPose, Quat, RigidPose, Vec3};
use lac_shared::geometry::wrap_angle;
use lac_shared::{Pose2, Pose3, VelocityCommand};
use serde::{Deserialize, Serialize};

/// How velocity commands move the base.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DriveModel {
    /// Forward speed and turn rate; lateral commands are ignored.
    #[default]
    Unicycle,
    /// Forward, lateral and turn rate (a legged robot can side-step).
    Holonomic,
}

/// Velocity and acceleration limits (SI units, positive magnitudes; an acceleration of 0
/// or infinity means unlimited).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotLimits {
    pub max_forward: f64,
    pub max_backward: f64,
    pub max_lateral: f64,
    pub max_angular: f64,
    /// Per axis, forward and lateral.
    pub max_linear_accel: f64,
    pub max_angular_accel: f64,
}

impl Default for RobotLimits {
    fn default() -> Self {
        Self {
            max_forward: 1.0,
            max_backward: 0.5,
            max_lateral: 0.5,
            max_angular: 1.5,
            max_linear_accel: 1.0,
            max_angular_accel: 3.0,
        }
    }
}

/// Where the camera sits on the base (base frame: x forward, y left, z up, origin on
/// the floor under the footprint centre).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CameraMount {
    pub x: f64,
    pub y: f64,
    /// Height of the optical centre above the floor.
    pub z: f64,
    /// Downward tilt of the optical axis, degrees.
    pub pitch_deg: f64,
    /// Left turn of the optical axis, degrees.
    pub yaw_deg: f64,
}

impl Default for CameraMount {
    fn default() -> Self {
        Self { x: 0.28, y: 0.0, z: 0.5, pitch_deg: 0.0, yaw_deg: 0.0 }
    }
}

impl CameraMount {
    /// The optical frame (z forward, x right, y down) in the base frame.
    pub fn camera_to_base(&self) -> Pose3 {
        // Columns: the optical x, y, z axes expressed in a level, forward-looking base.
        let optical_in_base = Mat3::from_columns(
            Vec3::new(0.0, -1.0, 0.0),
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(1.0, 0.0, 0.0),
        );
        let r = Mat3::rot_z(self.yaw_deg.to_radians())
            .mul_mat(&Mat3::rot_y(self.pitch_deg.to_radians()))
            .mul_mat(&optical_in_base);
        Pose3::from_parts(Vec3::new(self.x, self.y, self.z), Quat::from_mat3(&r))
    }
}

/// Footprint, limits, drive model and camera of the robot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotConfig {
    /// Footprint radius (metres); Go1 is about 0.3.
    pub radius: f64,
    /// Top of the body (metres): objects entirely above it do not collide.
    pub height: f64,
    pub drive: DriveModel,
    pub limits: RobotLimits,
    pub camera: CameraMount,
}

impl Default for RobotConfig {
    fn default() -> Self {
        Self {
            radius: 0.3,
            height: 0.5,
            drive: DriveModel::Unicycle,
            limits: RobotLimits::default(),
            camera: CameraMount::default(),
        }
    }
}

/// Longest integration sub-step (seconds).
const MAX_SUBSTEP: f64 = 0.01;

/// The robot's configuration and state: pose and current body velocity.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    config: RobotConfig,
    pose: Pose2,
    velocity: VelocityCommand,
    odometer: f64,
}

impl Robot {
    pub fn new(config: RobotConfig, pose: Pose2) -> Self {
        Self { config, pose, velocity: VelocityCommand::default(), odometer: 0.0 }
    }

    pub fn config(&self) -> &RobotConfig {
        &self.config
    }

    pub fn pose(&self) -> Pose2 {
        self.pose
    }

    /// Current body velocity (after limits).
    pub fn velocity(&self) -> VelocityCommand {
        self.velocity
    }

    /// Distance travelled so far (metres).
    pub fn odometer(&self) -> f64 {
        self.odometer
    }

    /// Puts the robot at `pose`, at rest.
    pub fn reset(&mut self, pose: Pose2) {
        self.pose = pose;
        self.velocity = VelocityCommand::default();
        self.odometer = 0.0;
    }

    /// The command clamped to the velocity limits (and to the drive model).
    pub fn clamp_command(&self, cmd: VelocityCommand) -> VelocityCommand {
        let l = &self.config.limits;
        let finite = |v: f64| if v.is_finite() { v } else { 0.0 };
        VelocityCommand {
            stamp: cmd.stamp,
            linear_x: finite(cmd.linear_x).clamp(-l.max_backward, l.max_forward),
            linear_y: match self.config.drive {
                DriveModel::Unicycle => 0.0,
                DriveModel::Holonomic => finite(cmd.linear_y).clamp(-l.max_lateral, l.max_lateral),
            },
            angular_z: finite(cmd.angular_z).clamp(-l.max_angular, l.max_angular),
        }
    }

    /// Drives for `dt` seconds towards `cmd`: velocities move towards the clamped command
    /// at no more than the acceleration limits, and the pose follows the exact path of the
    /// resulting piecewise-linear velocities (integrated in sub-steps of 10 ms).
    pub fn step(&mut self, cmd: VelocityCommand, dt: f64) {
        if !(dt.is_finite() && dt > 0.0) {
            return;
        }
        let target = self.clamp_command(cmd);
        let l = self.config.limits;
        let steps = (dt / MAX_SUBSTEP).ceil().max(1.0) as usize;
        let h = dt / steps as f64;
        for _ in 0..steps {
            let (vx, ax) = ramp(self.velocity.linear_x, target.linear_x, l.max_linear_accel, h);
            let (vy, ay) = ramp(self.velocity.linear_y, target.linear_y, l.max_linear_accel, h);
            let (wz, aw) = ramp(self.velocity.angular_z, target.angular_z, l.max_angular_accel, h);
            self.advance_pose(ax, ay, aw, h);
            self.velocity = VelocityCommand::new(vx, vy, wz);
        }
    }

    fn advance_pose(&mut self, vx: f64, vy: f64, wz: f64, h: f64) {
        let th0 = self.pose.yaw;
        let th1 = th0 + wz * h;
        // Integrals of cos and sin of the heading over the sub-step.
        let (ic, is) = if wz.abs() < 1e-9 {
            (th0.cos() * h, th0.sin() * h)
        } else {
            ((th1.sin() - th0.sin()) / wz, (th0.cos() - th1.cos()) / wz)
        };
        self.pose.x += vx * ic - vy * is;
        self.pose.y += vx * is + vy * ic;
        self.pose.yaw = wrap_angle(th1);
        self.odometer += vx.hypot(vy) * h;
    }

    /// The camera's optical frame in the base frame.
    pub fn camera_to_base(&self) -> Pose3 {
        self.config.camera.camera_to_base()
    }

    /// The base frame (on the floor) in the world.
    pub fn base_in_world(&self) -> Pose3 {
        self.pose.to_pose3()
    }

    /// The camera's optical frame in the world.
    pub fn camera_in_world(&self) -> Pose3 {
        self.base_in_world().compose_rigid(&self.camera_to_base())
    }
}

/// Moves `v` towards `target` by at most `accel * h`; returns the new velocity and the
/// mean velocity over the sub-step (exact for a linear ramp that may stop part-way).
fn ramp(v: f64, target: f64, accel: f64, h: f64) -> (f64, f64) {
    let gap = target - v;
    if accel <= 0.0 || !accel.is_finite() {
        return (target, target);
    }
    let reach = gap.abs() / accel;
    if reach >= h {
        let v1 = v + gap.signum() * accel * h;
        (v1, 0.5 * (v + v1))
    } else {
        let distance = 0.5 * (v + target) * reach + target * (h - reach);
        (target, distance / h)
    }
}
