//! The floor plan a scenario may give the edge (`[prior_map] walls = true`): its static
//! walls (none an event moves, none above the robot) rasterised into a map_server prior,
//! as a building robot has its building's plan before it drives.

use std::path::{Path, PathBuf};

use lac_edge::map::{MapError, PriorMap, obstacle};

use crate::collision::is_obstacle;
use crate::geom::Vec2;
use crate::world::World;

/// Free space around the world's bounds in the rendered plan (metres).
const MARGIN_M: f64 = 1.0;

/// The walls a scenario's floor plan shows, by object index in its world.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FloorPlan {
    pub walls: Vec<usize>,
}

impl FloorPlan {
    /// The plan at `resolution` m per cell over the world's bounds plus a 1 m margin: the
    /// plan's walls the robot (`robot_height` tall) cannot pass under are occupied (a
    /// cell whose centre lies within half a cell of a wall), every other cell free.
    pub fn render(&self, world: &World, resolution: f64, robot_height: f64) -> PriorMap {
        let (lo, hi) = world.bounds();
        let origin = [lo.x - MARGIN_M, lo.y - MARGIN_M, 0.0];
        let width = ((hi.x - lo.x + 2.0 * MARGIN_M) / resolution).ceil().max(1.0) as usize;
        let height = ((hi.y - lo.y + 2.0 * MARGIN_M) / resolution).ceil().max(1.0) as usize;
        let mut cells = vec![obstacle::PRIOR_FREE; width * height];
        let walls = self.walls.iter().filter_map(|&i| world.object(i));
        for wall in walls.filter(|o| is_obstacle(o, robot_height)) {
            let placed = wall.placed();
            let (blo, bhi) = placed.bounds();
            let cell = |v: f64, o: f64| ((v - o) / resolution).floor().max(0.0) as usize;
            let (x0, y0) = (cell(blo.x, origin[0]), cell(blo.y, origin[1]));
            let x1 = (cell(bhi.x, origin[0]) + 1).min(width);
            let y1 = (cell(bhi.y, origin[1]) + 1).min(height);
            for y in y0..y1 {
                for x in x0..x1 {
                    let centre = Vec2::new(
                        origin[0] + (x as f64 + 0.5) * resolution,
                        origin[1] + (y as f64 + 0.5) * resolution,
                    );
                    if placed.signed_distance(centre) <= resolution * 0.5 {
                        cells[y * width + x] = obstacle::PRIOR_OCCUPIED;
                    }
                }
            }
        }
        PriorMap { width, height, resolution, origin, cells }
    }

    /// Renders the plan and writes it as `{stem}.pgm` + `{stem}.yaml` (map_server, what
    /// `[map.obstacle] prior_map_yaml` loads); returns the YAML's path.
    pub fn write(
        &self,
        world: &World,
        resolution: f64,
        robot_height: f64,
        stem: &Path,
    ) -> Result<PathBuf, MapError> {
        self.render(world, resolution, robot_height).write_map_server(stem)
    }
}
