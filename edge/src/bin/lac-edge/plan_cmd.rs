//! `lac-edge plan`: plans once with D* Lite on a cost grid saved as `.npy` and prints the
//! cost, the path in world coordinates and the number of expanded cells.

use std::io::Read;
use std::path::{Path, PathBuf};

use anyhow::{Context, anyhow, bail};
use clap::Args;
use lac_edge::map::GridGeometry;
use lac_edge::plan::{
    CornerRule, CostGraph, DStarLite, MAX_FILE_CELLS, PlanOutcome, PlannerConfig,
    nearest_free_cell, read_cost_grid,
};

/// Largest `.npy` file read: the largest accepted float64 grid plus room for a header.
const MAX_FILE_BYTES: u64 = MAX_FILE_CELLS as u64 * 8 + 65_536;

#[derive(Debug, Clone, Args)]
pub struct PlanArgs {
    /// Cost grid: 2-D float32 or float64 `.npy`, row index = y, values in [0, 1]
    /// (1 = obstacle, NaN = unknown).
    #[arg(long)]
    pub map: PathBuf,
    /// Metres per cell.
    #[arg(long)]
    pub resolution: f64,
    /// Start in world metres, `X,Y`.
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    pub start: Point,
    /// Goal in world metres, `X,Y`.
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    pub goal: Point,
    /// Cost weight `w` in `length x (1 + w x cost)`.
    #[arg(long, default_value_t = PlannerConfig::default().cost_weight, allow_negative_numbers = true)]
    pub weight: f64,
    /// World position of the outer corner of cell (0, 0), `X,Y`.
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true, default_value = "0,0")]
    pub origin: Point,
    /// Cost of unknown (NaN) cells; without it they are impassable.
    #[arg(long)]
    pub unknown_cost: Option<f32>,
    /// Refuse diagonal steps past any impassable corner (by default only the gap between
    /// two diagonally touching obstacles is refused).
    #[arg(long)]
    pub no_corner_cut: bool,
    /// Move a start or goal lying in an impassable cell to the nearest passable cell within
    /// this many metres; 0 (default) reports an error instead.
    #[arg(long, default_value_t = 0.0)]
    pub snap: f64,
    /// Print one JSON object: `{"cost":..., "path":[[x,y],...], "expanded":...}`.
    #[arg(long)]
    pub json: bool,
}

/// A world point in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    pub x: f64,
    pub y: f64,
}

/// Parses `X,Y` (finite numbers, optional spaces).
pub fn parse_point(text: &str) -> Result<Point, String> {
    let (x, y) = text.split_once(',').ok_or_else(|| format!("expected X,Y, got {text:?}"))?;
    let number = |s: &str| {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("{:?} is not a finite number in {text:?}", s.trim()))
    };
    Ok(Point { x: number(x)?, y: number(y)? })
}

pub fn run(args: PlanArgs) -> anyhow::Result<()> {
    if !(args.resolution.is_finite() && args.resolution > 0.0) {
        bail!("--resolution must be a positive number of metres, got {}", args.resolution);
    }
    if !(args.snap.is_finite() && args.snap >= 0.0) {
        bail!("--snap must be a non-negative number of metres, got {}", args.snap);
    }
    let bytes = read_bounded(&args.map)?;
    let grid = read_cost_grid(&bytes).with_context(|| format!("{}", args.map.display()))?;
    let geometry =
        GridGeometry::new(grid.width, grid.height, args.resolution, args.origin.x, args.origin.y);
    let config = PlannerConfig {
        cost_weight: args.weight,
        unknown_cost: args.unknown_cost,
        corner_rule: if args.no_corner_cut {
            CornerRule::NoCornerCut
        } else {
            CornerRule::NoSqueeze
        },
        ..PlannerConfig::default()
    };
    let graph = CostGraph::new(geometry, &grid.costs, &config)?;
    let snap_cells = (args.snap / args.resolution).floor().min(1e6) as usize;
    let start = endpoint(&graph, "start", args.start, snap_cells)?;
    let goal = endpoint(&graph, "goal", args.goal, snap_cells)?;
    let mut planner = DStarLite::new(geometry, &grid.costs, start, goal, config)?;
    let outcome = planner.compute();
    let path = planner.path_world().unwrap_or_default();
    let (cost, expanded) = match outcome {
        PlanOutcome::Found { cost, expanded } => (Some(cost), expanded),
        PlanOutcome::NoPath { expanded } | PlanOutcome::Incomplete { expanded } => (None, expanded),
    };
    if args.json {
        let points: Vec<[f64; 2]> = path.iter().map(|&(x, y)| [x, y]).collect();
        let out = serde_json::json!({ "cost": cost, "path": points, "expanded": expanded });
        println!("{out}");
    } else {
        match cost {
            Some(c) => println!("cost {c:.4} over {} cells, {expanded} expanded", path.len()),
            None => println!("no path ({expanded} expanded)"),
        }
        for (x, y) in &path {
            println!("{x:.4} {y:.4}");
        }
    }
    Ok(())
}

/// The cell of a world point, moved to the nearest passable cell within `snap_cells` when
/// it is impassable; errors when outside the map or blocked without a free cell near.
fn endpoint(
    graph: &CostGraph,
    what: &str,
    p: Point,
    snap_cells: usize,
) -> anyhow::Result<(usize, usize)> {
    let g = graph.geometry();
    let cell = g.world_to_cell(p.x, p.y).ok_or_else(|| {
        anyhow!(
            "{what} ({}, {}) is outside the map, which spans x [{}, {}) and y [{}, {}) m",
            p.x,
            p.y,
            g.origin_x,
            g.origin_x + g.width as f64 * g.resolution,
            g.origin_y,
            g.origin_y + g.height as f64 * g.resolution
        )
    })?;
    if graph.is_passable(g.index(cell.0, cell.1)) {
        return Ok(cell);
    }
    if snap_cells == 0 {
        bail!(
            "{what} ({}, {}) lies in impassable cell {cell:?}; pass --snap METRES to move it to the \
             nearest passable cell",
            p.x,
            p.y
        );
    }
    nearest_free_cell(graph, cell, snap_cells).with_context(|| format!("{what} cannot be snapped"))
}

/// Reads a whole file, refusing anything larger than the largest accepted grid.
fn read_bounded(path: &Path) -> anyhow::Result<Vec<u8>> {
    let file =
        std::fs::File::open(path).with_context(|| format!("cannot open {}", path.display()))?;
    let mut bytes = Vec::new();
    file.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .with_context(|| format!("cannot read {}", path.display()))?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        bail!("{} is larger than the {MAX_FILE_BYTES}-byte limit", path.display());
    }
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn points_parse_with_signs_and_spaces() {
        assert_eq!(parse_point("-1.5, 2").unwrap(), Point { x: -1.5, y: 2.0 });
        assert_eq!(parse_point("3e-1,4").unwrap(), Point { x: 0.3, y: 4.0 });
        for bad in ["", "1", "1,", ",2", "a,b", "1,2,3", "nan,1", "inf,0"] {
            assert!(parse_point(bad).is_err(), "{bad:?} must be rejected");
        }
    }

    proptest! {
        #[test]
        fn formatted_points_round_trip(x in -1e6f64..1e6, y in -1e6f64..1e6) {
            prop_assert_eq!(parse_point(&format!("{x},{y}")).unwrap(), Point { x, y });
        }

        #[test]
        fn arbitrary_text_never_panics(text in ".{0,40}") {
            let _ = parse_point(&text);
        }
    }
}
