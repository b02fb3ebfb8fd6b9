//! Small geometry kit for the simulator: 2-D vectors on the floor plane, 3-D vectors,
//! rotation matrices, unit quaternions (w, x, y, z), and the vector geometry of
//! `lac_shared`'s `Pose2` and `Pose3` (the poses the simulator uses).

pub use lac_shared::{Pose2, Pose3};
use serde::{Deserialize, Serialize};
use std::ops::{Add, Mul, Neg, Sub};

/// A point or direction on the floor plane (metres, world x east / y north).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Vec2 {
    pub x: f64,
    pub y: f64,
}

impl Vec2 {
    pub const ZERO: Vec2 = Vec2 { x: 0.0, y: 0.0 };

    pub const fn new(x: f64, y: f64) -> Self {
        Self { x, y }
    }

    /// Unit vector at `angle` radians from the x axis.
    pub fn from_angle(angle: f64) -> Self {
        Self { x: angle.cos(), y: angle.sin() }
    }

    pub fn dot(self, o: Vec2) -> f64 {
        self.x * o.x + self.y * o.y
    }

    /// z component of the 3-D cross product.
    pub fn cross(self, o: Vec2) -> f64 {
        self.x * o.y - self.y * o.x
    }

    pub fn norm(self) -> f64 {
        self.x.hypot(self.y)
    }

    pub fn norm_squared(self) -> f64 {
        self.dot(self)
    }

    /// The vector scaled to unit length, or zero when it has no length.
    pub fn normalized(self) -> Vec2 {
        let n = self.norm();
        if n > 0.0 { self * (1.0 / n) } else { Vec2::ZERO }
    }

    /// The vector rotated by `angle` radians counter-clockwise.
    pub fn rotated(self, angle: f64) -> Vec2 {
        let (s, c) = angle.sin_cos();
        Vec2 { x: c * self.x - s * self.y, y: s * self.x + c * self.y }
    }

    /// The vector rotated by +90 degrees.
    pub fn perp(self) -> Vec2 {
        Vec2 { x: -self.y, y: self.x }
    }

    pub fn distance(self, o: Vec2) -> f64 {
        (self - o).norm()
    }
}

impl Add for Vec2 {
    type Output = Vec2;
    fn add(self, o: Vec2) -> Vec2 {
        Vec2 { x: self.x + o.x, y: self.y + o.y }
    }
}

impl Sub for Vec2 {
    type Output = Vec2;
    fn sub(self, o: Vec2) -> Vec2 {
        Vec2 { x: self.x - o.x, y: self.y - o.y }
    }
}

impl Mul<f64> for Vec2 {
    type Output = Vec2;
    fn mul(self, k: f64) -> Vec2 {
        Vec2 { x: self.x * k, y: self.y * k }
    }
}

impl Neg for Vec2 {
    type Output = Vec2;
    fn neg(self) -> Vec2 {
        Vec2 { x: -self.x, y: -self.y }
    }
}

/// The simulator's vector geometry of `lac_shared`'s planar pose (position and heading,
/// radians counter-clockwise from +x).
pub trait PlanarPose {
    fn position(&self) -> Vec2;
    /// Maps a point from this pose's frame into the parent frame.
    fn transform_point(&self, local: Vec2) -> Vec2;
    /// Maps a point from the parent frame into this pose's frame.
    fn inverse_transform_point(&self, world: Vec2) -> Vec2;
    /// The full 3-D pose of this planar pose (on the floor, z = 0).
    fn to_pose3(&self) -> Pose3;
}

impl PlanarPose for Pose2 {
    fn position(&self) -> Vec2 {
        Vec2::new(self.x, self.y)
    }

    fn transform_point(&self, local: Vec2) -> Vec2 {
        local.rotated(self.yaw) + self.position()
    }

    fn inverse_transform_point(&self, world: Vec2) -> Vec2 {
        (world - self.position()).rotated(-self.yaw)
    }

    fn to_pose3(&self) -> Pose3 {
        Pose3::from_xyz_yaw(self.x, self.y, 0.0, self.yaw)
    }
}

/// The simulator's vector geometry of `lac_shared`'s rigid pose.
pub trait RigidPose {
    /// The pose of `translation` and `rotation`.
    fn from_parts(translation: Vec3, rotation: Quat) -> Pose3;
    fn translation_vec(&self) -> Vec3;
    fn rotation_quat(&self) -> Quat;
    /// Maps a point from the child frame into the parent frame.
    fn apply(&self, p: Vec3) -> Vec3;
    /// `self * child` through rotation matrices (the rotation re-derived with Shepperd's
    /// method, w >= 0): the composition the renderer's camera pose has always used.
    fn compose_rigid(&self, child: &Pose3) -> Pose3;
}

impl RigidPose for Pose3 {
    fn from_parts(translation: Vec3, rotation: Quat) -> Pose3 {
        Pose3 { translation: translation.to_array(), rotation: rotation.to_array() }
    }

    fn translation_vec(&self) -> Vec3 {
        let [x, y, z] = self.translation;
        Vec3::new(x, y, z)
    }

    fn rotation_quat(&self) -> Quat {
        let [w, x, y, z] = self.rotation;
        Quat { w, x, y, z }
    }

    fn apply(&self, p: Vec3) -> Vec3 {
        self.rotation_quat().to_mat3().mul_vec(p) + self.translation_vec()
    }

    fn compose_rigid(&self, child: &Pose3) -> Pose3 {
        let r = self.rotation_quat().to_mat3();
        Pose3::from_parts(
            r.mul_vec(child.translation_vec()) + self.translation_vec(),
            Quat::from_mat3(&r.mul_mat(&child.rotation_quat().to_mat3())),
        )
    }
}

/// A 3-D vector (metres).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Vec3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl Vec3 {
    pub const fn new(x: f64, y: f64, z: f64) -> Self {
        Self { x, y, z }
    }

    pub fn dot(self, o: Vec3) -> f64 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    pub fn cross(self, o: Vec3) -> Vec3 {
        Vec3 {
            x: self.y * o.z - self.z * o.y,
            y: self.z * o.x - self.x * o.z,
            z: self.x * o.y - self.y * o.x,
        }
    }

    pub fn norm(self) -> f64 {
        self.dot(self).sqrt()
    }

    pub fn normalized(self) -> Vec3 {
        let n = self.norm();
        if n > 0.0 { self * (1.0 / n) } else { Vec3::default() }
    }

    pub fn xy(self) -> Vec2 {
        Vec2::new(self.x, self.y)
    }

    pub fn to_array(self) -> [f64; 3] {
        [self.x, self.y, self.z]
    }
}

impl Add for Vec3 {
    type Output = Vec3;
    fn add(self, o: Vec3) -> Vec3 {
        Vec3 { x: self.x + o.x, y: self.y + o.y, z: self.z + o.z }
    }
}

impl Sub for Vec3 {
    type Output = Vec3;
    fn sub(self, o: Vec3) -> Vec3 {
        Vec3 { x: self.x - o.x, y: self.y - o.y, z: self.z - o.z }
    }
}

impl Mul<f64> for Vec3 {
    type Output = Vec3;
    fn mul(self, k: f64) -> Vec3 {
        Vec3 { x: self.x * k, y: self.y * k, z: self.z * k }
    }
}

impl Neg for Vec3 {
    type Output = Vec3;
    fn neg(self) -> Vec3 {
        Vec3 { x: -self.x, y: -self.y, z: -self.z }
    }
}

/// A 3x3 rotation matrix, row-major: `m[row][col]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mat3 {
    pub m: [[f64; 3]; 3],
}

impl Mat3 {
    pub const IDENTITY: Mat3 = Mat3 { m: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] };

    /// The matrix whose columns are `a`, `b`, `c`.
    pub fn from_columns(a: Vec3, b: Vec3, c: Vec3) -> Mat3 {
        Mat3 { m: [[a.x, b.x, c.x], [a.y, b.y, c.y], [a.z, b.z, c.z]] }
    }

    pub fn rot_z(angle: f64) -> Mat3 {
        let (s, c) = angle.sin_cos();
        Mat3 { m: [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]] }
    }

    pub fn rot_y(angle: f64) -> Mat3 {
        let (s, c) = angle.sin_cos();
        Mat3 { m: [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]] }
    }

    pub fn column(&self, i: usize) -> Vec3 {
        Vec3::new(self.m[0][i], self.m[1][i], self.m[2][i])
    }

    pub fn mul_vec(&self, v: Vec3) -> Vec3 {
        let m = &self.m;
        Vec3 {
            x: m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
            y: m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
            z: m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z,
        }
    }

    pub fn mul_mat(&self, o: &Mat3) -> Mat3 {
        let mut r = [[0.0; 3]; 3];
        for (i, row) in r.iter_mut().enumerate() {
            for (j, cell) in row.iter_mut().enumerate() {
                *cell = (0..3).map(|k| self.m[i][k] * o.m[k][j]).sum();
            }
        }
        Mat3 { m: r }
    }

    pub fn transpose(&self) -> Mat3 {
        let m = &self.m;
        Mat3 {
            m: [
                [m[0][0], m[1][0], m[2][0]],
                [m[0][1], m[1][1], m[2][1]],
                [m[0][2], m[1][2], m[2][2]],
            ],
        }
    }
}

/// A unit quaternion (w, x, y, z), Hamilton convention, rotating child-frame vectors into
/// the parent frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quat {
    pub w: f64,
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl Default for Quat {
    fn default() -> Self {
        Quat::IDENTITY
    }
}

impl Quat {
    pub const IDENTITY: Quat = Quat { w: 1.0, x: 0.0, y: 0.0, z: 0.0 };

    pub fn from_yaw(yaw: f64) -> Quat {
        let (s, c) = (0.5 * yaw).sin_cos();
        Quat { w: c, x: 0.0, y: 0.0, z: s }
    }

    /// The quaternion of a rotation matrix (Shepperd's method), with w >= 0.
    pub fn from_mat3(r: &Mat3) -> Quat {
        let m = &r.m;
        let trace = m[0][0] + m[1][1] + m[2][2];
        let q = if trace > 0.0 {
            let s = (trace + 1.0).sqrt() * 2.0;
            Quat {
                w: 0.25 * s,
                x: (m[2][1] - m[1][2]) / s,
                y: (m[0][2] - m[2][0]) / s,
                z: (m[1][0] - m[0][1]) / s,
            }
        } else if m[0][0] > m[1][1] && m[0][0] > m[2][2] {
            let s = (1.0 + m[0][0] - m[1][1] - m[2][2]).sqrt() * 2.0;
            Quat {
                w: (m[2][1] - m[1][2]) / s,
                x: 0.25 * s,
                y: (m[0][1] + m[1][0]) / s,
                z: (m[0][2] + m[2][0]) / s,
            }
        } else if m[1][1] > m[2][2] {
            let s = (1.0 + m[1][1] - m[0][0] - m[2][2]).sqrt() * 2.0;
            Quat {
                w: (m[0][2] - m[2][0]) / s,
                x: (m[0][1] + m[1][0]) / s,
                y: 0.25 * s,
                z: (m[1][2] + m[2][1]) / s,
            }
        } else {
            let s = (1.0 + m[2][2] - m[0][0] - m[1][1]).sqrt() * 2.0;
            Quat {
                w: (m[1][0] - m[0][1]) / s,
                x: (m[0][2] + m[2][0]) / s,
                y: (m[1][2] + m[2][1]) / s,
                z: 0.25 * s,
            }
        };
        let q = q.normalized();
        if q.w < 0.0 { Quat { w: -q.w, x: -q.x, y: -q.y, z: -q.z } } else { q }
    }

    pub fn normalized(self) -> Quat {
        let n = (self.w * self.w + self.x * self.x + self.y * self.y + self.z * self.z).sqrt();
        Quat { w: self.w / n, x: self.x / n, y: self.y / n, z: self.z / n }
    }

    pub fn to_mat3(&self) -> Mat3 {
        let Quat { w, x, y, z } = *self;
        Mat3 {
            m: [
                [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
                [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
                [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
            ],
        }
    }

    pub fn to_array(self) -> [f64; 4] {
        [self.w, self.x, self.y, self.z]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &Mat3, b: &Mat3) -> bool {
        (0..3).all(|i| (0..3).all(|j| (a.m[i][j] - b.m[i][j]).abs() < 1e-12))
    }

    #[test]
    fn quaternion_and_matrix_round_trip() {
        for (yaw, pitch) in [(0.0, 0.0), (1.0, 0.3), (-2.9, -1.2), (3.1, 1.5), (0.5, 3.0)] {
            let r = Mat3::rot_z(yaw).mul_mat(&Mat3::rot_y(pitch));
            let q = Quat::from_mat3(&r);
            assert!(q.w >= 0.0);
            assert!(close(&q.to_mat3(), &r), "yaw {yaw} pitch {pitch}");
        }
        let q = Quat::from_yaw(0.7);
        assert!(close(&q.to_mat3(), &Mat3::rot_z(0.7)));
    }

    #[test]
    fn pose_composition_applies_child_then_parent() {
        let parent = Pose2::new(1.0, 2.0, std::f64::consts::FRAC_PI_2).to_pose3();
        let child = Pose3::from_parts(Vec3::new(0.5, 0.0, 0.3), Quat::IDENTITY);
        let p = parent.compose_rigid(&child).apply(Vec3::new(1.0, 0.0, 0.0));
        let q = parent.apply(child.apply(Vec3::new(1.0, 0.0, 0.0)));
        assert!((p - q).norm() < 1e-12);
        assert!((p - Vec3::new(1.0, 3.5, 0.3)).norm() < 1e-12);
    }

    #[test]
    fn rigid_composition_agrees_with_the_wire_composition() {
        let parent = Pose2::new(-1.0, 0.5, 2.5).to_pose3();
        let child = Pose3::from_parts(
            Vec3::new(0.3, -0.1, 0.6),
            Quat::from_mat3(&Mat3::rot_z(0.4).mul_mat(&Mat3::rot_y(0.2))),
        );
        let p = Vec3::new(0.7, -0.2, 1.1);
        let ours = parent.compose_rigid(&child).apply(p);
        let [x, y, z] = parent.compose(&child).transform_point(p.to_array());
        let wire = Vec3::new(x, y, z);
        assert!((ours - wire).norm() < 1e-12);
    }
}
