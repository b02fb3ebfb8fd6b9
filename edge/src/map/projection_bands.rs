//! Splits a frame's rows into bands and projects them on the calling thread and on scoped
//! helper threads that claim bands as they come free. The caller works from the first
//! band, so a helper that starts late never holds the frame back by more than one band.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, PoisonError};
use std::thread;

use super::projection_pass::{PixelPass, RowChunk};

/// Below this many sampled pixels a frame is projected on the calling thread alone.
pub const PARALLEL_MIN_PIXELS: usize = 32 * 1024;
/// Bands a large frame is split into (several per thread keeps the threads even).
pub const BANDS: usize = 16;
/// Most threads (the caller included) one frame is projected on.
pub const MAX_THREADS: usize = 4;

/// Per-band results, reused between frames.
#[derive(Debug)]
pub struct Bands {
    chunks: Vec<Mutex<RowChunk>>,
    threads: usize,
}

impl Default for Bands {
    fn default() -> Self {
        let cores = thread::available_parallelism().map_or(1, |n| n.get());
        Self { chunks: Vec::new(), threads: cores.clamp(1, MAX_THREADS) }
    }
}

impl Bands {
    /// Projects every sampled row of the frame and returns the bands in row order.
    pub fn project<'s>(&'s mut self, pass: &PixelPass<'_>) -> impl Iterator<Item = &'s RowChunk> {
        let (h, stride) = (pass.height, pass.stride);
        // The frame has at least one row (validated), so there is at least one band.
        let rows = h.div_ceil(stride);
        let parallel =
            self.threads > 1 && rows * pass.width.div_ceil(stride) >= PARALLEL_MIN_PIXELS;
        let n = if parallel { BANDS.min(rows) } else { 1 };
        self.chunks.resize_with(n, Mutex::default);
        let chunks = &self.chunks[..n];
        let range = |j: usize| (j * rows / n * stride)..((j + 1) * rows / n * stride).min(h);
        let next = AtomicUsize::new(0);
        let work = &|| {
            loop {
                let j = next.fetch_add(1, Ordering::Relaxed);
                if j >= n {
                    break;
                }
                let mut chunk = chunks[j].lock().unwrap_or_else(PoisonError::into_inner);
                pass.run(range(j), &mut chunk);
            }
        };
        if n == 1 {
            work();
        } else {
            thread::scope(|scope| {
                for _ in 1..self.threads {
                    // A helper that cannot be started leaves its share to the others.
                    if thread::Builder::new().spawn_scoped(scope, work).is_err() {
                        break;
                    }
                }
                work();
            });
        }
        self.chunks[..n].iter_mut().map(|c| &*c.get_mut().unwrap_or_else(PoisonError::into_inner))
    }
}
