//! Test support for the controller: a small cost-grid world, an independent brute-force
//! footprint check, a reference planner (Dijkstra on the footprint-inflated grid) and a
//! closed-loop simulation that integrates the commands with the exact unicycle arc.

#![allow(dead_code)]

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use lac_edge::control::{Command, CostGridRef, Mppi, MppiConfig, RobotState};
use lac_edge::map::GridGeometry;

pub struct World {
    pub geometry: GridGeometry,
    pub cells: Vec<f32>,
}

impl World {
    pub fn open(width_m: f64, height_m: f64, resolution: f64) -> Self {
        let w = (width_m / resolution).round() as usize;
        let h = (height_m / resolution).round() as usize;
        Self { geometry: GridGeometry::new(w, h, resolution, 0.0, 0.0), cells: vec![0.0; w * h] }
    }

    /// Marks as obstacles (cost 1) the cells whose centre lies in the rectangle.
    pub fn wall(&mut self, x0: f64, y0: f64, x1: f64, y1: f64) {
        for y in 0..self.geometry.height {
            for x in 0..self.geometry.width {
                let (cx, cy) = self.geometry.cell_center(x, y);
                if cx >= x0 && cx <= x1 && cy >= y0 && cy <= y1 {
                    self.cells[self.geometry.index(x, y)] = 1.0;
                }
            }
        }
    }

    /// Adds a Gaussian hazard `peak * exp(-d^2 / 2 sigma^2)` (max with what is there).
    pub fn blob(&mut self, bx: f64, by: f64, sigma: f64, peak: f64) {
        for y in 0..self.geometry.height {
            for x in 0..self.geometry.width {
                let (cx, cy) = self.geometry.cell_center(x, y);
                let d2 = (cx - bx).powi(2) + (cy - by).powi(2);
                let c = (peak * (-d2 / (2.0 * sigma * sigma)).exp()) as f32;
                let i = self.geometry.index(x, y);
                self.cells[i] = self.cells[i].max(c);
            }
        }
    }

    pub fn grid(&self) -> CostGridRef<'_> {
        CostGridRef::new(self.geometry, &self.cells).expect("test grid is consistent")
    }

    fn lethal_cells(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        let g = self.geometry;
        (0..g.height)
            .flat_map(move |y| (0..g.width).map(move |x| (x, y)))
            .filter(move |&(x, y)| self.cells[g.index(x, y)] >= 1.0)
    }

    /// Smallest distance from `(px, py)` to any lethal cell's square (or to the outside of
    /// the grid, which the controller treats as lethal), by brute force.
    pub fn clearance(&self, px: f64, py: f64) -> f64 {
        let g = self.geometry;
        let s = g.resolution;
        let mut best = f64::INFINITY;
        for (x, y) in self.lethal_cells() {
            let (x0, y0) = (g.origin_x + x as f64 * s, g.origin_y + y as f64 * s);
            let dx = (x0 - px).max(0.0).max(px - (x0 + s));
            let dy = (y0 - py).max(0.0).max(py - (y0 + s));
            best = best.min(dx.hypot(dy));
        }
        let (w, h) = (g.width as f64 * s, g.height as f64 * s);
        best.min(px - g.origin_x)
            .min(py - g.origin_y)
            .min(g.origin_x + w - px)
            .min(g.origin_y + h - py)
    }

    /// Bilinear interpolation of the cost between cell centres (clamped at the border).
    pub fn cost_at(&self, px: f64, py: f64) -> f64 {
        let g = self.geometry;
        let (fx, fy) = g.world_to_cell_f(px, py);
        let (u, v) = (fx - 0.5, fy - 0.5);
        let (x0, y0) = (u.floor(), v.floor());
        let (tx, ty) = (u - x0, v - y0);
        let at = |x: f64, y: f64| {
            let xi = (x.max(0.0) as usize).min(g.width - 1);
            let yi = (y.max(0.0) as usize).min(g.height - 1);
            f64::from(self.cells[g.index(xi, yi)])
        };
        let top = at(x0, y0) * (1.0 - tx) + at(x0 + 1.0, y0) * tx;
        let bottom = at(x0, y0 + 1.0) * (1.0 - tx) + at(x0 + 1.0, y0 + 1.0) * tx;
        top * (1.0 - ty) + bottom * ty
    }

    /// Shortest 8-connected path over cells whose centre is at least `clearance` from every
    /// lethal cell centre, from the cell of `start` to the cell of `goal` (cell centres,
    /// ending at `goal` itself). Edge cost is length x (1 + hazard_weight x cost).
    pub fn plan(
        &self,
        start: (f64, f64),
        goal: (f64, f64),
        clearance: f64,
        hazard_weight: f64,
    ) -> Vec<(f64, f64)> {
        let g = self.geometry;
        let n = g.len();
        let lethal: Vec<(f64, f64)> =
            self.lethal_cells().map(|(x, y)| g.cell_center(x, y)).collect();
        let free: Vec<bool> = (0..n)
            .map(|i| {
                let (cx, cy) = g.cell_center(i % g.width, i / g.width);
                lethal.iter().all(|&(lx, ly)| (lx - cx).hypot(ly - cy) >= clearance)
            })
            .collect();
        let s = g.world_to_cell(start.0, start.1).expect("start in grid");
        let t = g.world_to_cell(goal.0, goal.1).expect("goal in grid");
        let (si, ti) = (g.index(s.0, s.1), g.index(t.0, t.1));
        let mut dist = vec![f64::INFINITY; n];
        let mut parent = vec![usize::MAX; n];
        let mut heap = BinaryHeap::new();
        dist[si] = 0.0;
        heap.push(Reverse((0u64, si)));
        while let Some(Reverse((_, i))) = heap.pop() {
            if i == ti {
                break;
            }
            let (x, y) = ((i % g.width) as i64, (i / g.width) as i64);
            for (dx, dy) in [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)] {
                let (nx, ny) = (x + dx, y + dy);
                if nx < 0 || ny < 0 || nx >= g.width as i64 || ny >= g.height as i64 {
                    continue;
                }
                let j = g.index(nx as usize, ny as usize);
                if !free[j] {
                    continue;
                }
                let len = if dx != 0 && dy != 0 { std::f64::consts::SQRT_2 } else { 1.0 };
                let d = dist[i] + len * (1.0 + hazard_weight * f64::from(self.cells[j]));
                if d < dist[j] {
                    dist[j] = d;
                    parent[j] = i;
                    heap.push(Reverse(((d * 1e6) as u64, j)));
                }
            }
        }
        assert!(dist[ti].is_finite(), "reference planner found no path");
        let mut cells = vec![ti];
        while *cells.last().unwrap() != si {
            cells.push(parent[*cells.last().unwrap()]);
        }
        cells.reverse();
        let mut path: Vec<(f64, f64)> =
            cells.iter().map(|&i| g.cell_center(i % g.width, i / g.width)).collect();
        path.push(goal);
        path
    }
}

/// Exact integration of a constant body-frame command over `dt` (arc of a unicycle, with
/// a lateral component rotated along).
pub fn integrate(s: RobotState, c: Command, dt: f64) -> RobotState {
    let yaw1 = s.yaw + c.w * dt;
    let (x, y) = if c.w.abs() < 1e-9 {
        let (sn, cs) = s.yaw.sin_cos();
        (s.x + (c.v * cs - c.vy * sn) * dt, s.y + (c.v * sn + c.vy * cs) * dt)
    } else {
        let (s0, c0) = s.yaw.sin_cos();
        let (s1, c1) = yaw1.sin_cos();
        let fx = (c.v * (s1 - s0) + c.vy * (c1 - c0)) / c.w;
        let fy = (c.v * (c0 - c1) + c.vy * (s1 - s0)) / c.w;
        (s.x + fx, s.y + fy)
    };
    RobotState { x, y, yaw: yaw1, v: c.v, vy: c.vy, w: c.w }
}

/// Whether `cmd` respects the box and lies within one acceleration step of `previous`.
pub fn limit_violation(cfg: &MppiConfig, previous: Command, cmd: Command) -> Option<String> {
    let eps = 1e-9;
    let v = &cfg.velocity;
    let a = &cfg.accel;
    let vy_max = if cfg.model.is_holonomic() { v.vy_max } else { 0.0 };
    let checks = [
        ("v box", cmd.v >= v.vx_min - eps && cmd.v <= v.vx_max + eps),
        ("vy box", cmd.vy.abs() <= vy_max + eps),
        ("w box", cmd.w.abs() <= v.w_max + eps),
        ("v accel", (cmd.v - previous.v).abs() <= a.ax_max * cfg.dt + eps),
        ("vy accel", (cmd.vy - previous.vy).abs() <= a.ay_max * cfg.dt + eps),
        ("w accel", (cmd.w - previous.w).abs() <= a.aw_max * cfg.dt + eps),
    ];
    checks
        .iter()
        .find(|(_, ok)| !ok)
        .map(|(what, _)| format!("{what}: previous {previous:?}, command {cmd:?}"))
}

/// The measured velocity clamped into the box: where the first command's step starts.
pub fn boxed_velocity(cfg: &MppiConfig, s: &RobotState) -> Command {
    let v = &cfg.velocity;
    let vy_max = if cfg.model.is_holonomic() { v.vy_max } else { 0.0 };
    Command {
        v: s.v.clamp(v.vx_min, v.vx_max),
        vy: s.vy.clamp(-vy_max, vy_max),
        w: s.w.clamp(-v.w_max, v.w_max),
    }
}

pub struct Run {
    pub states: Vec<RobotState>,
    pub reached: bool,
    /// Smallest footprint clearance over the run (m, negative = inside a lethal cell).
    pub min_clearance: f64,
    /// Largest bilinear cost under the robot centre over the run.
    pub max_cost: f64,
    pub limit_violations: Vec<String>,
}

/// Drives the robot with the controller until it is within `tolerance` of the goal or
/// `max_steps` control periods pass, checking limits and footprint at 10 sub-steps per period.
pub fn drive(
    mppi: &mut Mppi,
    world: &World,
    start: RobotState,
    path: &[(f64, f64)],
    goal: (f64, f64),
    tolerance: f64,
    max_steps: usize,
) -> Run {
    let cfg = mppi.config().clone();
    let r = cfg.footprint_radius;
    let mut state = start;
    let mut previous = boxed_velocity(&cfg, &start);
    let mut run = Run {
        states: vec![start],
        reached: false,
        min_clearance: world.clearance(start.x, start.y) - r,
        max_cost: world.cost_at(start.x, start.y),
        limit_violations: Vec::new(),
    };
    let grid = world.grid();
    for _ in 0..max_steps {
        if (state.x - goal.0).hypot(state.y - goal.1) < tolerance {
            run.reached = true;
            break;
        }
        let out = mppi.compute(state, &grid, path, (goal.0, goal.1, None)).expect("valid input");
        if let Some(v) = limit_violation(&cfg, previous, out.cmd) {
            run.limit_violations.push(v);
        }
        previous = out.cmd;
        for _ in 0..10 {
            state = integrate(state, out.cmd, cfg.dt / 10.0);
            run.min_clearance = run.min_clearance.min(world.clearance(state.x, state.y) - r);
            run.max_cost = run.max_cost.max(world.cost_at(state.x, state.y));
        }
        run.states.push(state);
    }
    run.reached |= (state.x - goal.0).hypot(state.y - goal.1) < tolerance;
    run
}

/// Default controller settings at a test-friendly sample count.
pub fn test_config(samples: usize) -> MppiConfig {
    MppiConfig { samples, threads: 0, ..MppiConfig::default() }
}
