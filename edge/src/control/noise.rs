//! Seeded noise streams: one small fast RNG per chunk of samples, seeded from
//! (controller seed, call number, chunk index), so the sampled noise, and therefore the
//! command, depends only on the seed and the call sequence, never on the thread count.

use rand::{SeedableRng, rngs::SmallRng};

/// Samples per noise stream (and per parallel work item).
pub const CHUNK_SAMPLES: usize = 32;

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
