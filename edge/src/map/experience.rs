//! Experience layer: Gaussians added at world points after events (a collision or a
//! near miss), as the E2Map-style posterior baseline does. Events live in world
//! coordinates, so the layer survives recentring; the grid holds their maximum.

use serde::{Deserialize, Serialize};

use super::error::MapError;
use super::grid::{CellRect, GridGeometry, dense};

/// An anisotropic Gaussian in the world frame: `peak * exp(-0.5 d^T C^-1 d)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EventGaussian {
    pub x: f64,
    pub y: f64,
    /// Covariance `[[xx, xy], [xy, yy]]` in m^2 (positive definite).
    pub cov_xx: f64,
    pub cov_xy: f64,
    pub cov_yy: f64,
    /// Height at the centre, in [0, 1].
    pub peak: f64,
}

impl EventGaussian {
    /// Isotropic Gaussian of standard deviation `sigma_m`.
    pub fn isotropic(x: f64, y: f64, sigma_m: f64, peak: f64) -> Self {
        let v = sigma_m * sigma_m;
        Self { x, y, cov_xx: v, cov_xy: 0.0, cov_yy: v, peak }
    }

    /// Gaussian stretched along `heading` (radians): `sigma_along` there, `sigma_across` normal.
    pub fn oriented(
        x: f64,
        y: f64,
        heading: f64,
        sigma_along: f64,
        sigma_across: f64,
        peak: f64,
    ) -> Self {
        let (s, c) = heading.sin_cos();
        let (a, b) = (sigma_along * sigma_along, sigma_across * sigma_across);
        Self {
            x,
            y,
            cov_xx: a * c * c + b * s * s,
            cov_xy: (a - b) * c * s,
            cov_yy: a * s * s + b * c * c,
            peak,
        }
    }

    pub fn validate(&self) -> Result<(), MapError> {
        let fields = [self.x, self.y, self.cov_xx, self.cov_xy, self.cov_yy, self.peak];
        if !fields.iter().all(|v| v.is_finite()) {
            return Err(MapError::input("event", "non-finite value"));
        }
        let det = self.cov_xx * self.cov_yy - self.cov_xy * self.cov_xy;
        if !(self.cov_xx > 0.0 && det > 0.0) {
            return Err(MapError::input("event.covariance", "must be positive definite"));
        }
        if !(0.0..=1.0).contains(&self.peak) {
            return Err(MapError::input("event.peak", format!("{} outside [0, 1]", self.peak)));
        }
        Ok(())
    }

    /// Value at world point `(px, py)` if within `k` Mahalanobis units, else 0.
    pub fn value_at(&self, px: f64, py: f64, k: f64) -> f64 {
        let det = self.cov_xx * self.cov_yy - self.cov_xy * self.cov_xy;
        let (dx, dy) = (px - self.x, py - self.y);
        let m2 =
            (self.cov_yy * dx * dx - 2.0 * self.cov_xy * dx * dy + self.cov_xx * dy * dy) / det;
        if m2 > k * k * (1.0 + 1e-9) { 0.0 } else { self.peak * (-0.5 * m2).exp() }
    }

    /// Cells possibly non-zero under truncation `k`.
    pub fn bounds(&self, grid: &GridGeometry, k: f64) -> CellRect {
        let (hx, hy) = (k * self.cov_xx.sqrt(), k * self.cov_yy.sqrt());
        let (x0, y0) = grid.world_to_cell_f(self.x - hx, self.y - hy);
        let (x1, y1) = grid.world_to_cell_f(self.x + hx, self.y + hy);
        let clip = |v: f64, n: usize| v.clamp(0.0, n as f64) as usize;
        CellRect::new(
            clip(x0.floor(), grid.width),
            clip(y0.floor(), grid.height),
            clip(x1.floor() + 1.0, grid.width),
            clip(y1.floor() + 1.0, grid.height),
        )
    }
}

/// Dense maximum of every event Gaussian over the window.
#[derive(Debug, Clone)]
pub struct ExperienceLayer {
    events: Vec<EventGaussian>,
    pub(crate) value: Vec<f32>,
    truncation: f64,
}

impl ExperienceLayer {
    pub fn new(cells: usize, truncation_sigmas: f64) -> Self {
        Self { events: Vec::new(), value: dense(cells, 0.0), truncation: truncation_sigmas }
    }

    pub fn events(&self) -> &[EventGaussian] {
        &self.events
    }

    pub fn values(&self) -> &[f32] {
        &self.value
    }

    /// Adds an event and returns the cells it may have raised.
    pub fn add(&mut self, grid: &GridGeometry, event: EventGaussian) -> Result<CellRect, MapError> {
        event.validate()?;
        self.events.push(event);
        let rect = event.bounds(grid, self.truncation);
        self.rasterize_one(grid, &event, rect);
        Ok(rect)
    }

    /// Removes all events; returns the rectangle that changed.
    pub fn clear(&mut self, grid: &GridGeometry) -> CellRect {
        self.events.clear();
        self.value.fill(0.0);
        grid.full_rect()
    }

    /// Recomputes `rect` from all events (after the window moved).
    pub fn rasterize(&mut self, grid: &GridGeometry, rect: CellRect) {
        for y in rect.y0..rect.y1 {
            self.value[y * grid.width + rect.x0..y * grid.width + rect.x1].fill(0.0);
        }
        let events = std::mem::take(&mut self.events);
        for e in &events {
            let b = e.bounds(grid, self.truncation);
            let clipped = CellRect::new(
                b.x0.max(rect.x0),
                b.y0.max(rect.y0),
                b.x1.min(rect.x1),
                b.y1.min(rect.y1),
            );
            if !clipped.is_empty() {
                self.rasterize_one(grid, e, clipped);
            }
        }
        self.events = events;
    }

    fn rasterize_one(&mut self, grid: &GridGeometry, e: &EventGaussian, rect: CellRect) {
        for y in rect.y0..rect.y1 {
            for x in rect.x0..rect.x1 {
                let (wx, wy) = grid.cell_center(x, y);
                let v = e.value_at(wx, wy, self.truncation).clamp(0.0, 1.0) as f32;
                let slot = &mut self.value[y * grid.width + x];
                *slot = slot.max(v);
            }
        }
    }
}
