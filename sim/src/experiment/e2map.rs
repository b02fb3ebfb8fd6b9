//! The E2Map-style posterior: a prebuilt occupancy map of the scene as it was before
//! any event, and, after a collision or near miss, Gaussians on the obstacle contour
//! nearest the event, widened by `s = ln(E / tau)` along the event-to-point direction.

use lac_edge::map::{EventGaussian, PriorMap, obstacle};
use serde::{Deserialize, Serialize};

use crate::collision::is_obstacle;
use crate::geom::Vec2;
use crate::world::World;

/// Parameters of the posterior update (E2Map's public code and experiments).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct E2MapConfig {
    /// Base Gaussian of an obstacle cell: sqrt(8) cells at 0.05 m.
    pub base_sigma_m: f64,
    /// Temperature tau of `ln(E / tau)`.
    pub tau: f64,
    /// Emotion E = upset + guilt for a collision and for a near miss (2..6).
    pub collision_emotion: f64,
    pub near_miss_emotion: f64,
    /// A near miss: footprint clearance below this (metres).
    pub near_miss_clearance_m: f64,
    /// Contour points updated on each side of the nearest one.
    pub neighbours: usize,
    /// Spacing of contour samples (metres).
    pub contour_spacing_m: f64,
    /// Height of each event Gaussian (1 = lethal for the planner).
    pub peak: f64,
}

impl Default for E2MapConfig {
    fn default() -> Self {
        Self {
            base_sigma_m: 0.05 * 8f64.sqrt(),
            tau: 0.05,
            collision_emotion: 6.0,
            near_miss_emotion: 4.0,
            near_miss_clearance_m: 0.05,
            neighbours: 3,
            contour_spacing_m: 0.05,
            peak: 0.95,
        }
    }
}

/// Rasterises the obstacles of `world` (as they are now) into a prior map.
pub fn prebuilt_map(world: &World, resolution: f64, robot_height: f64) -> PriorMap {
    let (lo, hi) = world.bounds();
    let margin = 1.0;
    let origin = [lo.x - margin, lo.y - margin, 0.0];
    let width = ((hi.x - lo.x + 2.0 * margin) / resolution).ceil() as usize;
    let height = ((hi.y - lo.y + 2.0 * margin) / resolution).ceil() as usize;
    let mut cells = vec![obstacle::PRIOR_FREE; width * height];
    for o in world.objects().iter().filter(|o| is_obstacle(o, robot_height)) {
        let placed = o.placed();
        let (blo, bhi) = placed.bounds();
        let x0 = (((blo.x - origin[0]) / resolution).floor().max(0.0)) as usize;
        let y0 = (((blo.y - origin[1]) / resolution).floor().max(0.0)) as usize;
        let x1 = ((((bhi.x - origin[0]) / resolution).ceil()) as usize).min(width);
        let y1 = ((((bhi.y - origin[1]) / resolution).ceil()) as usize).min(height);
        for y in y0..y1 {
            for x in x0..x1 {
                let c = Vec2::new(
                    origin[0] + (x as f64 + 0.5) * resolution,
                    origin[1] + (y as f64 + 0.5) * resolution,
                );
                if placed.signed_distance(c) <= resolution * 0.5 {
                    cells[y * width + x] = obstacle::PRIOR_OCCUPIED;
                }
            }
        }
    }
    PriorMap { width, height, resolution, origin, cells }
}

/// The experience Gaussians for an event at `robot` against the object with index
/// `object`: on its contour, the nearest sample and `neighbours` on each side.
pub fn event_gaussians(
    world: &World,
    object: usize,
    robot: Vec2,
    emotion: f64,
    config: &E2MapConfig,
) -> Vec<EventGaussian> {
    let Some(o) = world.object(object) else { return Vec::new() };
    let hull = o.placed().hull_points();
    if hull.len() < 2 {
        return Vec::new();
    }
    // Sample the contour evenly.
    let mut samples = Vec::new();
    for i in 0..hull.len() {
        let (a, b) = (hull[i], hull[(i + 1) % hull.len()]);
        let n = ((a.distance(b) / config.contour_spacing_m).ceil() as usize).max(1);
        for k in 0..n {
            samples.push(a + (b - a) * (k as f64 / n as f64));
        }
    }
    let nearest = samples
        .iter()
        .enumerate()
        .min_by(|x, y| x.1.distance(robot).total_cmp(&y.1.distance(robot)))
        .map(|(i, _)| i)
        .unwrap_or(0);
    let s = (emotion / config.tau).ln().max(1.0);
    let n = samples.len() as i64;
    (-(config.neighbours as i64)..=config.neighbours as i64)
        .map(|k| samples[((nearest as i64 + k).rem_euclid(n)) as usize])
        .map(|p| {
            let dir = p - robot;
            let heading = dir.y.atan2(dir.x);
            EventGaussian::oriented(
                p.x,
                p.y,
                heading,
                config.base_sigma_m * s,
                config.base_sigma_m,
                config.peak,
            )
        })
        .collect()
}
