//! Obstacle inflation for planning (as Nav2's inflation layer): cells within the
//! robot's inscribed radius of an obstacle are lethal, and cost decays exponentially
//! out to the inflation radius, so planned paths keep the body clear of walls.

use serde::{Deserialize, Serialize};

use super::edt::{DistanceTransform, FAR};
use super::grid::CellRect;

/// Inflation parameters (Nav2 names).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InflationConfig {
    pub enabled: bool,
    /// Cells closer than this to an obstacle are lethal for the planner (Go1: ~0.3 m).
    pub inscribed_radius_m: f64,
    /// Cost reaches zero beyond this distance.
    pub inflation_radius_m: f64,
    /// Decay rate of `0.99 * exp(-k (d - inscribed))` beyond the inscribed radius.
    pub cost_scaling_factor: f64,
}

impl Default for InflationConfig {
    fn default() -> Self {
        Self {
            enabled: true,
            inscribed_radius_m: 0.3,
            inflation_radius_m: 0.6,
            cost_scaling_factor: 8.0,
        }
    }
}

/// Inflation values by squared distance in cells.
#[derive(Debug)]
pub struct Inflation {
    lut: Vec<f32>,
    max_d2: u64,
    radius: usize,
    edt: DistanceTransform,
    d2: Vec<u32>,
}

impl Inflation {
    pub fn new(config: &InflationConfig, resolution: f64) -> Self {
        if !config.enabled || config.inflation_radius_m <= 0.0 {
            return Self { lut: vec![], max_d2: 0, radius: 0, edt: Default::default(), d2: vec![] };
        }
        let reach = config.inflation_radius_m.max(config.inscribed_radius_m) / resolution;
        let max_d2 = (reach * reach * (1.0 + 1e-9)).floor() as u64;
        let lut = (0..=max_d2)
            .map(|d2| {
                let d = (d2 as f64).sqrt() * resolution;
                if d <= config.inscribed_radius_m * (1.0 + 1e-9) {
                    1.0
                } else {
                    (0.99 * (-config.cost_scaling_factor * (d - config.inscribed_radius_m)).exp())
                        as f32
                }
            })
            .collect();
        Self { lut, max_d2, radius: max_d2.isqrt() as usize, edt: Default::default(), d2: vec![] }
    }

    /// How far (cells) one obstacle cell's inflation reaches.
    pub fn radius(&self) -> usize {
        self.radius
    }

    pub fn enabled(&self) -> bool {
        !self.lut.is_empty()
    }

    /// Recomputes `out` inside `region` from the obstacle mask.
    pub fn update(
        &mut self,
        is_obstacle: impl Fn(usize) -> bool,
        width: usize,
        height: usize,
        region: CellRect,
        out: &mut [f32],
    ) {
        if region.is_empty() || !self.enabled() {
            return;
        }
        let src = region.expand(self.radius, width, height);
        let (dw, dh) = (region.width(), region.height());
        self.d2.clear();
        self.d2.resize(dw * dh, FAR);
        self.edt.compute(
            src.width(),
            src.height(),
            |x, y| is_obstacle((y + src.y0) * width + x + src.x0),
            (region.x0 - src.x0, region.y0 - src.y0),
            dw,
            dh,
            self.max_d2,
            &mut self.d2,
        );
        for (dy, y) in (region.y0..region.y1).enumerate() {
            for (dx, x) in (region.x0..region.x1).enumerate() {
                let d2 = self.d2[dy * dw + dx];
                out[y * width + x] = if d2 == FAR { 0.0 } else { self.lut[d2 as usize] };
            }
        }
    }
}
