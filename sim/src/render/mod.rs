//! The simulated RGB-D camera: per pixel, the nearest hit among object side faces, top
//! and bottom faces and the floor, giving shaded RGB (with sign text), depth along the
//! optical axis in millimetres (optional seeded Gaussian noise), the instance label, and
//! per-frame annotations of what is in view. Rows are rendered in parallel with rayon.

pub mod camera;
pub mod export;
pub mod frame;
pub mod raycast;
pub mod scene;
pub mod shade;
pub mod wire;

pub use camera::{CameraConfig, DEFAULT_CAMERA_RATE_HZ, Intrinsics};
pub use export::{ExportError, write_frame};
pub use frame::{Annotation, RenderedFrame};

use crate::geom::{Mat3, PlanarPose, Pose2, Pose3, RigidPose, Vec3};
use crate::robot::Robot;
use crate::world::World;
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, StandardNormal};
use raycast::{Face, floor_hit, intersect_prism};
use rayon::prelude::*;
use scene::{PreparedObject, PreparedScene};

/// Rays travel at most this far (metres); beyond, they see the sky.
const FAR: f64 = 1000.0;
/// Sub-samples per axis for pixels on sign text (anti-aliasing).
const SIGN_SUPERSAMPLE: usize = 3;

/// A renderer configuration problem.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error("camera {field}: {reason}")]
    InvalidConfig { field: &'static str, reason: String },
}

/// Renders frames of a world from a camera.
#[derive(Debug, Clone)]
pub struct Renderer {
    config: CameraConfig,
    intrinsics: Intrinsics,
    /// Normalised image x of each column, y of each row.
    col_x: Vec<f64>,
    row_y: Vec<f64>,
}

/// What the nearest thing along a pixel's ray is.
#[derive(Clone, Copy)]
enum Nearest<'a> {
    Sky,
    Floor(f64),
    Object(&'a PreparedObject, raycast::PrismHit),
}

impl Renderer {
    pub fn new(config: CameraConfig) -> Result<Self, RenderError> {
        config.validate()?;
        let k = config.intrinsics();
        let col_x = (0..config.width).map(|u| (f64::from(u) - k.cx) / k.fx).collect();
        let row_y = (0..config.height).map(|v| (f64::from(v) - k.cy) / k.fy).collect();
        Ok(Self { config, intrinsics: k, col_x, row_y })
    }

    pub fn config(&self) -> &CameraConfig {
        &self.config
    }

    pub fn intrinsics(&self) -> Intrinsics {
        self.intrinsics
    }

    /// Renders the robot's camera view of `world` at the world's current time.
    pub fn render_robot(&self, world: &World, robot: &Robot, seq: u64) -> RenderedFrame {
        self.render(world, robot.base_in_world(), robot.camera_to_base(), seq)
    }

    /// Renders the view of a camera mounted at `camera_to_base` on a base at `base` (planar).
    pub fn render_at(
        &self,
        world: &World,
        base: Pose2,
        camera_to_base: Pose3,
        seq: u64,
    ) -> RenderedFrame {
        self.render(world, base.to_pose3(), camera_to_base, seq)
    }

    /// Renders `world` at its current time from the camera at `base_in_world *
    /// camera_to_base`. `seq` numbers the frame and seeds its depth noise.
    pub fn render(
        &self,
        world: &World,
        base_in_world: Pose3,
        camera_to_base: Pose3,
        seq: u64,
    ) -> RenderedFrame {
        let cam = base_in_world.compose_rigid(&camera_to_base);
        let r_wc = cam.rotation_quat().to_mat3();
        let origin = cam.translation_vec();
        let k = self.intrinsics;
        let scene = scene::prepare(world, origin, &r_wc, &k);
        let (w, h) = (k.width as usize, k.height as usize);
        let mut rgb = vec![0u8; w * h * 3];
        let mut depth_mm = vec![0u16; w * h];
        let mut labels = vec![0u16; w * h];
        let ctx = RowContext { renderer: self, world, scene: &scene, r_wc, origin, seq };
        rgb.par_chunks_mut(w * 3)
            .zip(depth_mm.par_chunks_mut(w))
            .zip(labels.par_chunks_mut(w))
            .enumerate()
            .for_each(|(v, ((rgb_row, depth_row), label_row))| {
                ctx.render_row(v, rgb_row, depth_row, label_row);
            });
        let annotations = annotate(world, k.width, &depth_mm, &labels);
        let instances = annotations.iter().map(|a| (a.instance_id, a.label.clone())).collect();
        RenderedFrame {
            seq,
            stamp: world.time(),
            width: k.width,
            height: k.height,
            rgb,
            depth_mm,
            labels,
            instances,
            annotations,
            intrinsics: k,
            camera_to_base,
            base_in_world,
        }
    }
}

struct RowContext<'a> {
    renderer: &'a Renderer,
    world: &'a World,
    scene: &'a PreparedScene,
    r_wc: Mat3,
    origin: Vec3,
    seq: u64,
}

impl RowContext<'_> {
    fn ray(&self, x: f64, y: f64) -> Vec3 {
        let r = &self.r_wc;
        r.column(0) * x + r.column(1) * y + r.column(2)
    }

    fn render_row(&self, v: usize, rgb: &mut [u8], depth: &mut [u16], labels: &mut [u16]) {
        let cfg = &self.renderer.config;
        let candidates: Vec<(&PreparedObject, u32, u32)> = self
            .scene
            .objects
            .iter()
            .filter_map(|o| o.span(v as u32).map(|(lo, hi)| (o, lo, hi)))
            .collect();
        let noisy = cfg.noise_std_m > 0.0 || cfg.noise_quadratic > 0.0;
        let mut rng =
            noisy.then(|| StdRng::seed_from_u64(noise_seed(cfg.seed, self.seq, v as u64)));
        let y = self.renderer.row_y[v];
        let appearance = self.world.appearance();
        for (u, &x) in self.renderer.col_x.iter().enumerate() {
            let d = self.ray(x, y);
            let nearest = self.trace(&candidates, u as u32, d);
            let (t, color, label) = match nearest {
                Nearest::Sky => (None, appearance.sky_color, 0),
                Nearest::Floor(t) => {
                    let p = self.origin + d * t;
                    let base = shade::floor_color(appearance, p.x, p.y);
                    let len = d.norm();
                    let k = shade::brightness(Vec3::new(0.0, 0.0, 1.0), d * (1.0 / len), t * len);
                    (Some(t), shade::scale(base, k), 0)
                }
                Nearest::Object(o, hit) => {
                    let base = self.surface_color(o, hit, u as f64, v as f64, d);
                    let len = d.norm();
                    let k = shade::brightness(hit.normal, d * (1.0 / len), hit.t * len);
                    (Some(hit.t), shade::scale(base, k), o.instance)
                }
            };
            rgb[3 * u..3 * u + 3].copy_from_slice(&color);
            labels[u] = label;
            depth[u] = match t {
                Some(z) if z >= cfg.min_range_m && z <= cfg.max_range_m => {
                    let z = match rng.as_mut() {
                        Some(rng) => {
                            let sigma = cfg.noise_std_m + cfg.noise_quadratic * z * z;
                            let n: f64 = StandardNormal.sample(rng);
                            z + sigma * n
                        }
                        None => z,
                    };
                    (z * 1000.0).round().clamp(1.0, 65535.0) as u16
                }
                _ => 0,
            };
        }
    }

    fn trace<'s>(
        &self,
        candidates: &[(&'s PreparedObject, u32, u32)],
        u: u32,
        d: Vec3,
    ) -> Nearest<'s> {
        let mut best = match floor_hit(self.origin, d) {
            Some(t) if t < FAR => Nearest::Floor(t),
            _ => Nearest::Sky,
        };
        let mut best_t = match best {
            Nearest::Floor(t) => t,
            _ => FAR,
        };
        for &(o, lo, hi) in candidates {
            if o.min_depth >= best_t {
                break;
            }
            if u < lo || u > hi {
                continue;
            }
            let hit =
                intersect_prism(&o.shape, o.z_min, o.z_max, self.origin, d, scene::NEAR, best_t);
            if let Some(hit) = hit.filter(|h| h.t < best_t) {
                best_t = hit.t;
                best = Nearest::Object(o, hit);
            }
        }
        best
    }

    /// Unshaded colour of an object hit, with sign text anti-aliased by sub-sampling the
    /// face plane.
    fn surface_color(
        &self,
        o: &PreparedObject,
        hit: raycast::PrismHit,
        u: f64,
        v: f64,
        d: Vec3,
    ) -> [f32; 3] {
        let (Some(sign), Face::Side(face @ (0 | 1))) = (&o.sign, hit.face) else {
            return o.color;
        };
        let p = self.origin + d * hit.t;
        let Some(centre) = sign.sample(face, p.x, p.y, p.z) else {
            return o.color;
        };
        // A pixel much smaller than a font pixel needs no anti-aliasing.
        let k = &self.renderer.intrinsics;
        let len = d.norm();
        let slant = (hit.normal.dot(d) / len).abs().max(0.05);
        let footprint = hit.t * len / (k.fx * slant);
        if 4.0 * footprint < sign.layout.module() {
            return if centre { sign.text_color } else { sign.background };
        }
        // The face plane: through the hit point with the hit normal. Sub-samples on a
        // 3x3 grid; when the four corner samples agree the pixel is inside one font cell
        // and the rest are skipped.
        let n = hit.normal;
        let sample = |i: usize, j: usize| {
            let du = (i as f64 + 0.5) / SIGN_SUPERSAMPLE as f64 - 0.5;
            let dv = (j as f64 + 0.5) / SIGN_SUPERSAMPLE as f64 - 0.5;
            let ds = self.ray((u + du - k.cx) / k.fx, (v + dv - k.cy) / k.fy);
            let denom = n.dot(ds);
            if denom >= 0.0 {
                return None;
            }
            let q = self.origin + ds * (n.dot(p - self.origin) / denom);
            sign.sample(face, q.x, q.y, q.z)
        };
        let color_of = |s: Option<bool>| match s {
            Some(true) => sign.text_color,
            Some(false) => sign.background,
            None => o.color,
        };
        let last = SIGN_SUPERSAMPLE - 1;
        let corners = [sample(0, 0), sample(last, 0), sample(0, last), sample(last, last)];
        if corners.iter().all(|c| *c == corners[0]) {
            return color_of(corners[0]);
        }
        let mut sum = [0.0f32; 3];
        for i in 0..SIGN_SUPERSAMPLE {
            for j in 0..SIGN_SUPERSAMPLE {
                let c = color_of(sample(i, j));
                for (s, c) in sum.iter_mut().zip(c) {
                    *s += c;
                }
            }
        }
        sum.map(|s| s / (SIGN_SUPERSAMPLE * SIGN_SUPERSAMPLE) as f32)
    }
}

/// A per-row seed from the camera seed, the frame number and the row.
fn noise_seed(seed: u64, seq: u64, row: u64) -> u64 {
    let mut z =
        seed ^ seq.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ row.wrapping_mul(0xD1B5_4A32_D192_ED03);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The text printed on each instance (its own signs and its parts'), top panel first,
/// panels joined by " / " and line breaks read as spaces.
fn sign_texts(world: &World) -> std::collections::HashMap<usize, String> {
    let mut panels: Vec<(usize, f64, String)> = world
        .objects()
        .iter()
        .enumerate()
        .filter(|(_, o)| o.visible)
        .filter_map(|(i, o)| {
            let text = o.sign.as_ref()?.text.split_whitespace().collect::<Vec<_>>().join(" ");
            Some((world.root_of(i), o.z_max, text))
        })
        .collect();
    panels.sort_by(|a, b| a.0.cmp(&b.0).then(b.1.total_cmp(&a.1)));
    let mut out: std::collections::HashMap<usize, String> = std::collections::HashMap::new();
    for (root, _, text) in panels {
        out.entry(root).and_modify(|t| *t = format!("{t} / {text}")).or_insert(text);
    }
    out
}

/// Annotations of every instance with pixels in the label image.
fn annotate(world: &World, width: u32, depth_mm: &[u16], labels: &[u16]) -> Vec<Annotation> {
    struct Acc {
        count: u32,
        bbox: [u32; 4],
        min_mm: u16,
    }
    let mut acc: Vec<Option<Acc>> = (0..=world.objects().len()).map(|_| None).collect();
    for (i, (&id, &mm)) in labels.iter().zip(depth_mm).enumerate() {
        if id == 0 {
            continue;
        }
        let (u, v) = (i as u32 % width, i as u32 / width);
        let Some(slot) = acc.get_mut(usize::from(id)) else { continue };
        let a = slot.get_or_insert(Acc { count: 0, bbox: [u, v, u, v], min_mm: u16::MAX });
        a.count += 1;
        a.bbox = [a.bbox[0].min(u), a.bbox[1].min(v), a.bbox[2].max(u), a.bbox[3].max(v)];
        if mm > 0 {
            a.min_mm = a.min_mm.min(mm);
        }
    }
    let texts = sign_texts(world);
    acc.into_iter()
        .enumerate()
        .filter_map(|(id, a)| {
            let a = a?;
            let id = u16::try_from(id).ok()?;
            let index = world.index_of_instance(id)?;
            let o = world.object(index)?;
            let mut attributes = o.attributes.clone();
            if let Some(text) = texts.get(&index) {
                attributes.entry("text".to_string()).or_insert_with(|| text.clone());
            }
            Some(Annotation {
                instance_id: id,
                name: o.name.clone(),
                label: o.label.clone(),
                attributes,
                pixel_count: a.count,
                bbox: a.bbox,
                min_depth_m: (a.min_mm != u16::MAX).then(|| f64::from(a.min_mm) / 1000.0),
            })
        })
        .collect()
}
