//! Robot kinematics for the controller: state, command and pose types, the unicycle and
//! holonomic motion models, and the velocity / acceleration limits every command obeys.

use serde::{Deserialize, Serialize};

/// Which velocities the base can command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MotionModel {
    /// Forward speed and yaw rate; lateral speed is always 0 (differential drive, legged gait
    /// used as a unicycle).
    #[default]
    Unicycle,
    /// Forward, lateral and yaw rate (omni base, or a legged robot allowed to side-step).
    Holonomic,
}

impl MotionModel {
    pub fn is_holonomic(self) -> bool {
        matches!(self, MotionModel::Holonomic)
    }
}

/// Velocity box. Defaults are Nav2's MPPI defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VelocityLimits {
    /// Most negative forward speed (m/s), `<= 0`.
    pub vx_min: f64,
    /// Largest forward speed (m/s), `> 0`.
    pub vx_max: f64,
    /// Largest |lateral speed| (m/s); ignored by the unicycle model.
    pub vy_max: f64,
    /// Largest |yaw rate| (rad/s).
    pub w_max: f64,
}

impl Default for VelocityLimits {
    fn default() -> Self {
        Self { vx_min: -0.35, vx_max: 0.5, vy_max: 0.5, w_max: 1.9 }
    }
}

/// Largest |change| of each velocity per second, applied in rollouts and to the output.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AccelLimits {
    /// m/s^2 on the forward speed.
    pub ax_max: f64,
    /// m/s^2 on the lateral speed.
    pub ay_max: f64,
    /// rad/s^2 on the yaw rate.
    pub aw_max: f64,
}

impl Default for AccelLimits {
    fn default() -> Self {
        Self { ax_max: 3.0, ay_max: 3.0, aw_max: 3.5 }
    }
}

/// Pose and body-frame velocity of the robot in the world frame of the cost grid.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct RobotState {
    pub x: f64,
    pub y: f64,
    pub yaw: f64,
    /// Forward speed (m/s).
    pub v: f64,
    /// Lateral speed (m/s, left positive).
    pub vy: f64,
    /// Yaw rate (rad/s, counter-clockwise positive).
    pub w: f64,
}

impl RobotState {
    pub fn new(x: f64, y: f64, yaw: f64) -> Self {
        Self { x, y, yaw, ..Self::default() }
    }
}

/// A body-frame velocity command.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Command {
    pub v: f64,
    pub vy: f64,
    pub w: f64,
}

/// A point of a predicted trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose {
    pub x: f64,
    pub y: f64,
    pub yaw: f64,
}

/// Per-channel bounds in the order (v, vy, w) as the rollouts use them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ChannelBounds {
    pub lo: [f32; 3],
    pub hi: [f32; 3],
    /// Largest change per step of `dt`.
    pub step: [f32; 3],
}

impl ChannelBounds {
    pub fn new(model: MotionModel, v: &VelocityLimits, a: &AccelLimits, dt: f64) -> Self {
        let vy = if model.is_holonomic() { v.vy_max } else { 0.0 };
        Self {
            lo: [v.vx_min as f32, -vy as f32, -v.w_max as f32],
            hi: [v.vx_max as f32, vy as f32, v.w_max as f32],
            step: [(a.ax_max * dt) as f32, (a.ay_max * dt) as f32, (a.aw_max * dt) as f32],
        }
    }
}

/// Clamps `wanted` into the velocity box, then to within one step of acceleration from
/// `previous` (which must itself be inside the box, so the result stays inside it too).
pub fn limit_command(
    wanted: Command,
    previous: Command,
    model: MotionModel,
    velocity: &VelocityLimits,
    accel: &AccelLimits,
    dt: f64,
) -> Command {
    let limit = |want: f64, prev: f64, lo: f64, hi: f64, step: f64| {
        let boxed = if want.is_finite() { want.clamp(lo, hi) } else { prev.clamp(lo, hi) };
        boxed.clamp(prev - step, prev + step).clamp(lo, hi)
    };
    let vy_max = if model.is_holonomic() { velocity.vy_max } else { 0.0 };
    Command {
        v: limit(wanted.v, previous.v, velocity.vx_min, velocity.vx_max, accel.ax_max * dt),
        vy: limit(wanted.vy, previous.vy, -vy_max, vy_max, accel.ay_max * dt),
        w: limit(wanted.w, previous.w, -velocity.w_max, velocity.w_max, accel.aw_max * dt),
    }
}

/// Clamps a measured velocity into the box (used as the "previous command" after a reset).
pub fn clamp_to_box(c: Command, model: MotionModel, velocity: &VelocityLimits) -> Command {
    let finite = |x: f64| if x.is_finite() { x } else { 0.0 };
    let vy_max = if model.is_holonomic() { velocity.vy_max } else { 0.0 };
    Command {
        v: finite(c.v).clamp(velocity.vx_min, velocity.vx_max),
        vy: finite(c.vy).clamp(-vy_max, vy_max),
        w: finite(c.w).clamp(-velocity.w_max, velocity.w_max),
    }
}

/// One forward-Euler step of the model, the integration the rollouts use.
pub fn euler_step(pose: Pose, cmd: Command, dt: f64) -> Pose {
    let (s, c) = pose.yaw.sin_cos();
    Pose {
        x: pose.x + (cmd.v * c - cmd.vy * s) * dt,
        y: pose.y + (cmd.v * s + cmd.vy * c) * dt,
        yaw: pose.yaw + cmd.w * dt,
    }
}

/// Rotates the unit vector `(c, s)` by the small angle `a` (|a| <= 0.35 rad keeps the
/// error below 1e-7): a degree-6/7 Taylor expansion of cos/sin, cheaper than `sin_cos`.
#[inline(always)]
pub(crate) fn rotate_small(c: f32, s: f32, a: f32) -> (f32, f32) {
    let a2 = a * a;
    let ca = 1.0 - a2 * (0.5 - a2 * (1.0 / 24.0 - a2 * (1.0 / 720.0)));
    let sa = a * (1.0 - a2 * (1.0 / 6.0 - a2 * (1.0 / 120.0 - a2 * (1.0 / 5040.0))));
    (c * ca - s * sa, s * ca + c * sa)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_rotation_matches_sin_cos() {
        for i in -100..=100 {
            let a = i as f32 * 0.0035;
            let (c, s) = rotate_small(1.0, 0.0, a);
            assert!((c - a.cos()).abs() < 2e-7 && (s - a.sin()).abs() < 2e-7, "a = {a}");
        }
    }

    #[test]
    fn limit_command_respects_box_and_step() {
        let v = VelocityLimits::default();
        let a = AccelLimits::default();
        let prev = Command { v: 0.5, vy: 0.0, w: -1.9 };
        let out = limit_command(
            Command { v: -5.0, vy: 3.0, w: 9.0 },
            prev,
            MotionModel::Unicycle,
            &v,
            &a,
            0.05,
        );
        assert!((out.v - (0.5 - 0.15)).abs() < 1e-12);
        assert_eq!(out.vy, 0.0);
        assert!((out.w - (-1.9 + 0.175)).abs() < 1e-12);
    }
}
