//! Depth projection: turns a depth image with pinhole intrinsics, the camera-to-world
//! pose and optional hazard masks into per-cell observations of one frame (obstacle
//! hits, ray endpoints for clearing, hazard cells), reusing its buffers between frames.

use super::anxiety::Anxiety;
use super::config::ProjectionConfig;
use super::depth_frame::{DepthFrame, DepthPixels, validate_frame};
use super::error::MapError;
use super::grid::GridGeometry;
use super::masks::HazardMasks;
use super::projection_bands::Bands;
use super::projection_pass::{OBSTACLE_HIT, PixelPass, RAY_END};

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
