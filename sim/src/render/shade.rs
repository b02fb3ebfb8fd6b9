//! Colours of hits: Lambert shading from a fixed sky light plus a weak headlight, a
//! distance falloff, the floor's checker tiles and sign text sampled on sign faces.

use crate::geom::Vec3;
use crate::world::Appearance;

const AMBIENT: f64 = 0.36;
const SUN: f64 = 0.44;
const HEADLIGHT: f64 = 0.26;
const FALLOFF: f64 = 0.012;

/// Unit direction towards the light (from above, slightly from -x, -y): (-0.35, -0.25,
/// 0.90) normalised.
const LIGHT: Vec3 = Vec3::new(-0.350_878_3, -0.250_627_4, 0.902_258_5);

/// Brightness of a face with `normal` seen along unit ray direction `view` at `distance`.
pub fn brightness(normal: Vec3, view: Vec3, distance: f64) -> f64 {
    let sun = normal.dot(LIGHT).max(0.0);
    let head = (-normal.dot(view)).max(0.0);
    (AMBIENT + SUN * sun + HEADLIGHT * head) / (1.0 + FALLOFF * distance * distance)
}

pub fn to_f32(c: [u8; 3]) -> [f32; 3] {
    [c[0] as f32, c[1] as f32, c[2] as f32]
}

pub fn scale(c: [f32; 3], k: f64) -> [u8; 3] {
    // Float-to-int `as` saturates (and maps NaN to 0); adding 0.5 rounds the
    // non-negative products to nearest.
    let k = k as f32;
    [(c[0] * k + 0.5) as u8, (c[1] * k + 0.5) as u8, (c[2] * k + 0.5) as u8]
}

pub fn mix(a: [f32; 3], b: [f32; 3], w_b: f32) -> [f32; 3] {
    [a[0] + (b[0] - a[0]) * w_b, a[1] + (b[1] - a[1]) * w_b, a[2] + (b[2] - a[2]) * w_b]
}

/// Unshaded floor colour at world point (x, y).
pub fn floor_color(appearance: &Appearance, x: f64, y: f64) -> [f32; 3] {
    let s = appearance.floor_tile_size;
    if s > 0.0 && ((x / s).floor() as i64 + (y / s).floor() as i64).rem_euclid(2) == 1 {
        to_f32(appearance.floor_tile_color)
    } else {
        to_f32(appearance.floor_color)
    }
}
