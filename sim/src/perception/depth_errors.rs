//! Errors of the simulated depth camera, applied to the rendered millimetre depth image:
//! Gaussian noise whose standard deviation grows with range squared (as for
//! structured-light and stereo RGB-D cameras) and pixels with no return (holes).

use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use super::profile::DepthErrorParams;

/// Noise standard deviation at range `z` metres.
pub fn sigma_at(params: &DepthErrorParams, z: f64) -> f64 {
    params.noise_base_m + params.noise_quadratic_per_m * z * z
}

/// Adds noise and holes to a depth image in millimetres (0 = no return, left alone).
pub fn apply(params: &DepthErrorParams, depth_mm: &mut [u16], rng: &mut impl Rng) {
    let noisy = params.noise_base_m > 0.0 || params.noise_quadratic_per_m > 0.0;
    if !noisy && params.hole_rate <= 0.0 {
        return;
    }
    for d in depth_mm.iter_mut().filter(|d| **d > 0) {
        if params.hole_rate > 0.0 && rng.random_bool(params.hole_rate) {
            *d = 0;
            continue;
        }
        if noisy {
            let z = f64::from(*d) / 1000.0;
            let n: f64 = StandardNormal.sample(rng);
            let noisy_z = z + sigma_at(params, z) * n;
            *d = (noisy_z * 1000.0).round().clamp(1.0, 65535.0) as u16;
        }
    }
}
