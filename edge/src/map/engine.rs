//! The cost-map engine: owns the window geometry, the three layers, propagation and
//! fusion `M = max(obstacle, hazard cost, experience)`. Each update reports the region
//! it changed and only that region (grown by the kernel reach) is recomputed.

use super::anxiety::Anxiety;
use super::config::{ForgettingPolicy, MapConfig, ReachMode};
use super::depth_frame::DepthFrame;
use super::dirty::DirtyCells;
use super::error::MapError;
use super::experience::{EventGaussian, ExperienceLayer};
use super::grid::{CellRect, GridGeometry, dense, shift_grid};
use super::hazard::{HazardLayer, LabelTable};
use super::hazard_memory::HazardMemory;
use super::inflation::Inflation;
use super::masks::HazardMasks;
use super::obstacle::{ObstacleLayer, walk_ray};
use super::prior::{PriorMap, configured_prior};
use super::projection::{FrameObservation, Projector};
use super::propagate::{PropagationStats, Propagator};
use super::reach::ReachLayer;
use super::snapshot::MapSnapshot;

/// What one update did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct UpdateSummary {
    pub obstacle_changed: CellRect,
    pub hazard_changed: CellRect,
    /// Region whose fused cost was recomputed.
    pub fused_region: CellRect,
    pub propagation: PropagationStats,
    pub valid_pixels: usize,
    pub dropped_edge_pixels: usize,
    pub out_of_grid_points: usize,
    pub hazard_observations: usize,
}

/// The hazard cost map of one robot.
#[derive(Debug)]
pub struct CostMapEngine {
    config: MapConfig,
    geometry: GridGeometry,
    obstacle: ObstacleLayer,
    hazard: HazardLayer,
    /// Accepted hazard cells the window has left, by world cell.
    memory: HazardMemory,
    experience: ExperienceLayer,
    labels: LabelTable,
    propagator: Propagator,
    /// Each hazard cell's reach, with reach on.
    reach: Option<ReachLayer>,
    hazard_cost: Vec<f32>,
    fused: Vec<f32>,
    inflation: Inflation,
    inflated: Vec<f32>,
    /// Hazard cost under the robot's footprint (for the planner).
    footprint_propagator: Propagator,
    footprint_hazard: Vec<f32>,
    planning: Vec<f32>,
    prior: Option<PriorMap>,
    projector: Projector,
    observation: FrameObservation,
    in_view: Vec<u32>,
    view_stamp: Vec<u32>,
    view_frame: u32,
    changed: Vec<u32>,
    change_pending: Vec<bool>,
    recentered: bool,
    /// Window shift in cells since the last `take_changes`, and the one it reported.
    pending_shift: (i64, i64),
    taken_shift: (i64, i64),
    /// The cells whose fused cost, planning cost or known state may have changed since the
    /// last [`take_dirty`](Self::take_dirty), and the window shift in between.
    dirty: DirtyCells,
    /// One row of planning costs, scratch space for `fuse`.
    fuse_row: Vec<f32>,
}

impl CostMapEngine {
    /// A window of `config.width x config.height` cells centred on world `(cx, cy)`.
    pub fn new(config: MapConfig, cx: f64, cy: f64) -> Result<Self, MapError> {
        config.validate()?;
        let geometry =
            GridGeometry::centered(config.width, config.height, config.resolution, cx, cy);
        let prior = configured_prior(&config)?;
        Self::with_geometry(config, geometry, prior)
    }

    /// An engine on an explicit geometry (the window size in `config` is ignored).
    pub fn with_geometry(
        mut config: MapConfig,
        geometry: GridGeometry,
        prior: Option<PriorMap>,
    ) -> Result<Self, MapError> {
        config.width = geometry.width;
        config.height = geometry.height;
        config.resolution = geometry.resolution;
        config.validate()?;
        let n = geometry.len();
        let reach = (config.gaussian.reach == ReachMode::On)
            .then(|| ReachLayer::new(n, geometry.resolution, config.gaussian.max_reach_m));
        let max_reach_cells = reach.as_ref().map_or(0, ReachLayer::max_cells);
        let footprint_m =
            if config.inflation.enabled { config.inflation.inscribed_radius_m } else { 0.0 };
        let mut engine = Self {
            propagator: Propagator::with_reach(
                &config.gaussian,
                geometry.resolution,
                0.0,
                max_reach_cells,
            ),
            reach,
            obstacle: ObstacleLayer::new(n),
            hazard: HazardLayer::new(n),
            memory: HazardMemory::default(),
            experience: ExperienceLayer::new(n, config.experience.truncation_sigmas),
            labels: LabelTable::default(),
            hazard_cost: dense(n, 0.0),
            fused: dense(n, 0.0),
            inflation: Inflation::new(&config.inflation, geometry.resolution),
            inflated: dense(n, 0.0),
            footprint_propagator: Propagator::with_reach(
                &config.gaussian,
                geometry.resolution,
                footprint_m,
                max_reach_cells,
            ),
            footprint_hazard: dense(n, 0.0),
            planning: dense(n, 0.0),
            prior,
            projector: Projector::default(),
            observation: FrameObservation::default(),
            in_view: Vec::new(),
            view_stamp: dense(n, 0),
            view_frame: 0,
            changed: Vec::new(),
            change_pending: dense(n, false),
            recentered: false,
            pending_shift: (0, 0),
            taken_shift: (0, 0),
            dirty: DirtyCells::whole(geometry.width, geometry.height),
            fuse_row: Vec::new(),
            config,
            geometry,
        };
        if engine.prior.is_some() {
            engine.sample_prior(geometry.full_rect());
            engine.refresh(CellRect::default(), geometry.full_rect());
        } else if engine.config.unknown_planning_cost.is_some() {
            engine.fuse(geometry.full_rect());
        }
        Ok(engine)
    }

    pub fn config(&self) -> &MapConfig {
        &self.config
    }

    pub fn geometry(&self) -> &GridGeometry {
        &self.geometry
    }

    pub fn labels(&self) -> &LabelTable {
        &self.labels
    }

    pub fn labels_mut(&mut self) -> &mut LabelTable {
        &mut self.labels
    }

    pub fn obstacle(&self) -> &ObstacleLayer {
        &self.obstacle
    }

    /// Accepted hazard cells the window has left behind.
    pub fn hazard_memory(&self) -> &HazardMemory {
        &self.memory
    }

    pub fn hazard(&self) -> &HazardLayer {
        &self.hazard
    }

    pub fn experience(&self) -> &ExperienceLayer {
        &self.experience
    }

    pub fn propagator(&self) -> &Propagator {
        &self.propagator
    }

    /// Each hazard cell's reach, when the map's Gaussian config has reach on.
    pub fn reach(&self) -> Option<&ReachLayer> {
        self.reach.as_ref()
    }

    /// Propagated hazard cost in [0, 1].
    pub fn hazard_cost(&self) -> &[f32] {
        &self.hazard_cost
    }

    /// The fused navigation cost in [0, 1]; 1 = obstacle.
    pub fn fused(&self) -> &[f32] {
        &self.fused
    }

    /// The planner's grid: the fused cost, obstacles inflated by the robot's size, and
    /// the hazard cost the robot's footprint would touch (each kernel dilated by the
    /// inscribed radius), so planned paths keep the body, not just its centre, clear.
    pub fn planning_cost(&self) -> &[f32] {
        &self.planning
    }

    /// The static prior map the window samples, when it has one.
    pub fn prior(&self) -> Option<&PriorMap> {
        self.prior.as_ref()
    }

    /// Whether a cell's state is known (observed, prior, or carrying cost).
    pub fn known(&self, i: usize) -> bool {
        self.obstacle.known(i) || self.fused[i] > 0.0
    }

    /// Integrates one depth frame and its hazard masks.
    pub fn integrate_frame(
        &mut self,
        frame: &DepthFrame<'_>,
        masks: Option<&HazardMasks>,
    ) -> Result<UpdateSummary, MapError> {
        self.projector.project(
            &self.config.projection,
            &self.geometry,
            frame,
            masks,
            &mut self.observation,
        )?;
        let obstacle_changed = if self.config.obstacle.online {
            self.obstacle.integrate(&self.config.obstacle, &self.geometry, &self.observation)
        } else {
            CellRect::default()
        };
        let forgetting = !matches!(self.config.hazard.forgetting, ForgettingPolicy::Off);
        if forgetting {
            self.collect_in_view();
        }
        let obs = &self.observation;
        let hazard_changed = self.hazard.integrate(
            &self.config.hazard,
            self.geometry.width,
            &obs.hazard_hits,
            if forgetting { &self.in_view } else { &[] },
        );
        let mut summary = UpdateSummary {
            obstacle_changed,
            hazard_changed,
            valid_pixels: obs.valid_pixels,
            dropped_edge_pixels: obs.dropped_edge_pixels,
            out_of_grid_points: obs.out_of_grid_points,
            hazard_observations: obs.hazard_hits.len(),
            ..Default::default()
        };
        let (stats, mut fused) = self.refresh(hazard_changed, obstacle_changed);
        let newly_observed = self.obstacle.take_newly_observed();
        self.dirty.add(newly_observed);
        if self.config.unknown_planning_cost.is_some() && !newly_observed.is_empty() {
            // Seen cells lose the unknown planning cost.
            self.fuse(newly_observed);
            fused = fused.union(&newly_observed);
        }
        summary.propagation = stats;
        summary.fused_region = fused;
        Ok(summary)
    }

    /// Cells in view this frame: ray endpoints and every cell a ray crossed.
    fn collect_in_view(&mut self) {
        self.view_frame = self.view_frame.wrapping_add(1);
        if self.view_frame == 0 {
            self.view_stamp.fill(0);
            self.view_frame = 1;
        }
        let stamp = self.view_frame;
        self.in_view.clear();
        let width = self.geometry.width;
        let from = self.observation.sensor_cell;
        for &end in &self.observation.ray_ends {
            let to = ((end as usize % width) as f64 + 0.5, (end as usize / width) as f64 + 0.5);
            let (view_stamp, in_view) = (&mut self.view_stamp, &mut self.in_view);
            walk_ray(&self.geometry, from, to, |c| {
                if view_stamp[c] != stamp {
                    view_stamp[c] = stamp;
                    in_view.push(c as u32);
                }
            });
        }
    }

    /// Recomputes hazard cost around `hazard_changed` and fuses the affected region.
    fn refresh(
        &mut self,
        hazard_changed: CellRect,
        obstacle_changed: CellRect,
    ) -> (PropagationStats, CellRect) {
        let (w, h) = (self.geometry.width, self.geometry.height);
        let hazard_changed = if hazard_changed.is_empty() {
            hazard_changed
        } else {
            hazard_changed.union(&self.update_reach())
        };
        let cost_region = hazard_changed.expand(self.propagator.max_radius(), w, h);
        let stats = self.propagate_cost(cost_region);
        let footprint_region = hazard_changed.expand(self.footprint_propagator.max_radius(), w, h);
        self.propagate_footprint(footprint_region);
        let inflation_region = obstacle_changed.expand(self.inflation.radius(), w, h);
        let obstacle = &self.obstacle;
        self.inflation.update(
            |i| obstacle.is_occupied(i),
            w,
            h,
            inflation_region,
            &mut self.inflated,
        );
        let fuse_region = footprint_region.union(&inflation_region);
        self.fuse(fuse_region);
        (stats, fuse_region)
    }

    /// Recomputes each cell's reach (reach on); returns the bounds of the cells it changed.
    fn update_reach(&mut self) -> CellRect {
        match &mut self.reach {
            Some(reach) => {
                reach.update(self.hazard.level(), self.hazard.labels(), self.geometry.width)
            }
            None => CellRect::default(),
        }
    }

    /// Recomputes the hazard cost inside `rect`.
    fn propagate_cost(&mut self, rect: CellRect) -> PropagationStats {
        let (w, h) = (self.geometry.width, self.geometry.height);
        let levels = self.hazard.level();
        match &self.reach {
            Some(reach) => self.propagator.update_reaching(
                levels,
                reach.cells(),
                w,
                h,
                rect,
                &mut self.hazard_cost,
            ),
            None => self.propagator.update(levels, w, h, rect, &mut self.hazard_cost),
        }
    }

    /// Recomputes the hazard cost under the robot's footprint inside `rect`.
    fn propagate_footprint(&mut self, rect: CellRect) -> PropagationStats {
        let (w, h) = (self.geometry.width, self.geometry.height);
        let levels = self.hazard.level();
        match &self.reach {
            Some(reach) => self.footprint_propagator.update_reaching(
                levels,
                reach.cells(),
                w,
                h,
                rect,
                &mut self.footprint_hazard,
            ),
            None => {
                self.footprint_propagator.update(levels, w, h, rect, &mut self.footprint_hazard)
            }
        }
    }

    /// Sets how far the hazard `label` reaches, as its report gives it (`None`: the
    /// extent of its footprint). Does nothing with reach off. Returns the cells whose
    /// reach changed.
    pub fn set_label_reach(&mut self, label: &str, reach_m: Option<f64>) -> CellRect {
        if self.reach.is_none() {
            return CellRect::default();
        }
        let id = self.labels.intern(label);
        let changed = match &mut self.reach {
            Some(reach) => {
                if reach.set_reported(id, reach_m) {
                    reach.update(self.hazard.level(), self.hazard.labels(), self.geometry.width)
                } else {
                    CellRect::default()
                }
            }
            None => CellRect::default(),
        };
        self.refresh(changed, CellRect::default());
        changed
    }

    /// Recomputes fused and planning cost inside `rect`, recording planning changes.
    fn fuse(&mut self, rect: CellRect) {
        use super::obstacle::{is_known, obstacle_cost};
        let w = self.geometry.width;
        self.dirty.add(rect);
        // Below every cost, so `max` with it changes nothing when unknown cells are not
        // priced.
        let unknown = self.config.unknown_planning_cost.unwrap_or(f32::NEG_INFINITY);
        let mut planning_row = std::mem::take(&mut self.fuse_row);
        for y in rect.y0..rect.y1 {
            let cells = y * w + rect.x0..y * w + rect.x1;
            let n = cells.len();
            // Each row in two passes: the costs, without branches over equal-length slices
            // (so they vectorise), then the planning cost's changes.
            let o = &self.obstacle;
            let occupied = &o.occupied[cells.clone()][..n];
            let prior = &o.prior[cells.clone()][..n];
            let observed = &o.observed[cells.clone()][..n];
            let hazard = &self.hazard_cost[cells.clone()][..n];
            let experience = &self.experience.value[cells.clone()][..n];
            let inflated = &self.inflated[cells.clone()][..n];
            let footprint = &self.footprint_hazard[cells.clone()][..n];
            let fused = &mut self.fused[cells.clone()][..n];
            planning_row.resize(n, 0.0);
            let planning_row = &mut planning_row[..n];
            for k in 0..n {
                let known = is_known(observed[k], prior[k]);
                let obstacle = obstacle_cost(occupied[k], prior[k]);
                let v = obstacle.max(hazard[k]).max(experience[k]).min(1.0);
                fused[k] = v;
                let p = v.max(inflated[k]).max(footprint[k]);
                planning_row[k] = if known { p } else { p.max(unknown) };
            }
            for (&p, i) in planning_row.iter().zip(cells) {
                if p != self.planning[i] {
                    self.planning[i] = p;
                    if !self.change_pending[i] {
                        self.change_pending[i] = true;
                        self.changed.push(i as u32);
                    }
                }
            }
        }
        self.fuse_row = planning_row;
    }

    /// Cells whose planning cost changed since the last call (for incremental planning),
    /// and whether the window moved in between (then every cell index changed meaning).
    pub fn take_changes(&mut self) -> (Vec<u32>, bool) {
        for &c in &self.changed {
            self.change_pending[c as usize] = false;
        }
        let recentered = std::mem::replace(&mut self.recentered, false);
        self.taken_shift = std::mem::take(&mut self.pending_shift);
        (std::mem::take(&mut self.changed), recentered)
    }

    /// The cells whose fused cost, planning cost or known state may have changed since the
    /// last call (the whole window at first), and the window shift in between, for
    /// consumers that keep a copy of the map (the published cost map, the coarse route
    /// grid) and refresh only what changed.
    pub fn take_dirty(&mut self) -> DirtyCells {
        std::mem::take(&mut self.dirty)
    }

    /// Total window shift `(dx, dy)` in cells (see [`shift`](Self::shift)) between the last
    /// two `take_changes` calls, so a planner can translate its state instead of restarting.
    pub fn last_shift(&self) -> (i64, i64) {
        self.taken_shift
    }

    /// Sets the anxiety of every cell of `label` (a new score from the cloud).
    pub fn rescore_label(&mut self, label: &str, anxiety: Anxiety) -> CellRect {
        let Some(id) = self.labels.get(label) else { return CellRect::default() };
        let changed = self.hazard.rescore_label(self.geometry.width, id, anxiety);
        self.memory.rescore_label(id, anxiety);
        self.refresh(changed, CellRect::default());
        changed
    }

    /// Adds an event Gaussian to the experience layer.
    pub fn add_event(&mut self, event: EventGaussian) -> Result<CellRect, MapError> {
        let rect = self.experience.add(&self.geometry, event)?;
        self.fuse(rect);
        Ok(rect)
    }

    /// Sets hazard cells directly: `(cell index, level, label id)`; level 0 with
    /// `NO_LABEL` removes a cell. Used to restore snapshots, by tests and benchmarks.
    pub fn set_hazard_cells(
        &mut self,
        cells: &[(usize, u8, u16)],
    ) -> Result<UpdateSummary, MapError> {
        let n = self.geometry.len();
        let mut changed = CellRect::default();
        let w = self.geometry.width;
        for &(c, level, label) in cells {
            if c >= n {
                return Err(MapError::input("cell", format!("index {c} outside {n} cells")));
            }
            if level > 3 {
                return Err(MapError::input("level", format!("{level} is outside 0..3")));
            }
            self.hazard.set_cell(c, level, label);
            changed.include(c % w, c / w);
        }
        let (propagation, fused_region) = self.refresh(changed, CellRect::default());
        Ok(UpdateSummary {
            hazard_changed: changed,
            fused_region,
            propagation,
            ..Default::default()
        })
    }

    /// Recomputes the whole map from the layers (what the reference does every frame).
    pub fn rebuild(&mut self) -> PropagationStats {
        let full = self.geometry.full_rect();
        self.update_reach();
        let stats = self.propagate_cost(full);
        let obstacle = &self.obstacle;
        let (w, h) = (self.geometry.width, self.geometry.height);
        self.inflation.update(|i| obstacle.is_occupied(i), w, h, full, &mut self.inflated);
        self.propagate_footprint(full);
        self.fuse(full);
        stats
    }

    /// Moves the window so it stays centred near the robot; returns the shift in cells
    /// when it moved. Cells that stay in the window keep everything they knew.
    pub fn follow(&mut self, robot_x: f64, robot_y: f64) -> Option<(i64, i64)> {
        if !(self.config.rolling && robot_x.is_finite() && robot_y.is_finite()) {
            return None;
        }
        let g = self.geometry;
        let cx = g.origin_x + g.width as f64 * g.resolution / 2.0;
        let cy = g.origin_y + g.height as f64 * g.resolution / 2.0;
        if (robot_x - cx).hypot(robot_y - cy) <= self.config.recenter_distance_m {
            return None;
        }
        let dx = ((robot_x - cx) / g.resolution).round() as i64;
        let dy = ((robot_y - cy) / g.resolution).round() as i64;
        if dx == 0 && dy == 0 {
            return None;
        }
        self.shift(dx, dy);
        Some((dx, dy))
    }

    /// Shifts the window by `(dx, dy)` cells (new cell (x, y) = old cell (x+dx, y+dy)).
    pub fn shift(&mut self, dx: i64, dy: i64) {
        let (w, h) = (self.geometry.width, self.geometry.height);
        // Exposed cells and the bands recomputed below are added as they are fused.
        self.dirty.shift(dx, dy, w, h);
        let g = &mut self.geometry;
        g.origin_x += dx as f64 * g.resolution;
        g.origin_y += dy as f64 * g.resolution;
        let exposed = exposed_strips(w, h, dx, dy);
        // The cells a move takes out are those the opposite move would expose. Hazard cells
        // among them take the cost they spread over kept cells with them.
        let leaving = exposed_strips(w, h, -dx, -dy);
        let leaving_sources = hazard_sources(self.hazard.level(), w, &leaving);
        // The layers move as two groups of about the same size, the evidence with the
        // hazard and fused costs on a scoped helper thread and the other derived costs on
        // this one: the move is memory-bound. The hazard state moves only over its span.
        let (memory, hazard, obstacle) = (&mut self.memory, &mut self.hazard, &mut self.obstacle);
        let (hazard_cost, fused) = (&mut self.hazard_cost, &mut self.fused);
        let (exposed_ref, leaving) = (&exposed, &leaving);
        std::thread::scope(|scope| {
            scope.spawn(move || {
                shift_grid(hazard_cost, w, h, dx, dy, 0.0);
                shift_grid(fused, w, h, dx, dy, 0.0);
                memory.keep_leaving(hazard, w, leaving, (dx, dy));
                let o = obstacle;
                shift_grid(&mut o.log_odds, w, h, dx, dy, 0.0);
                shift_grid(&mut o.observed, w, h, dx, dy, false);
                shift_grid(&mut o.occupied, w, h, dx, dy, false);
                shift_grid(&mut o.prior, w, h, dx, dy, super::obstacle::PRIOR_UNKNOWN);
                hazard.shift((w, h), (dx, dy));
                memory.restore_exposed(hazard, w, exposed_ref);
            });
            shift_grid(&mut self.experience.value, w, h, dx, dy, 0.0);
            shift_grid(&mut self.inflated, w, h, dx, dy, 0.0);
            shift_grid(&mut self.planning, w, h, dx, dy, 0.0);
            shift_grid(&mut self.footprint_hazard, w, h, dx, dy, 0.0);
            if let Some(reach) = &mut self.reach {
                shift_grid(&mut reach.cells, w, h, dx, dy, 0);
            }
        });
        // A cluster cut by the window's edge has a smaller extent now.
        let reach_changed = self.update_reach();
        self.change_pending.fill(false);
        self.changed.clear();
        self.recentered = true;
        self.pending_shift = (self.pending_shift.0 + dx, self.pending_shift.1 + dy);
        let r = self.propagator.max_radius();
        for rect in &exposed {
            self.experience.rasterize(&self.geometry, *rect);
            self.sample_prior(*rect);
        }
        // Hazard cost spreads at most its radius from a hazard cell. It changes only near
        // the cells that left (in `leaving_sources`) and near hazard cells within that
        // radius of the exposed strips (those that entered, and those whose cost reaches
        // into the strips, which are empty now); elsewhere the moved values hold.
        let rf = self.footprint_propagator.max_radius();
        let exposed_side = shift_exposed_bands(w, h, dx, dy, r.max(rf));
        let near_exposed = hazard_sources(self.hazard.level(), w, &exposed_side);
        let around_sources = |radius: usize| {
            let mut rects = vec![near_exposed.expand(radius, w, h)];
            rects.push(moved_expanded(leaving_sources, (dx, dy), radius, w, h));
            rects.retain(|r| !r.is_empty());
            rects
        };
        let cost_rects = around_sources(r);
        for &rect in &cost_rects {
            self.propagate_cost(rect);
        }
        let footprint_rects = around_sources(rf);
        for &rect in &footprint_rects {
            self.propagate_footprint(rect);
        }
        // Inflation comes from obstacles, which are everywhere: both bands.
        let ri = self.inflation.radius();
        let inflation_bands = shift_dirty_bands(w, h, dx, dy, ri);
        for &rect in &inflation_bands {
            let obstacle = &self.obstacle;
            self.inflation.update(|i| obstacle.is_occupied(i), w, h, rect, &mut self.inflated);
        }
        // With every layer up to date, the recomputed cells are fused; the inflation bands
        // hold the exposed strips (new prior and experience).
        for rect in inflation_bands.into_iter().chain(cost_rects).chain(footprint_rects) {
            self.fuse(rect);
        }
        if !reach_changed.is_empty() {
            let rect = reach_changed.expand(r, w, h);
            self.propagate_cost(rect);
            let rect = rect.union(&reach_changed.expand(rf, w, h));
            self.propagate_footprint(rect);
            self.fuse(rect);
        }
        self.change_pending.fill(false);
        self.changed.clear();
    }

    fn sample_prior(&mut self, rect: CellRect) {
        let Some(prior) = &self.prior else { return };
        for y in rect.y0..rect.y1 {
            for x in rect.x0..rect.x1 {
                let (wx, wy) = self.geometry.cell_center(x, y);
                self.obstacle.prior[y * self.geometry.width + x] = prior.sample(wx, wy);
            }
        }
    }

    /// What the map remembers, for a crash-safe snapshot.
    pub fn snapshot(&self) -> MapSnapshot {
        MapSnapshot {
            geometry: self.geometry,
            labels: self.labels.names().to_vec(),
            hazard_level: self.hazard.level.clone(),
            hazard_label: self.hazard.label.clone(),
            hazard_accepted: self.hazard.accepted.clone(),
            obstacle_log_odds: self.obstacle.log_odds.clone(),
            obstacle_observed: self.obstacle.observed.clone(),
            events: self.experience.events().to_vec(),
            remembered: self.memory.relative_cells(),
        }
    }

    /// An engine holding a snapshot's memory, with the static prior `config` names loaded
    /// (as [`new`](Self::new) does) and derived layers rebuilt.
    pub fn restore(config: MapConfig, snapshot: MapSnapshot) -> Result<Self, MapError> {
        snapshot.validate()?;
        let prior = configured_prior(&config)?;
        let mut engine = Self::with_geometry(config, snapshot.geometry, prior)?;
        for name in &snapshot.labels {
            engine.labels.intern(name);
        }
        engine.hazard.set_accepted_cells(
            snapshot.hazard_level,
            snapshot.hazard_label,
            snapshot.hazard_accepted,
        );
        let oc = engine.config.obstacle.occupied_log_odds;
        engine.obstacle.occupied = snapshot.obstacle_log_odds.iter().map(|&l| l > oc).collect();
        engine.obstacle.log_odds = snapshot.obstacle_log_odds;
        engine.obstacle.observed = snapshot.obstacle_observed;
        engine.memory = HazardMemory::from_relative_cells(&snapshot.remembered);
        for event in snapshot.events {
            engine.experience.add(&engine.geometry, event)?;
        }
        engine.rebuild();
        engine.take_changes();
        Ok(engine)
    }

    /// Anxiety levels as floats (0..3) for export.
    pub fn anxiety_levels_f32(&self) -> Vec<f32> {
        self.hazard.level().iter().map(|&l| f32::from(l)).collect()
    }

    /// Obstacle cost (0 or 1) for export.
    pub fn obstacle_f32(&self) -> Vec<f32> {
        (0..self.geometry.len()).map(|i| self.obstacle.cost(i)).collect()
    }
}

/// Rectangles of cells that are new after a shift.
fn exposed_strips(w: usize, h: usize, dx: i64, dy: i64) -> Vec<CellRect> {
    let mut out = Vec::new();
    let (wi, hi) = (w as i64, h as i64);
    if dx.abs() >= wi || dy.abs() >= hi {
        return vec![CellRect::new(0, 0, w, h)];
    }
    if dx > 0 {
        out.push(CellRect::new((wi - dx) as usize, 0, w, h));
    } else if dx < 0 {
        out.push(CellRect::new(0, 0, (-dx) as usize, h));
    }
    if dy > 0 {
        out.push(CellRect::new(0, (hi - dy) as usize, w, h));
    } else if dy < 0 {
        out.push(CellRect::new(0, 0, w, (-dy) as usize));
    }
    out
}

/// The bounding rectangle of the hazard cells (level above 0) inside `rects`.
fn hazard_sources(levels: &[u8], w: usize, rects: &[CellRect]) -> CellRect {
    let mut found = CellRect::default();
    for rect in rects {
        for y in rect.y0..rect.y1 {
            let row = &levels[y * w + rect.x0..y * w + rect.x1];
            if let (Some(first), Some(last)) =
                (row.iter().position(|&l| l > 0), row.iter().rposition(|&l| l > 0))
            {
                found.include(rect.x0 + first, y);
                found.include(rect.x0 + last, y);
            }
        }
    }
    found
}

/// `rect` (cells before a shift by `(dx, dy)`) in the window after it, grown by `radius`
/// and clipped to the window.
fn moved_expanded(
    rect: CellRect,
    (dx, dy): (i64, i64),
    radius: usize,
    w: usize,
    h: usize,
) -> CellRect {
    if rect.is_empty() {
        return rect;
    }
    let r = radius as i64;
    let clip = |v: i64, max: usize| v.clamp(0, max as i64) as usize;
    let moved = CellRect::new(
        clip(rect.x0 as i64 - dx - r, w),
        clip(rect.y0 as i64 - dy - r, h),
        clip(rect.x1 as i64 - dx + r, w),
        clip(rect.y1 as i64 - dy + r, h),
    );
    if moved.is_empty() { CellRect::default() } else { moved }
}

/// The cells within `r` of the strips a shift by `(dx, dy)` exposes, the strips included.
fn shift_exposed_bands(w: usize, h: usize, dx: i64, dy: i64, r: usize) -> Vec<CellRect> {
    let exposed = exposed_strips(w, h, dx, dy);
    exposed.iter().map(|s| s.expand(r, w, h)).filter(|s| !s.is_empty()).collect()
}

/// Bands whose cost from a kernel of reach `r` must be recomputed after a shift of
/// `(dx, dy)`, whatever the sources: the exposed strips grown by `r`, and width-`r` bands
/// at the edges whose neighbours left the window.
fn shift_dirty_bands(w: usize, h: usize, dx: i64, dy: i64, r: usize) -> Vec<CellRect> {
    let (wi, hi, ri) = (w as i64, h as i64, r as i64);
    if dx.abs() >= wi || dy.abs() >= hi {
        return vec![CellRect::new(0, 0, w, h)];
    }
    let clamp_x = |v: i64| v.clamp(0, wi) as usize;
    let clamp_y = |v: i64| v.clamp(0, hi) as usize;
    let mut out = Vec::new();
    if dx > 0 {
        out.push(CellRect::new(0, 0, clamp_x(ri), h));
        out.push(CellRect::new(clamp_x(wi - dx - ri), 0, w, h));
    } else if dx < 0 {
        out.push(CellRect::new(0, 0, clamp_x(-dx + ri), h));
        out.push(CellRect::new(clamp_x(wi - ri), 0, w, h));
    }
    if dy > 0 {
        out.push(CellRect::new(0, 0, w, clamp_y(ri)));
        out.push(CellRect::new(0, clamp_y(hi - dy - ri), w, h));
    } else if dy < 0 {
        out.push(CellRect::new(0, 0, w, clamp_y(-dy + ri)));
        out.push(CellRect::new(0, clamp_y(hi - ri), w, h));
    }
    out.retain(|r| !r.is_empty());
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The opposite move's exposed strips are exactly the old cells that leave the window
    /// (brute force: old cells whose new coordinates fall outside it).
    #[test]
    fn the_opposite_moves_exposed_strips_are_the_cells_that_leave() {
        let (w, h) = (7usize, 6usize);
        for (dx, dy) in
            [(0, 0), (3, 0), (-2, 0), (0, 4), (0, -1), (2, -3), (-5, 5), (9, 1), (-1, -9)]
        {
            let mut got: Vec<(usize, usize)> = exposed_strips(w, h, -dx, -dy)
                .iter()
                .flat_map(|r| (r.y0..r.y1).flat_map(move |y| (r.x0..r.x1).map(move |x| (x, y))))
                .collect();
            got.sort_by_key(|&(x, y)| (y, x));
            got.dedup();
            let mut leaving = Vec::new();
            for y in 0..h {
                for x in 0..w {
                    let (nx, ny) = (x as i64 - dx, y as i64 - dy);
                    if nx < 0 || ny < 0 || nx >= w as i64 || ny >= h as i64 {
                        leaving.push((x, y));
                    }
                }
            }
            assert_eq!(got, leaving, "shift ({dx}, {dy})");
        }
    }
}
