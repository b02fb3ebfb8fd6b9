//! Helpers shared by the simulator's integration tests: small scenarios written as TOML,
//! and the pinhole camera model re-derived independently of the renderer.
#![allow(dead_code)]

use lac_sim::{CameraConfig, CameraMount, Pose2, Scenario, Vec3};

/// A scenario from TOML object/wall/event tables, with a route and bounds added.
pub fn scenario(body: &str) -> Scenario {
    let text = format!(
        r#"name = "test"
[world]
bounds = {{ min = [-50.0, -50.0], max = [50.0, 50.0] }}
floor_tile_size = 0.0

[[routes]]
name = "forward"
start = {{ position = [-40.0, -40.0], yaw_deg = 0.0 }}
goal = [-39.0, -40.0]
time_limit_s = 10.0

{body}
"#
    );
    Scenario::from_toml(&text, "test").unwrap_or_else(|e| panic!("{e}"))
}

/// A camera mounted at `x` forward and `z` up, pitched down by `pitch_deg`.
pub fn mount(x: f64, z: f64, pitch_deg: f64) -> CameraMount {
    CameraMount { x, y: 0.0, z, pitch_deg, yaw_deg: 0.0 }
}

pub fn camera(width: u32, height: u32, hfov_deg: f64) -> CameraConfig {
    CameraConfig { width, height, hfov_deg, max_range_m: 60.0, ..CameraConfig::default() }
}

/// The pinhole model as documented: fx = fy = (W/2) / tan(hfov/2), cx = (W-1)/2,
/// cy = (H-1)/2; pixel (u, v) looks along ((u-cx)/fx, (v-cy)/fy, 1) in the optical frame.
pub fn normalized(cfg: &CameraConfig, u: u32, v: u32) -> (f64, f64) {
    let f = 0.5 * cfg.width as f64 / (0.5 * cfg.hfov_deg.to_radians()).tan();
    let cx = 0.5 * (cfg.width as f64 - 1.0);
    let cy = 0.5 * (cfg.height as f64 - 1.0);
    ((u as f64 - cx) / f, (v as f64 - cy) / f)
}

/// World ray (not unit: its optical-axis component is 1) of normalised image point
/// (xn, yn) for a camera with heading `yaw` and downward `pitch` (radians).
pub fn ray(yaw: f64, pitch: f64, xn: f64, yn: f64) -> Vec3 {
    let forward = Vec3::new(pitch.cos() * yaw.cos(), pitch.cos() * yaw.sin(), -pitch.sin());
    let right = Vec3::new(yaw.sin(), -yaw.cos(), 0.0);
    let down = Vec3::new(-pitch.sin() * yaw.cos(), -pitch.sin() * yaw.sin(), -pitch.cos());
    forward + right * xn + down * yn
}

/// Optical centre of a camera on base `base` with mount `m` (no lateral offset).
pub fn camera_origin(base: Pose2, m: &CameraMount) -> Vec3 {
    Vec3::new(base.x + m.x * base.yaw.cos(), base.y + m.x * base.yaw.sin(), m.z)
}
