//! Seeded Gaussian noise for the rollouts: a counter-based stream per chunk of samples,
//! keyed by (controller seed, call number, chunk index), in which every draw is a function
//! of (sample, hold period, channel) alone, so the noise (and therefore the command)
//! depends only on the seed and the call sequence, never on the thread count or kernel.
//! Each pair of draws is Box-Muller on two hashed 24-bit uniforms, with the logarithm and
//! sine/cosine as polynomials in plain `f32` arithmetic, so `noise_avx2` (eight samples
//! per register) gives the same bits.

use std::f32::consts::{FRAC_PI_2, LN_2, SQRT_2};

/// Samples per noise stream (and per parallel work item).
pub const CHUNK_SAMPLES: usize = 32;

/// Samples advanced together by the fused kernel.
pub(crate) const BLOCK_SAMPLES: usize = 8;

/// The key of one chunk's stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NoiseKey {
    pub(crate) add: u32,
    pub(crate) xor: u32,
}

/// The stream of chunk `chunk` in call `iteration` of a controller seeded with `seed`.
pub fn chunk_key(seed: u64, iteration: u64, chunk: u64) -> NoiseKey {
    let key = splitmix64(
        splitmix64(seed ^ 0x4c61_4320_4d50_5049) ^ iteration.wrapping_mul(0x9e37_79b9_7f4a_7c15),
    );
    let z = splitmix64(key ^ chunk.wrapping_mul(0xd1b5_4a32_d192_ed03));
    NoiseKey { add: z as u32, xor: (z >> 32) as u32 }
}

fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Wellons' `lowbias32`: a bijective 32-bit mix.
#[inline(always)]
pub(crate) fn mix32(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^ (x >> 16)
}

impl NoiseKey {
    /// Random bits number `counter` of the stream (two mixing rounds, the key between
    /// them, so streams of different keys never share a stretch).
    #[inline(always)]
    pub(crate) fn bits(self, counter: u32) -> u32 {
        mix32(mix32(counter.wrapping_add(self.add)) ^ self.xor)
    }
}

/// The first of the two counters of Box-Muller pair `pair` (0: v and w, 1: vy) of
/// sample `sample` (< [`CHUNK_SAMPLES`]) in hold period `period`; wraps after 2^25 periods.
#[inline(always)]
pub(crate) fn counter(sample: usize, period: usize, pair: usize) -> u32 {
    let slot = (period as u32).wrapping_mul(CHUNK_SAMPLES as u32).wrapping_add(sample as u32);
    slot.wrapping_mul(4).wrapping_add(2 * pair as u32)
}

/// `1 / 2^24` and `1 / 2^22`.
pub(crate) const INV_2_24: f32 = 1.0 / 16_777_216.0;
pub(crate) const INV_2_22: f32 = 1.0 / 4_194_304.0;

/// `ln(u)` for `u` in `(0, 1]` (normal floats): `e ln 2 + ln m` with `m` in
/// `[sqrt(1/2), sqrt(2)]`, `ln m = 2 atanh(s)`, `s = (m - 1) / (m + 1)`, by its series
/// to `s^9` (|s| <= 0.172: truncation below 1e-9).
#[inline(always)]
pub(crate) fn ln_unit(u: f32) -> f32 {
    let bits = u.to_bits();
    let mut e = (bits >> 23) as i32 - 127;
    let mut m = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000);
    if m > SQRT_2 {
        m *= 0.5;
        e += 1;
    }
    let s = (m - 1.0) / (m + 1.0);
    let s2 = s * s;
    let p = 1.0 + s2 * (1.0 / 3.0 + s2 * (1.0 / 5.0 + s2 * (1.0 / 7.0 + s2 * (1.0 / 9.0))));
    e as f32 * LN_2 + 2.0 * s * p
}

/// `(cos, sin)` of `phi` in `[-pi/4, pi/4]` by their Taylor series to degree 10 and 9
/// (truncation below 2e-9).
#[inline(always)]
pub(crate) fn sin_cos_quarter(phi: f32) -> (f32, f32) {
    let p2 = phi * phi;
    let s = phi
        * (1.0
            - p2 * (1.0 / 6.0 - p2 * (1.0 / 120.0 - p2 * (1.0 / 5040.0 - p2 * (1.0 / 362_880.0)))));
    let c = 1.0
        - p2 * (0.5
            - p2 * (1.0 / 24.0
                - p2 * (1.0 / 720.0 - p2 * (1.0 / 40_320.0 - p2 * (1.0 / 3_628_800.0)))));
    (c, s)
}

/// Two independent standard normal draws from counters `counter` and `counter + 1`:
/// radius `sqrt(-2 ln u)` with `u = (k + 1) / 2^24` from the first word's top 24 bits (so
/// |draw| <= 5.77), angle `q pi/2 + phi` from the second's: quadrant `q` from its top two
/// bits, `phi` uniform in `[-pi/4, pi/4)` from the next 22.
#[inline(always)]
pub(crate) fn normal_pair(key: NoiseKey, counter: u32) -> (f32, f32) {
    let (h1, h2) = (key.bits(counter), key.bits(counter.wrapping_add(1)));
    let u = ((h1 >> 8) + 1) as f32 * INV_2_24;
    let r = (-2.0 * ln_unit(u)).sqrt();
    let phi = (((h2 >> 8) & 0x003f_ffff) as f32 * INV_2_22 - 0.5) * FRAC_PI_2;
    let (c, s) = sin_cos_quarter(phi);
    let (c, s) = match h2 >> 30 {
        0 => (c, s),
        1 => (-s, c),
        2 => (-c, -s),
        _ => (s, -c),
    };
    (r * c, r * s)
}

/// The noise sample `sample` of a chunk holds during hold period `period`, per channel
/// (v, vy, w); vy is drawn only for the holonomic model (0 otherwise).
#[inline(always)]
pub(crate) fn normals(key: NoiseKey, sample: usize, period: usize, holonomic: bool) -> [f32; 3] {
    let (v, w) = normal_pair(key, counter(sample, period, 0));
    let vy = if holonomic { normal_pair(key, counter(sample, period, 1)).0 } else { 0.0 };
    [v, vy, w]
}

#[cfg(test)]
#[path = "noise_tests.rs"]
mod tests;
