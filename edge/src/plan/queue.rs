//! The D* Lite priority queue: a binary min-heap of two-part keys with lazy deletion.
//! Each vertex carries a stamp; an update pushes a fresh entry and stale ones are skipped
//! when they reach the top, and the heap is compacted when stale entries dominate.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// A D* Lite key `[min(g, rhs) + h + k_m, min(g, rhs)]`, compared lexicographically.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Key(pub f64, pub f64);

impl Key {
    pub const INFINITE: Key = Key(f64::INFINITY, f64::INFINITY);

    /// Lexicographic order. Keys are never NaN (sums of finite costs, or infinite), so
    /// plain float comparisons order them totally and cost less than `total_cmp`.
    #[inline]
    fn order(&self, other: &Key) -> Ordering {
        if self.0 < other.0 {
            Ordering::Less
        } else if self.0 > other.0 {
            Ordering::Greater
        } else if self.1 < other.1 {
            Ordering::Less
        } else if self.1 > other.1 {
            Ordering::Greater
        } else {
            Ordering::Equal
        }
    }

    #[inline]
    pub fn less_than(&self, other: &Key) -> bool {
        self.0 < other.0 || (self.0 == other.0 && self.1 < other.1)
    }
}

#[derive(Debug, Clone, Copy)]
struct Entry {
    key: Key,
    vertex: u32,
    stamp: u32,
}

impl PartialEq for Entry {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Entry {}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Entry {
    /// Reversed so that `BinaryHeap` (a max-heap) pops the smallest key first.
    fn cmp(&self, other: &Self) -> Ordering {
        other.key.order(&self.key).then_with(|| other.vertex.cmp(&self.vertex))
    }
}

/// Min-priority queue over vertices `0..n` with insert, update (either direction), remove
/// and membership in O(log n) amortised.
#[derive(Debug, Clone)]
pub(crate) struct KeyQueue {
    heap: BinaryHeap<Entry>,
    /// Stamp of the live entry of each vertex.
    stamp: Vec<u32>,
    queued: Vec<bool>,
    live: usize,
}

impl KeyQueue {
    pub fn new(vertices: usize) -> Self {
        Self {
            heap: BinaryHeap::new(),
            stamp: vec![0; vertices],
            queued: vec![false; vertices],
            live: 0,
        }
    }

    pub fn clear(&mut self) {
        self.heap.clear();
        self.stamp.fill(0);
        self.queued.fill(false);
        self.live = 0;
    }

    pub fn len(&self) -> usize {
        self.live
    }

    /// Inserts `vertex` with `key`, or changes its key when it is already queued.
    pub fn push_or_update(&mut self, vertex: usize, key: Key) {
        let stamp = self.stamp[vertex].wrapping_add(1);
        self.stamp[vertex] = stamp;
        if !self.queued[vertex] {
            self.queued[vertex] = true;
            self.live += 1;
        }
        self.heap.push(Entry { key, vertex: vertex as u32, stamp });
        self.maybe_compact();
    }

    pub fn remove(&mut self, vertex: usize) {
        if self.queued[vertex] {
            self.queued[vertex] = false;
            self.stamp[vertex] = self.stamp[vertex].wrapping_add(1);
            self.live -= 1;
        }
    }

    /// The smallest live key and its vertex, dropping stale entries on the way.
    pub fn top(&mut self) -> Option<(Key, usize)> {
        while let Some(top) = self.heap.peek() {
            let v = top.vertex as usize;
            if self.queued[v] && self.stamp[v] == top.stamp {
                return Some((top.key, v));
            }
            self.heap.pop();
        }
        None
    }

    /// Moves every live entry to the vertex `map` gives it, dropping those it maps to
    /// `None` (used when the grid under the queue is translated). Keys are kept.
    pub fn remap(&mut self, map: impl Fn(usize) -> Option<usize>) {
        let entries = std::mem::take(&mut self.heap).into_vec();
        let live: Vec<(Key, usize)> = entries
            .iter()
            .filter(|e| self.is_live(e))
            .filter_map(|e| map(e.vertex as usize).map(|v| (e.key, v)))
            .collect();
        self.clear();
        let mut heap = entries;
        heap.clear();
        for (key, v) in live {
            self.queued[v] = true;
            self.live += 1;
            heap.push(Entry { key, vertex: v as u32, stamp: self.stamp[v] });
        }
        self.heap = BinaryHeap::from(heap);
    }

    fn is_live(&self, e: &Entry) -> bool {
        let v = e.vertex as usize;
        self.queued[v] && self.stamp[v] == e.stamp
    }

    /// Drops stale entries once they outnumber live ones by far, so memory stays
    /// proportional to the queue's real size.
    fn maybe_compact(&mut self) {
        if self.heap.len() > 1024 && self.heap.len() > 4 * self.live {
            let mut entries = std::mem::take(&mut self.heap).into_vec();
            entries.retain(|e| self.is_live(e));
            self.heap = BinaryHeap::from(entries);
        }
    }
}
