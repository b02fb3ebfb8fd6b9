//! Seeded noise streams: one small fast RNG per chunk of samples, seeded from
//! (controller seed, call number, chunk index), so the sampled noise, and therefore the
//! command, depends only on the seed and the call sequence, never on the thread count.

use rand::{Rng, SeedableRng, rngs::SmallRng};
use rand_distr::StandardNormal;

/// Samples per noise stream (and per parallel work item).
pub const CHUNK_SAMPLES: usize = 32;

/// Samples of one block: a chunk's stream is consumed block by block, and within a block
/// one hold period at a time, sample by sample, channel by channel (v, then vy for the
/// holonomic model, then w). Missing samples of a short last block still draw theirs.
pub(crate) const BLOCK_SAMPLES: usize = 8;

/// Hold periods drawn ahead at a time by [`NoiseWindow::draw`].
pub(crate) const WINDOW_PERIODS: usize = 16;

/// The next [`WINDOW_PERIODS`] hold periods of a block's noise, laid out
/// `[period][channel][sample]` so a channel's draws for the block are contiguous.
pub(crate) struct NoiseWindow {
    pub draws: [[[f32; BLOCK_SAMPLES]; 3]; WINDOW_PERIODS],
}

impl NoiseWindow {
    pub fn new() -> Self {
        Self { draws: [[[0.0; BLOCK_SAMPLES]; 3]; WINDOW_PERIODS] }
    }

    /// Draws `periods` (<= [`WINDOW_PERIODS`]) hold periods in stream order; the lateral
    /// channel only for the holonomic model (it stays 0 otherwise).
    #[inline(always)]
    pub fn draw(&mut self, rng: &mut SmallRng, holonomic: bool, periods: usize) {
        for [v, vy, w] in self.draws.iter_mut().take(periods) {
            for ((v, vy), w) in v.iter_mut().zip(vy.iter_mut()).zip(w.iter_mut()) {
                *v = rng.sample(StandardNormal);
                if holonomic {
                    *vy = rng.sample(StandardNormal);
                }
                *w = rng.sample(StandardNormal);
            }
        }
    }
}

/// The RNG of chunk `chunk` in call `iteration` of a controller seeded with `seed`.
pub fn chunk_rng(seed: u64, iteration: u64, chunk: u64) -> SmallRng {
    let key = splitmix64(
        splitmix64(seed ^ 0x4c61_4320_4d50_5049) ^ iteration.wrapping_mul(0x9e37_79b9_7f4a_7c15),
    );
    SmallRng::seed_from_u64(splitmix64(key ^ chunk.wrapping_mul(0xd1b5_4a32_d192_ed03)))
}

fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn streams_differ_by_seed_call_and_chunk_and_repeat() {
        let first = |s, i, c| chunk_rng(s, i, c).random::<u64>();
        assert_eq!(first(1, 2, 3), first(1, 2, 3));
        assert_ne!(first(1, 2, 3), first(2, 2, 3));
        assert_ne!(first(1, 2, 3), first(1, 3, 3));
        assert_ne!(first(1, 2, 3), first(1, 2, 4));
    }
}
