//! Robot kinematics against closed forms: acceleration ramps to the velocity limit,
//! turning, steady arcs, reverse and lateral limits, holonomic side-steps, and the
//! camera mount's frames.

use lac_sim::{
    CameraMount, DriveModel, PlanarPose, Pose2, RigidPose, Robot, RobotConfig, RobotLimits, Vec3,
    VelocityCommand,
};

fn limits() -> RobotLimits {
    RobotLimits {
        max_forward: 0.8,
        max_backward: 0.3,
        max_lateral: 0.4,
        max_angular: 1.0,
        max_linear_accel: 1.0,
        max_angular_accel: 2.0,
    }
}

fn robot(drive: DriveModel, pose: Pose2) -> Robot {
    Robot::new(RobotConfig { drive, limits: limits(), ..RobotConfig::default() }, pose)
}

fn drive(r: &mut Robot, cmd: VelocityCommand, seconds: f64, dt: f64) {
    let steps = (seconds / dt).round() as usize;
    for _ in 0..steps {
        r.step(cmd, dt);
    }
}

#[test]
fn straight_line_from_rest_ramps_at_the_acceleration_limit_then_cruises() {
    // Command 2 m/s, limit 0.8 m/s reached after 0.8 s at 1 m/s^2:
    // x(T) = 0.5 * 1 * 0.8^2 + 0.8 * (T - 0.8) for T >= 0.8, 0.5 T^2 before.
    for dt in [0.05, 0.013, 0.1, 0.25] {
        let mut r = robot(DriveModel::Unicycle, Pose2::new(1.0, -2.0, 0.0));
        let cmd = VelocityCommand::new(2.0, 0.0, 0.0);
        let mut t = 0.0;
        for _ in 0..(3.0f64 / dt).round() as usize {
            r.step(cmd, dt);
            t += dt;
            let want = if t < 0.8 { 0.5 * t * t } else { 0.32 + 0.8 * (t - 0.8) };
            assert!((r.pose().x - 1.0 - want).abs() < 1e-9, "dt {dt} t {t}: x {}", r.pose().x);
            assert!((r.velocity().linear_x - (t.min(0.8))).abs() < 1e-9);
        }
        assert!((r.pose().y + 2.0).abs() < 1e-12 && r.pose().yaw == 0.0);
        assert!((r.odometer() - (r.pose().x - 1.0)).abs() < 1e-9);
    }
}

#[test]
fn braking_is_limited_too() {
    let mut r = robot(DriveModel::Unicycle, Pose2::default());
    drive(&mut r, VelocityCommand::new(0.8, 0.0, 0.0), 2.0, 0.05);
    let x0 = r.pose().x;
    // From 0.8 m/s to 0 at 1 m/s^2: 0.8 s and 0.32 m.
    drive(&mut r, VelocityCommand::default(), 2.0, 0.05);
    assert!((r.pose().x - x0 - 0.32).abs() < 1e-9);
    assert_eq!(r.velocity().linear_x, 0.0);
}

#[test]
fn turning_ramps_to_the_angular_limit() {
    let mut r = robot(DriveModel::Unicycle, Pose2::default());
    // 1 rad/s reached after 0.5 s at 2 rad/s^2: yaw(T) = 0.25 + (T - 0.5).
    drive(&mut r, VelocityCommand::new(0.0, 0.0, 5.0), 1.5, 0.01);
    assert!((r.pose().yaw - 1.25).abs() < 1e-9, "yaw {}", r.pose().yaw);
    assert_eq!(r.pose().position(), lac_sim::Vec2::ZERO);
    // Negative turn clamps at -1 rad/s.
    drive(&mut r, VelocityCommand::new(0.0, 0.0, -5.0), 2.0, 0.01);
    assert!((r.velocity().angular_z + 1.0).abs() < 1e-12);
}

#[test]
fn steady_velocities_trace_a_circle_of_radius_v_over_omega() {
    let mut r = robot(DriveModel::Unicycle, Pose2::default());
    let cmd = VelocityCommand::new(0.6, 0.0, 0.5);
    drive(&mut r, cmd, 2.0, 0.05); // velocities settled
    let p0 = r.pose();
    let radius = 0.6 / 0.5;
    let centre = lac_sim::Vec2::new(p0.x - radius * p0.yaw.sin(), p0.y + radius * p0.yaw.cos());
    for _ in 0..100 {
        r.step(cmd, 0.07);
        assert!((r.pose().position().distance(centre) - radius).abs() < 1e-9);
    }
    // After 7 s the heading has advanced by 3.5 rad.
    let dyaw = lac_shared::geometry::wrap_angle(r.pose().yaw - p0.yaw - 3.5);
    assert!(dyaw.abs() < 1e-9);
}

#[test]
fn commands_are_clamped_to_the_limits_and_the_drive_model() {
    let r = robot(DriveModel::Unicycle, Pose2::default());
    let c = r.clamp_command(VelocityCommand::new(-5.0, 3.0, 9.0));
    assert_eq!(c, VelocityCommand::new(-0.3, 0.0, 1.0));
    let c = r.clamp_command(VelocityCommand::new(f64::NAN, 0.0, f64::INFINITY));
    assert_eq!(c, VelocityCommand::new(0.0, 0.0, 0.0));
    let h = robot(DriveModel::Holonomic, Pose2::default());
    assert_eq!(h.clamp_command(VelocityCommand::new(0.1, -3.0, 0.0)).linear_y, -0.4);
}

#[test]
fn holonomic_robot_side_steps_in_its_own_frame() {
    // Facing +y, a lateral (left) command moves towards -x.
    let mut r = robot(DriveModel::Holonomic, Pose2::new(0.0, 0.0, std::f64::consts::FRAC_PI_2));
    drive(&mut r, VelocityCommand::new(0.0, 0.4, 0.0), 2.0, 0.05);
    // 0.4 m/s reached after 0.4 s: 0.08 + 0.4 * 1.6 = 0.72 m.
    assert!((r.pose().x + 0.72).abs() < 1e-9, "x {}", r.pose().x);
    assert!(r.pose().y.abs() < 1e-9);
    let mut u = robot(DriveModel::Unicycle, Pose2::default());
    drive(&mut u, VelocityCommand::new(0.0, 0.4, 0.0), 1.0, 0.05);
    assert_eq!(u.pose(), Pose2::default(), "a unicycle cannot side-step");
}

#[test]
fn bad_time_steps_leave_the_robot_alone() {
    let mut r = robot(DriveModel::Unicycle, Pose2::new(1.0, 1.0, 0.0));
    for dt in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        r.step(VelocityCommand::new(1.0, 0.0, 0.0), dt);
    }
    assert_eq!(r.pose(), Pose2::new(1.0, 1.0, 0.0));
}

fn rotate(q: lac_sim::Quat, p: Vec3) -> Vec3 {
    let u = Vec3::new(q.x, q.y, q.z);
    let t = u.cross(p) * 2.0;
    p + t * q.w + u.cross(t)
}

#[test]
fn camera_mount_maps_the_optical_axes_into_the_base_frame() {
    let level = CameraMount { x: 0.3, y: 0.05, z: 0.5, pitch_deg: 0.0, yaw_deg: 0.0 };
    let t = level.camera_to_base();
    assert_eq!(t.translation_vec(), Vec3::new(0.3, 0.05, 0.5));
    let close = |a: Vec3, b: Vec3| (a - b).norm() < 1e-12;
    // Optical z forward = base +x, optical x right = base -y, optical y down = base -z.
    assert!(close(rotate(t.rotation_quat(), Vec3::new(0.0, 0.0, 1.0)), Vec3::new(1.0, 0.0, 0.0)));
    assert!(close(rotate(t.rotation_quat(), Vec3::new(1.0, 0.0, 0.0)), Vec3::new(0.0, -1.0, 0.0)));
    assert!(close(rotate(t.rotation_quat(), Vec3::new(0.0, 1.0, 0.0)), Vec3::new(0.0, 0.0, -1.0)));
    let p = 20f64.to_radians();
    let pitched = CameraMount { pitch_deg: 20.0, ..level }.camera_to_base();
    assert!(close(
        rotate(pitched.rotation_quat(), Vec3::new(0.0, 0.0, 1.0)),
        Vec3::new(p.cos(), 0.0, -p.sin())
    ));
    let y = 30f64.to_radians();
    let turned = CameraMount { yaw_deg: 30.0, ..level }.camera_to_base();
    assert!(close(
        rotate(turned.rotation_quat(), Vec3::new(0.0, 0.0, 1.0)),
        Vec3::new(y.cos(), y.sin(), 0.0)
    ));
    // In the world: base at (2, 3) facing +y puts the camera 0.3 m further along +y.
    let r = Robot::new(
        RobotConfig { camera: level, ..RobotConfig::default() },
        Pose2::new(2.0, 3.0, std::f64::consts::FRAC_PI_2),
    );
    let cam = r.camera_in_world();
    assert!(close(cam.translation_vec(), Vec3::new(2.0 - 0.05, 3.3, 0.5)));
    assert!(close(rotate(cam.rotation_quat(), Vec3::new(0.0, 0.0, 1.0)), Vec3::new(0.0, 1.0, 0.0)));
}
