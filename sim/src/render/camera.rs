//! The pinhole RGB-D camera's configuration and intrinsics. Pixel (u, v) looks along
//! ((u - cx) / fx, (v - cy) / fy, 1) in the optical frame (z forward, x right, y down);
//! depth is the z coordinate of the hit point (distance along the optical axis).

use serde::{Deserialize, Serialize};

/// Largest image side accepted.
pub const MAX_SIDE: u32 = 4096;

/// Camera frame rate of the simulator's drivers (experiment and serve), Hz.
pub const DEFAULT_CAMERA_RATE_HZ: f64 = 10.0;

/// Camera settings; the frame rate is the caller's business.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CameraConfig {
    pub width: u32,
    pub height: u32,
    /// Horizontal field of view, degrees.
    pub hfov_deg: f64,
    /// Depth below this reads 0 (no return), metres.
    pub min_range_m: f64,
    /// Depth beyond this reads 0 (no return), metres.
    pub max_range_m: f64,
    /// Depth noise standard deviation: `noise_std_m + noise_quadratic * z^2` (metres).
    pub noise_std_m: f64,
    pub noise_quadratic: f64,
    /// Seed of the depth noise; frames are reproducible from (seed, frame sequence number).
    pub seed: u64,
}

impl Default for CameraConfig {
    fn default() -> Self {
        Self {
            width: 320,
            height: 240,
            hfov_deg: 70.0,
            min_range_m: 0.1,
            max_range_m: 10.0,
            noise_std_m: 0.0,
            noise_quadratic: 0.0,
            seed: 0,
        }
    }
}

impl CameraConfig {
    /// The default camera at 640x480.
    pub fn vga() -> Self {
        Self { width: 640, height: 480, ..Self::default() }
    }

    /// Checks the settings, naming the first bad field.
    pub fn validate(&self) -> Result<(), super::RenderError> {
        let bad = |field: &'static str, reason: String| {
            Err(super::RenderError::InvalidConfig { field, reason })
        };
        if self.width == 0 || self.width > MAX_SIDE {
            return bad("width", format!("must be 1..={MAX_SIDE}, got {}", self.width));
        }
        if self.height == 0 || self.height > MAX_SIDE {
            return bad("height", format!("must be 1..={MAX_SIDE}, got {}", self.height));
        }
        if !(self.hfov_deg > 1.0 && self.hfov_deg < 179.0) {
            return bad("hfov_deg", format!("must lie in (1, 179), got {}", self.hfov_deg));
        }
        if !(self.min_range_m.is_finite() && self.min_range_m >= 0.0) {
            return bad("min_range_m", format!("must be >= 0, got {}", self.min_range_m));
        }
        if !(self.max_range_m.is_finite()
            && self.max_range_m > self.min_range_m
            && self.max_range_m <= 65.535)
        {
            return bad(
                "max_range_m",
                format!("must exceed min_range_m and be at most 65.535, got {}", self.max_range_m),
            );
        }
        if !(self.noise_std_m.is_finite() && self.noise_std_m >= 0.0) {
            return bad("noise_std_m", format!("must be >= 0, got {}", self.noise_std_m));
        }
        if !(self.noise_quadratic.is_finite() && self.noise_quadratic >= 0.0) {
            return bad("noise_quadratic", format!("must be >= 0, got {}", self.noise_quadratic));
        }
        Ok(())
    }

    /// Pinhole intrinsics with square pixels and the principal point at the image centre.
    pub fn intrinsics(&self) -> Intrinsics {
        let fx = 0.5 * self.width as f64 / (0.5 * self.hfov_deg.to_radians()).tan();
        Intrinsics {
            width: self.width,
            height: self.height,
            fx,
            fy: fx,
            cx: 0.5 * (self.width as f64 - 1.0),
            cy: 0.5 * (self.height as f64 - 1.0),
        }
    }
}

/// Pinhole intrinsics in pixels (OpenCV convention: pixel centres at integer coordinates).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Intrinsics {
    pub width: u32,
    pub height: u32,
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
}

impl Intrinsics {
    /// Optical-frame point at depth `z` seen by pixel (u, v).
    pub fn unproject(&self, u: f64, v: f64, z: f64) -> [f64; 3] {
        [(u - self.cx) / self.fx * z, (v - self.cy) / self.fy * z, z]
    }

    /// Pixel coordinates of an optical-frame point in front of the camera.
    pub fn project(&self, p: [f64; 3]) -> Option<(f64, f64)> {
        (p[2] > 0.0).then(|| (self.fx * p[0] / p[2] + self.cx, self.fy * p[1] / p[2] + self.cy))
    }
}
