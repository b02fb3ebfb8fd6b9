//! Poses and camera intrinsics carried in wire messages, with their validation.
//! Conventions: right-handed frames, metres and radians; the world and base frames are
//! z-up (x forward for the base); the camera frame is the optical frame (x right, y down,
//! z forward). Quaternions are stored `[w, x, y, z]` and must be unit length.

use crate::error::WireError;
use crate::limits::{Limits, check_finite, check_positive};
use serde::{Deserialize, Serialize};

/// Allowed deviation of a quaternion's norm from 1.
pub const QUATERNION_NORM_TOLERANCE: f64 = 1e-3;

/// A rigid transform: `p_parent = R(rotation) * p_child + translation`.
///
/// `camera_to_base` maps points in the camera optical frame into the base frame;
/// `base_in_world` maps points in the base frame into the world frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose3 {
    /// Translation in metres.
    pub translation: [f64; 3],
    /// Unit quaternion `[w, x, y, z]`.
    pub rotation: [f64; 4],
}

impl Default for Pose3 {
    fn default() -> Self {
        Pose3::IDENTITY
    }
}

impl Pose3 {
    pub const IDENTITY: Pose3 = Pose3 { translation: [0.0; 3], rotation: [1.0, 0.0, 0.0, 0.0] };

    pub fn identity() -> Self {
        Pose3::IDENTITY
    }

    /// A planar pose: translation `(x, y, z)` and a rotation of `yaw` about +z.
    pub fn from_xyz_yaw(x: f64, y: f64, z: f64, yaw: f64) -> Self {
        let half = 0.5 * yaw;
        Pose3 { translation: [x, y, z], rotation: [half.cos(), 0.0, 0.0, half.sin()] }
    }

    /// Checks finiteness of every component and that the quaternion is unit length
    /// within [`QUATERNION_NORM_TOLERANCE`]. `field` is the pose's path, e.g.
    /// `header.base_in_world`.
    pub fn validate(&self, field: &str) -> Result<(), WireError> {
        for (i, v) in self.translation.iter().enumerate() {
            if !v.is_finite() {
                check_finite(&format!("{field}.translation[{i}]"), *v)?;
            }
        }
        for (i, v) in self.rotation.iter().enumerate() {
            if !v.is_finite() {
                check_finite(&format!("{field}.rotation[{i}]"), *v)?;
            }
        }
        let norm = self.rotation.iter().map(|v| v * v).sum::<f64>().sqrt();
        if (norm - 1.0).abs() > QUATERNION_NORM_TOLERANCE {
            return Err(WireError::out_of_range(
                format!("{field}.rotation"),
                format!("{:?} (norm {norm})", self.rotation),
                format!("quaternion norm must be within {QUATERNION_NORM_TOLERANCE} of 1"),
            ));
        }
        Ok(())
    }

    /// The rotation as a row-major 3x3 matrix.
    pub fn rotation_matrix(&self) -> [[f64; 3]; 3] {
        let [w, x, y, z] = self.rotation;
        [
            [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
            [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
            [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
        ]
    }

    /// Rotates a vector (no translation).
    pub fn rotate(&self, v: [f64; 3]) -> [f64; 3] {
        let m = self.rotation_matrix();
        [
            m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
            m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
            m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
        ]
    }

    /// Maps a point from the child frame into the parent frame.
    pub fn transform_point(&self, p: [f64; 3]) -> [f64; 3] {
        let r = self.rotate(p);
        [r[0] + self.translation[0], r[1] + self.translation[1], r[2] + self.translation[2]]
    }

    /// `self * other`: first `other`, then `self` (e.g. `base_in_world.compose(&camera_to_base)`
    /// is the camera's pose in the world).
    pub fn compose(&self, other: &Pose3) -> Pose3 {
        let [aw, ax, ay, az] = self.rotation;
        let [bw, bx, by, bz] = other.rotation;
        let rotation = [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ];
        Pose3 { translation: self.transform_point(other.translation), rotation }
    }

    /// The inverse transform (parent -> child).
    pub fn inverse(&self) -> Pose3 {
        let [w, x, y, z] = self.rotation;
        let conjugate = Pose3 { translation: [0.0; 3], rotation: [w, -x, -y, -z] };
        let t = conjugate.rotate(self.translation);
        Pose3 { translation: [-t[0], -t[1], -t[2]], rotation: conjugate.rotation }
    }

    /// Heading about +z of the rotation (ZYX Euler yaw), in radians.
    pub fn yaw(&self) -> f64 {
        let [w, x, y, z] = self.rotation;
        (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
    }

    /// The planar part: x, y and yaw.
    pub fn to_pose2(&self) -> Pose2 {
        Pose2 { x: self.translation[0], y: self.translation[1], yaw: self.yaw() }
    }
}

/// A planar pose in the world (or map) frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose2 {
    pub x: f64,
    pub y: f64,
    /// Heading about +z, radians.
    pub yaw: f64,
}

impl Pose2 {
    pub const fn new(x: f64, y: f64, yaw: f64) -> Self {
        Pose2 { x, y, yaw }
    }

    /// Checks that all three components are finite.
    pub fn validate(&self, field: &str) -> Result<(), WireError> {
        check_finite(&format!("{field}.x"), self.x)?;
        check_finite(&format!("{field}.y"), self.y)?;
        check_finite(&format!("{field}.yaw"), self.yaw)
    }
}

/// Wraps an angle (radians) into (-pi, pi]: the workspace's one angle range. Headings in
/// poses, yaw errors and the controller's heading costs all use it.
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let r = a.rem_euclid(TAU);
    if r > PI { r - TAU } else { r }
}

/// [`wrap_angle`] in `f32` for the controller: the same range (-pi, pi], computed as
/// `a - 2 pi k` with one rounding call (k the nearest integer to `a / 2 pi`, halves
/// rounded down so that an odd multiple of pi maps to +pi).
#[inline(always)]
pub fn wrap_angle_f32(a: f32) -> f32 {
    use std::f32::consts::TAU;
    let turns = a * (1.0 / TAU);
    let mut k = turns.round();
    if k - turns == 0.5 {
        k -= 1.0;
    }
    a - TAU * k
}

/// `|wrap_angle(a)|` in `f32` without a rounding call, so it vectorises in the
/// controller's sample lanes; valid for |a| < 64 * 2 pi. The magnitude does not depend
/// on which end of the range an odd multiple of pi maps to.
#[inline(always)]
pub fn wrapped_angle_magnitude_f32(a: f32) -> f32 {
    use std::f32::consts::TAU;
    let k = (a * (1.0 / TAU) + 64.5) as i32 - 64;
    (a - TAU * k as f32).abs()
}

/// Pinhole intrinsics of the (depth-aligned) camera image, in pixels.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CameraIntrinsics {
    pub width: u32,
    pub height: u32,
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
}

impl CameraIntrinsics {
    /// Intrinsics for a camera with horizontal field of view `hfov` (radians), square
    /// pixels and the principal point at the image centre.
    pub fn from_hfov(width: u32, height: u32, hfov: f64) -> Self {
        let fx = 0.5 * f64::from(width) / (0.5 * hfov).tan();
        CameraIntrinsics {
            width,
            height,
            fx,
            fy: fx,
            cx: 0.5 * f64::from(width),
            cy: 0.5 * f64::from(height),
        }
    }

    /// Number of pixels, `width * height`.
    pub fn pixels(&self) -> u64 {
        u64::from(self.width) * u64::from(self.height)
    }

    /// Checks the image size against `limits`, positive finite focal lengths and a finite
    /// principal point. `field` is the path, e.g. `header.intrinsics`.
    pub fn validate(&self, field: &str, limits: &Limits) -> Result<(), WireError> {
        limits.check_image(field, self.width, self.height)?;
        check_positive(&format!("{field}.fx"), self.fx)?;
        check_positive(&format!("{field}.fy"), self.fy)?;
        check_finite(&format!("{field}.cx"), self.cx)?;
        check_finite(&format!("{field}.cy"), self.cy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn close(a: [f64; 3], b: [f64; 3]) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12)
    }

    #[test]
    fn yaw_rotation_matches_closed_form() {
        let pose = Pose3::from_xyz_yaw(1.0, 2.0, 0.5, FRAC_PI_2);
        // A quarter turn about z maps +x to +y.
        assert!(close(pose.transform_point([1.0, 0.0, 0.0]), [1.0, 3.0, 0.5]));
        assert!((pose.yaw() - FRAC_PI_2).abs() < 1e-12);
        let p2 = pose.to_pose2();
        assert_eq!((p2.x, p2.y), (1.0, 2.0));
    }

    #[test]
    fn optical_camera_looking_forward() {
        // Camera optical frame (z forward, x right, y down) on a base with x forward, z up:
        // R = [[0,0,1],[-1,0,0],[0,-1,0]], i.e. q = (0.5, -0.5, 0.5, -0.5).
        let cam = Pose3 { translation: [0.2, 0.0, 0.4], rotation: [0.5, -0.5, 0.5, -0.5] };
        assert!(cam.validate("cam").is_ok());
        // A point 2 m in front of the lens, 0.1 m to its right, lands ahead and to the right.
        assert!(close(cam.transform_point([0.1, 0.0, 2.0]), [2.2, -0.1, 0.4]));
    }

    #[test]
    fn compose_and_inverse_agree_with_pointwise_application() {
        let a = Pose3::from_xyz_yaw(1.0, -2.0, 0.3, 0.7);
        let b = Pose3 { translation: [0.2, 0.1, 0.4], rotation: [0.5, -0.5, 0.5, -0.5] };
        let p = [0.3, -0.4, 1.7];
        assert!(close(a.compose(&b).transform_point(p), a.transform_point(b.transform_point(p))));
        assert!(close(a.inverse().transform_point(a.transform_point(p)), p));
        assert!(close(b.compose(&b.inverse()).transform_point(p), p));
    }

    #[test]
    fn pose_validation_names_the_component() {
        let mut pose = Pose3::identity();
        pose.translation[1] = f64::NAN;
        let err = pose.validate("header.base_in_world").unwrap_err();
        assert_eq!(err.field(), Some("header.base_in_world.translation[1]"));
        let mut pose = Pose3::identity();
        pose.rotation[3] = f64::INFINITY;
        assert_eq!(
            pose.validate("p").unwrap_err().field(),
            Some("p.rotation[3]"),
            "non-finite rotation"
        );
        let pose = Pose3 { translation: [0.0; 3], rotation: [1.002, 0.0, 0.0, 0.0] };
        assert_eq!(pose.validate("p").unwrap_err().field(), Some("p.rotation"));
        let pose = Pose3 { translation: [0.0; 3], rotation: [1.0005, 0.0, 0.0, 0.0] };
        assert!(pose.validate("p").is_ok());
        let zero = Pose3 { translation: [0.0; 3], rotation: [0.0; 4] };
        assert!(zero.validate("p").is_err());
    }

    #[test]
    fn intrinsics_validation() {
        let limits = Limits::default();
        let k = CameraIntrinsics::from_hfov(640, 480, FRAC_PI_2);
        assert!((k.fx - 320.0).abs() < 1e-9);
        assert!(k.validate("intrinsics", &limits).is_ok());
        let bad = CameraIntrinsics { fx: 0.0, ..k };
        assert_eq!(bad.validate("intrinsics", &limits).unwrap_err().field(), Some("intrinsics.fx"));
        let bad = CameraIntrinsics { fy: f64::NAN, ..k };
        assert_eq!(bad.validate("intrinsics", &limits).unwrap_err().field(), Some("intrinsics.fy"));
        let bad = CameraIntrinsics { cy: f64::NEG_INFINITY, ..k };
        assert_eq!(bad.validate("intrinsics", &limits).unwrap_err().field(), Some("intrinsics.cy"));
        let bad = CameraIntrinsics { width: 5000, ..k };
        assert_eq!(
            bad.validate("intrinsics", &limits).unwrap_err().field(),
            Some("intrinsics.width")
        );
        let bad = CameraIntrinsics { height: 0, ..k };
        assert_eq!(
            bad.validate("intrinsics", &limits).unwrap_err().field(),
            Some("intrinsics.height")
        );
    }

    #[test]
    fn pose2_validation() {
        assert!(Pose2 { x: 1.0, y: 2.0, yaw: 3.0 }.validate("robot_pose").is_ok());
        let err = Pose2 { x: 1.0, y: f64::NAN, yaw: 0.0 }.validate("robot_pose").unwrap_err();
        assert_eq!(err.field(), Some("robot_pose.y"));
    }

    #[test]
    fn wrap_angle_range_is_minus_pi_exclusive_to_pi_inclusive() {
        use std::f64::consts::{PI, TAU};
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), PI);
        assert_eq!(wrap_angle(0.0), 0.0);
        assert_eq!(wrap_angle(TAU), 0.0);
        for i in -20_000..=20_000 {
            let a = f64::from(i) * 0.003;
            let w = wrap_angle(a);
            assert!(w > -PI && w <= PI, "wrap_angle({a}) = {w}");
            assert!((a.cos() - w.cos()).abs() < 1e-9 && (a.sin() - w.sin()).abs() < 1e-9);
        }
    }

    #[test]
    fn f32_twins_agree_with_wrap_angle() {
        use std::f32::consts::PI;
        assert_eq!(wrap_angle_f32(PI), PI);
        assert_eq!(wrap_angle_f32(-PI), PI);
        assert_eq!(wrap_angle_f32(0.0), 0.0);
        // |a| < 64 * 2 pi, the domain of the lane version.
        for i in -40_000..=40_000 {
            let a = i as f32 * 0.01;
            let reference = wrap_angle(f64::from(a));
            let near_end = (reference.abs() - std::f64::consts::PI).abs() < 1e-4;
            let w = f64::from(wrap_angle_f32(a));
            assert!(w > -f64::from(PI) && w <= f64::from(PI), "wrap_angle_f32({a}) = {w}");
            assert!(near_end || (w - reference).abs() < 2e-4, "{a}: {w} vs {reference}");
            let m = f64::from(wrapped_angle_magnitude_f32(a));
            assert!((m - reference.abs()).abs() < 2e-4, "{a}: |{m}| vs {reference}");
        }
    }
}
