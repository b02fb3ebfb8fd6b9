//! The prior map as the coarse grid's starting knowledge: its obstacles resampled onto a
//! world-aligned grid over the coarse square and inflated as the window inflates them, so
//! a building's walls are in the route before the window has seen them.

use crate::map::inflation::Inflation;
use crate::map::obstacle::{PRIOR_OCCUPIED, PRIOR_UNKNOWN};
use crate::map::{GridGeometry, InflationConfig, PriorMap};

/// Most cells the resampled prior may hold; a finer prior is sampled more coarsely.
const MAX_SEED_CELLS: usize = 16_000_000;

/// The prior's planning cost on a world-aligned grid covering its part of an area
/// (obstacles 1, inflated as the window inflates them), with whether each cell is known.
pub struct PriorCost {
    pub geometry: GridGeometry,
    pub cost: Vec<f32>,
    pub known: Vec<bool>,
}

impl PriorCost {
    /// Resamples `prior` (nearest cell, any yaw) at its own resolution (coarser if the
    /// overlap would exceed [`MAX_SEED_CELLS`]) over its overlap with `area`, widened by
    /// the inflation radius so walls just outside still inflate cells inside; `None` when
    /// the prior and `area` do not overlap.
    pub fn of(prior: &PriorMap, area: &GridGeometry, inflation: &InflationConfig) -> Option<Self> {
        let pad = if inflation.enabled {
            inflation.inflation_radius_m.max(inflation.inscribed_radius_m).max(0.0)
        } else {
            0.0
        };
        let (px0, py0, px1, py1) = prior_bounds(prior);
        let ax1 = area.origin_x + area.width as f64 * area.resolution;
        let ay1 = area.origin_y + area.height as f64 * area.resolution;
        let x0 = px0.max(area.origin_x - pad);
        let y0 = py0.max(area.origin_y - pad);
        let x1 = px1.min(ax1 + pad);
        let y1 = py1.min(ay1 + pad);
        if !(x1 > x0 && y1 > y0) {
            return None;
        }
        let mut resolution = prior.resolution;
        let cells = |r: f64| ((x1 - x0) / r).ceil() * ((y1 - y0) / r).ceil();
        while cells(resolution) > MAX_SEED_CELLS as f64 {
            resolution *= 2.0;
        }
        // On the prior's own lattice when it is not rotated, so cells map one to one.
        let snap = |v: f64, o: f64| o + ((v - o) / resolution).floor() * resolution;
        let (ox, oy) = if prior.origin[2] == 0.0 {
            (snap(x0, prior.origin[0]), snap(y0, prior.origin[1]))
        } else {
            (x0, y0)
        };
        // Rounding must not add a cell beyond the prior's edge.
        let cells_to = |to: f64, from: f64| ((to - from) / resolution - 1e-6).ceil().max(1.0);
        let width = cells_to(x1, ox) as usize;
        let height = cells_to(y1, oy) as usize;
        let geometry = GridGeometry::new(width, height, resolution, ox, oy);
        let mut state = Vec::with_capacity(geometry.len());
        for y in 0..height {
            for x in 0..width {
                let (wx, wy) = geometry.cell_center(x, y);
                state.push(prior.sample(wx, wy));
            }
        }
        let mut cost: Vec<f32> =
            state.iter().map(|&s| if s == PRIOR_OCCUPIED { 1.0 } else { 0.0 }).collect();
        let mut inflated = vec![0.0f32; geometry.len()];
        Inflation::new(inflation, resolution).update(
            |i| state[i] == PRIOR_OCCUPIED,
            width,
            height,
            geometry.full_rect(),
            &mut inflated,
        );
        for (c, v) in cost.iter_mut().zip(&inflated) {
            *c = c.max(*v);
        }
        // As in the window: a cell the prior leaves unknown is not known for its inflation.
        let known = state.iter().map(|&s| s != PRIOR_UNKNOWN).collect();
        Some(Self { geometry, cost, known })
    }
}

/// World bounding box `(x0, y0, x1, y1)` of the prior's (possibly rotated) rectangle.
fn prior_bounds(prior: &PriorMap) -> (f64, f64, f64, f64) {
    let (s, c) = prior.origin[2].sin_cos();
    let (w, h) = (prior.width as f64 * prior.resolution, prior.height as f64 * prior.resolution);
    let corners = [(0.0, 0.0), (w, 0.0), (0.0, h), (w, h)]
        .map(|(lx, ly)| (prior.origin[0] + c * lx - s * ly, prior.origin[1] + s * lx + c * ly));
    corners.iter().fold(
        (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY),
        |(x0, y0, x1, y1), &(x, y)| (x0.min(x), y0.min(y), x1.max(x), y1.max(y)),
    )
}
