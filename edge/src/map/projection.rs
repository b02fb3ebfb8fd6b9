//! Depth projection: turns a depth image with pinhole intrinsics, the camera-to-world
//! pose and optional hazard masks into per-cell observations of one frame (obstacle
//! hits, ray endpoints for clearing, hazard cells), reusing its buffers between frames.

use nalgebra::Isometry3;

use super::config::ProjectionConfig;
use super::error::MapError;
use super::grid::GridGeometry;
use super::projection_bands::Bands;
use super::projection_pass::{OBSTACLE_HIT, PixelPass, RAY_END};

/// Largest accepted depth image side, in pixels.
pub const MAX_IMAGE_SIDE: usize = 8192;

/// Pinhole intrinsics of the depth image (optical frame: z forward, x right, y down).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinholeIntrinsics {
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
}

/// Depth pixels, row-major.
#[derive(Debug, Clone, Copy)]
pub enum DepthPixels<'a> {
    /// Integer depth times `metres_per_unit` (0.001 for millimetres); 0 = no return.
    U16 { values: &'a [u16], metres_per_unit: f32 },
    /// Depth in metres; 0, NaN or infinity = no return.
    F32(&'a [f32]),
}

/// One depth frame as the map sees it.
#[derive(Debug, Clone, Copy)]
pub struct DepthFrame<'a> {
    pub width: usize,
    pub height: usize,
    pub intrinsics: PinholeIntrinsics,
    pub depth: DepthPixels<'a>,
    /// Camera optical frame to world (base pose in world composed with camera-to-base).
    pub camera_to_world: Isometry3<f64>,
}

/// Anxiety of a hazard mask: scored 1..=3, or detected but not yet scored.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Anxiety {
    Unscored,
    Level(u8),
}

impl Anxiety {
    /// Level used for cost (0 for unscored); out-of-range levels are rejected earlier.
    pub fn level(self) -> u8 {
        match self {
            Anxiety::Unscored => 0,
            Anxiety::Level(l) => l,
        }
    }

    /// Validated constructor for a 1..=3 score.
    pub fn scored(level: u8) -> Result<Self, MapError> {
        if (1..=3).contains(&level) {
            Ok(Anxiety::Level(level))
        } else {
            Err(MapError::input("anxiety", format!("{level} is outside 1..3")))
        }
    }
}

/// Per-pixel hazard masks of one frame: `pixel_hazard[i]` is 0 (no hazard) or
/// `k + 1` for hazard `hazards[k]`. Build one from boolean masks with [`HazardMasks::merge`].
#[derive(Debug, Clone, Default)]
pub struct HazardMasks {
    pub width: usize,
    pub height: usize,
    pub pixel_hazard: Vec<u8>,
    pub hazards: Vec<MaskedHazard>,
}

/// The hazard a mask belongs to: its label id (see `LabelTable`) and anxiety.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MaskedHazard {
    pub label_id: u16,
    pub anxiety: Anxiety,
}

impl HazardMasks {
    /// Merges boolean masks (`mask[i] != 0` = inside) into one index image; where masks
    /// overlap the pixel keeps the hazard of highest anxiety (unscored counts lowest).
    pub fn merge(
        width: usize,
        height: usize,
        masks: &[(MaskedHazard, &[u8])],
    ) -> Result<Self, MapError> {
        if masks.len() > 254 {
            return Err(MapError::input("masks", format!("{} masks, limit 254", masks.len())));
        }
        let mut out = HazardMasks {
            width,
            height,
            pixel_hazard: vec![0; width * height],
            hazards: Vec::with_capacity(masks.len()),
        };
        for (k, (hazard, mask)) in masks.iter().enumerate() {
            if mask.len() != width * height {
                return Err(MapError::input(
                    format!("masks[{k}]"),
                    format!("{} pixels, expected {width}x{height}", mask.len()),
                ));
            }
            if let Anxiety::Level(l) = hazard.anxiety {
                Anxiety::scored(l)?;
            }
            out.hazards.push(*hazard);
            let index = (k + 1) as u8;
            let my_rank = hazard.anxiety.level();
            for (slot, &m) in out.pixel_hazard.iter_mut().zip(mask.iter()) {
                if m != 0 {
                    let current = *slot;
                    if current == 0
                        || out.hazards[usize::from(current) - 1].anxiety.level() < my_rank
                    {
                        *slot = index;
                    }
                }
            }
        }
        Ok(out)
    }

    fn validate(&self, width: usize, height: usize) -> Result<(), MapError> {
        if self.width != width || self.height != height {
            return Err(MapError::input(
                "masks",
                format!("{}x{} does not match depth {width}x{height}", self.width, self.height),
            ));
        }
        if self.pixel_hazard.len() != width * height {
            return Err(MapError::input(
                "masks.pixel_hazard",
                format!("{} pixels, expected {}", self.pixel_hazard.len(), width * height),
            ));
        }
        for (k, h) in self.hazards.iter().enumerate() {
            if let Anxiety::Level(l) = h.anxiety
                && !(1..=3).contains(&l)
            {
                return Err(MapError::input(
                    format!("masks.hazards[{k}].anxiety"),
                    format!("{l} is outside 1..3"),
                ));
            }
        }
        let n = self.hazards.len();
        if let Some(bad) = self.pixel_hazard.iter().find(|&&p| usize::from(p) > n) {
            return Err(MapError::input(
                "masks.pixel_hazard",
                format!("index {bad} but only {n} hazards"),
            ));
        }
        Ok(())
    }
}

/// A hazard observation of one cell in one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HazardHit {
    pub cell: u32,
    pub label_id: u16,
    pub anxiety: Anxiety,
}

/// What one frame saw, per cell (each list holds a cell at most once).
#[derive(Debug, Default)]
pub struct FrameObservation {
    /// Sensor position in continuous cell coordinates (start of every ray).
    pub sensor_cell: (f64, f64),
    /// Cells where a point in the obstacle height band landed.
    pub obstacle_hits: Vec<u32>,
    /// Cells where any valid point within obstacle range landed (ray endpoints).
    pub ray_ends: Vec<u32>,
    /// Hazard cells with the highest-anxiety hazard seen in each.
    pub hazard_hits: Vec<HazardHit>,
    /// Pixels used / dropped, for status.
    pub valid_pixels: usize,
    pub dropped_edge_pixels: usize,
    pub out_of_grid_points: usize,
}

/// Projects frames into a grid; holds scratch buffers sized to the grid.
#[derive(Debug, Default)]
pub struct Projector {
    depth_m: Vec<f32>,
    col_ray: Vec<f64>,
    /// Per-cell frame stamps for de-duplication (hits, ends, hazards).
    stamp_hit: Vec<u32>,
    stamp_end: Vec<u32>,
    /// Index into `hazard_hits` for cells hazard-stamped this frame.
    hazard_slot: Vec<u32>,
    stamp_hazard: Vec<u32>,
    frame: u32,
    /// Per-band results of the pixel pass, reused between frames.
    bands: Bands,
    /// Zeros as wide as the image: the hazard row of frames without masks.
    no_hazard_row: Vec<u8>,
}

impl Projector {
    fn ensure(&mut self, cells: usize) {
        if self.stamp_hit.len() != cells {
            self.stamp_hit = vec![0; cells];
            self.stamp_end = vec![0; cells];
            self.stamp_hazard = vec![0; cells];
            self.hazard_slot = vec![0; cells];
            self.frame = 0;
        }
        self.frame = self.frame.wrapping_add(1);
        if self.frame == 0 {
            self.stamp_hit.fill(0);
            self.stamp_end.fill(0);
            self.stamp_hazard.fill(0);
            self.frame = 1;
        }
    }

    /// Validates the frame and masks, then fills `out` with this frame's per-cell view.
    pub fn project(
        &mut self,
        config: &ProjectionConfig,
        grid: &GridGeometry,
        frame: &DepthFrame<'_>,
        masks: Option<&HazardMasks>,
        out: &mut FrameObservation,
    ) -> Result<(), MapError> {
        validate_frame(frame)?;
        if let Some(m) = masks {
            m.validate(frame.width, frame.height)?;
        }
        out.obstacle_hits.clear();
        out.ray_ends.clear();
        out.hazard_hits.clear();
        out.valid_pixels = 0;
        out.dropped_edge_pixels = 0;
        out.out_of_grid_points = 0;
        self.ensure(grid.len());
        let stamp = self.frame;
        let (w, h) = (frame.width, frame.height);
        self.load_depth(frame);

        let iso = frame.camera_to_world;
        let rot = iso.rotation.to_rotation_matrix();
        let r = rot.matrix();
        let t = iso.translation.vector;
        let (sx, sy) = grid.world_to_cell_f(t.x, t.y);
        out.sensor_cell = (sx, sy);
        // Work relative to the grid origin, in cell units for x and y.
        let inv_res = 1.0 / grid.resolution;
        let col = |c: usize| [r[(0, c)] * inv_res, r[(1, c)] * inv_res, r[(2, c)]];
        let (rc0, rc1, rc2) = (col(0), col(1), col(2));
        let origin = [sx, sy, t.z];
        let intr = frame.intrinsics;
        self.col_ray.clear();
        self.col_ray.extend((0..w).map(|u| (u as f64 - intr.cx) / intr.fx));

        self.no_hazard_row.resize(w, 0);
        let stride = config.pixel_stride.max(1);
        let (gw, gh) = (grid.width as f64, grid.height as f64);
        let pass = PixelPass {
            depth: &self.depth_m,
            col_ray: &self.col_ray,
            width: w,
            height: h,
            stride,
            min_d: config.min_depth_m as f32,
            obs_max: config.obstacle_max_depth_m as f32,
            haz_max: config.hazard_max_depth_m as f32,
            obstacle_band: (
                config.obstacle_min_height_m as f32,
                config.obstacle_max_height_m as f32,
            ),
            hazard_band: (config.hazard_min_height_m as f32, config.hazard_max_height_m as f32),
            edge: config.depth_edge_filter.map(|e| (e.edge_abs_m as f32, e.edge_rel as f32)),
            grid_size: (gw, gh),
            grid_width: grid.width,
            axes: (rc0, rc1, rc2),
            origin,
            intrinsics: intr,
            masks,
            no_hazard_row: &self.no_hazard_row,
        };
        let bands = self.bands.project(&pass);

        // Merge in row-major order, so the result does not depend on how rows were split.
        for chunk in bands {
            out.valid_pixels += chunk.valid;
            out.dropped_edge_pixels += chunk.dropped_edge;
            out.out_of_grid_points += chunk.out_of_grid;
            for p in &chunk.points {
                let (cell, flags, hazard_id) = (p.cell() as usize, p.flags(), p.hazard());
                if flags & RAY_END != 0 && self.stamp_end[cell] != stamp {
                    self.stamp_end[cell] = stamp;
                    out.ray_ends.push(p.cell());
                }
                if flags & OBSTACLE_HIT != 0 && self.stamp_hit[cell] != stamp {
                    self.stamp_hit[cell] = stamp;
                    out.obstacle_hits.push(p.cell());
                }
                if let (true, Some(m)) = (hazard_id != 0, masks) {
                    let hazard = m.hazards[usize::from(hazard_id) - 1];
                    if self.stamp_hazard[cell] != stamp {
                        self.stamp_hazard[cell] = stamp;
                        self.hazard_slot[cell] = out.hazard_hits.len() as u32;
                        out.hazard_hits.push(HazardHit {
                            cell: p.cell(),
                            label_id: hazard.label_id,
                            anxiety: hazard.anxiety,
                        });
                    } else {
                        let slot = &mut out.hazard_hits[self.hazard_slot[cell] as usize];
                        if hazard.anxiety.level() > slot.anxiety.level() {
                            slot.label_id = hazard.label_id;
                            slot.anxiety = hazard.anxiety;
                        }
                    }
                }
            }
        }
        Ok(())
    }

    fn load_depth(&mut self, frame: &DepthFrame<'_>) {
        self.depth_m.clear();
        match frame.depth {
            DepthPixels::U16 { values, metres_per_unit } => {
                self.depth_m.extend(
                    values.iter().map(|&d| if d == 0 { 0.0 } else { d as f32 * metres_per_unit }),
                );
            }
            DepthPixels::F32(values) => {
                self.depth_m
                    .extend(values.iter().map(|&d| if d.is_finite() && d > 0.0 { d } else { 0.0 }));
            }
        }
    }
}

/// Checks sizes, intrinsics and pose before any pixel is used.
pub fn validate_frame(frame: &DepthFrame<'_>) -> Result<(), MapError> {
    let (w, h) = (frame.width, frame.height);
    if w == 0 || h == 0 || w > MAX_IMAGE_SIDE || h > MAX_IMAGE_SIDE {
        return Err(MapError::input("depth.size", format!("{w}x{h} out of 1..{MAX_IMAGE_SIDE}")));
    }
    let n = match frame.depth {
        DepthPixels::U16 { values, metres_per_unit } => {
            if !(metres_per_unit.is_finite() && metres_per_unit > 0.0) {
                return Err(MapError::input(
                    "depth.metres_per_unit",
                    format!("{metres_per_unit} must be > 0"),
                ));
            }
            values.len()
        }
        DepthPixels::F32(values) => values.len(),
    };
    if n != w * h {
        return Err(MapError::input("depth.data", format!("{n} pixels, expected {w}x{h}")));
    }
    let k = frame.intrinsics;
    for (name, v) in [("fx", k.fx), ("fy", k.fy)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(MapError::input(format!("intrinsics.{name}"), format!("{v} must be > 0")));
        }
    }
    for (name, v) in [("cx", k.cx), ("cy", k.cy)] {
        if !v.is_finite() {
            return Err(MapError::input(
                format!("intrinsics.{name}"),
                format!("{v} is not finite"),
            ));
        }
    }
    let t = frame.camera_to_world.translation.vector;
    let q = frame.camera_to_world.rotation.coords;
    if !(t.iter().all(|v| v.is_finite()) && q.iter().all(|v| v.is_finite())) {
        return Err(MapError::input("camera_to_world", "pose is not finite"));
    }
    Ok(())
}
