//! The D* Lite priority queue: an indexed 4-ary min-heap of two-part keys. Each vertex
//! knows its slot in the heap, so a key change moves its entry in place and removal is
//! real; equal keys go to the smaller vertex first, so the order is total and deterministic.

/// A D* Lite key `[min(g, rhs) + h + k_m, min(g, rhs)]`, compared lexicographically.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Key(pub f64, pub f64);

impl Key {
    pub const INFINITE: Key = Key(f64::INFINITY, f64::INFINITY);

    /// Lexicographic `<`. Keys are never NaN (sums of finite costs, or infinite), so plain
    /// float comparisons order them totally and cost less than `total_cmp`.
    #[inline]
    pub fn less_than(&self, other: &Key) -> bool {
        self.0 < other.0 || (self.0 == other.0 && self.1 < other.1)
    }
}

#[derive(Debug, Clone, Copy)]
struct Entry {
    key: Key,
    vertex: u32,
}

impl Entry {
    /// The heap order: the key, then the vertex index. The only branch is on a tie of the
    /// first parts, which is rare and so predicted; which way siblings compare (often
    /// unpredictable) is a flag from the same comparison, not a branch.
    #[inline(always)]
    fn before(&self, other: &Entry) -> bool {
        let (a, b) = (&self.key, &other.key);
        if a.0 != b.0 {
            a.0 < b.0
        } else {
            (a.1 < b.1) | ((a.1 == b.1) & (self.vertex < other.vertex))
        }
    }
}

/// Children per heap node: a shallower tree than a binary heap, whose four children of a
/// node share one or two cache lines.
const ARITY: usize = 4;
/// Slot of a vertex that is not queued.
const ABSENT: u32 = u32::MAX;

/// Min-priority queue over vertices `0..n` with insert, key change (either direction),
/// removal and top in O(log n); membership in O(1).
#[derive(Debug, Clone)]
pub(crate) struct KeyQueue {
    heap: Vec<Entry>,
    /// Heap slot of each vertex, [`ABSENT`] when it is not queued.
    slot: Vec<u32>,
}

impl KeyQueue {
    pub fn new(vertices: usize) -> Self {
        Self { heap: Vec::new(), slot: vec![ABSENT; vertices] }
    }

    /// Empties the queue in time proportional to its length.
    pub fn clear(&mut self) {
        for e in &self.heap {
            self.slot[e.vertex as usize] = ABSENT;
        }
        self.heap.clear();
    }

    pub fn len(&self) -> usize {
        self.heap.len()
    }

    /// Whether `vertex` is queued.
    #[cfg(test)]
    pub fn contains(&self, vertex: usize) -> bool {
        self.slot[vertex] != ABSENT
    }

    /// Inserts `vertex` with `key`, or changes its key when it is already queued.
    #[inline]
    pub fn push_or_update(&mut self, vertex: usize, key: Key) {
        let entry = Entry { key, vertex: vertex as u32 };
        let slot = self.slot[vertex];
        if slot == ABSENT {
            let i = self.heap.len();
            self.heap.push(entry);
            self.sift_up(i, entry);
        } else {
            let i = slot as usize;
            if entry.before(&self.heap[i]) {
                self.sift_up(i, entry);
            } else {
                self.sift_down(i, entry);
            }
        }
    }

    /// Takes `vertex` out of the queue when it is queued.
    #[inline]
    pub fn remove(&mut self, vertex: usize) {
        let slot = self.slot[vertex];
        if slot != ABSENT {
            self.remove_at(slot as usize);
        }
    }

    /// Takes the smallest entry out of the queue. The hole at the top moves down along the
    /// smaller children to a leaf, where the last entry fills it and sifts up (it is
    /// usually among the largest, so this saves a comparison per level).
    #[inline]
    pub fn pop(&mut self) -> Option<(Key, usize)> {
        let top = self.top()?;
        self.slot[top.1] = ABSENT;
        let Some(last) = self.heap.pop() else { return Some(top) };
        let n = self.heap.len();
        if n == 0 {
            return Some(top);
        }
        let mut i = 0;
        loop {
            let first = ARITY * i + 1;
            if first >= n {
                break;
            }
            let best = self.smallest_child(first, n);
            let b = self.heap[best];
            self.heap[i] = b;
            self.slot[b.vertex as usize] = i as u32;
            i = best;
        }
        self.sift_up(i, last);
        Some(top)
    }

    /// The smallest key and its vertex.
    #[inline]
    pub fn top(&self) -> Option<(Key, usize)> {
        self.heap.first().map(|e| (e.key, e.vertex as usize))
    }

    /// Moves every entry to the vertex `map` gives it, dropping those it maps to `None`
    /// (used when the grid under the queue is translated; `map` must be injective). Keys
    /// are kept.
    pub fn remap(&mut self, map: impl Fn(usize) -> Option<usize>) {
        let mut entries = std::mem::take(&mut self.heap);
        for e in &entries {
            self.slot[e.vertex as usize] = ABSENT;
        }
        entries.retain_mut(|e| match map(e.vertex as usize) {
            Some(v) => {
                e.vertex = v as u32;
                true
            }
            None => false,
        });
        self.heap = entries;
        self.heapify();
    }

    /// Gives every entry the key `key` names for its vertex and restores the heap order.
    pub fn rekey(&mut self, key: impl Fn(usize) -> Key) {
        for e in &mut self.heap {
            e.key = key(e.vertex as usize);
        }
        self.heapify();
    }

    /// Floyd's heap construction over the entries as they lie: every inner node sifted
    /// down, the last first; then every slot recorded.
    fn heapify(&mut self) {
        let n = self.heap.len();
        for i in (0..n.div_ceil(ARITY)).rev() {
            let entry = self.heap[i];
            self.sift_down(i, entry);
        }
        for (i, e) in self.heap.iter().enumerate() {
            self.slot[e.vertex as usize] = i as u32;
        }
    }

    fn remove_at(&mut self, i: usize) {
        let removed = self.heap[i].vertex as usize;
        self.slot[removed] = ABSENT;
        let Some(last) = self.heap.pop() else { return };
        if i < self.heap.len() {
            if last.before(&self.heap[i]) {
                self.sift_up(i, last);
            } else {
                self.sift_down(i, last);
            }
        }
    }

    /// The slot of the smallest of the children from `first` on, in a heap of `n` entries.
    #[inline(always)]
    fn smallest_child(&self, first: usize, n: usize) -> usize {
        if first + ARITY <= n {
            // A full family: a tournament of two pairs, selected without branches.
            let h = &self.heap[first..first + ARITY];
            let a = if h[1].before(&h[0]) { 1 } else { 0 };
            let b = if h[3].before(&h[2]) { 3 } else { 2 };
            first + if h[b].before(&h[a]) { b } else { a }
        } else {
            let mut best = first;
            for c in first + 1..n {
                if self.heap[c].before(&self.heap[best]) {
                    best = c;
                }
            }
            best
        }
    }

    /// Places `entry` at slot `i` or above, moving larger parents down.
    #[inline]
    fn sift_up(&mut self, mut i: usize, entry: Entry) {
        while i > 0 {
            let parent = (i - 1) / ARITY;
            let p = self.heap[parent];
            if !entry.before(&p) {
                break;
            }
            self.heap[i] = p;
            self.slot[p.vertex as usize] = i as u32;
            i = parent;
        }
        self.heap[i] = entry;
        self.slot[entry.vertex as usize] = i as u32;
    }

    /// Places `entry` at slot `i` or below, moving smaller children up.
    #[inline]
    fn sift_down(&mut self, mut i: usize, entry: Entry) {
        let n = self.heap.len();
        loop {
            let first = ARITY * i + 1;
            if first >= n {
                break;
            }
            let best = self.smallest_child(first, n);
            let b = self.heap[best];
            if !b.before(&entry) {
                break;
            }
            self.heap[i] = b;
            self.slot[b.vertex as usize] = i as u32;
            i = best;
        }
        self.heap[i] = entry;
        self.slot[entry.vertex as usize] = i as u32;
    }
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;

    /// The reference: each vertex's key or `None`, the top found by a full scan.
    fn reference_top(keys: &[Option<Key>]) -> Option<(Key, usize)> {
        let mut best: Option<(Key, usize)> = None;
        for (v, k) in keys.iter().enumerate() {
            let Some(k) = *k else { continue };
            let better = match best {
                None => true,
                Some((b, _)) => k.0 < b.0 || (k.0 == b.0 && k.1 < b.1),
            };
            if better {
                best = Some((k, v));
            }
        }
        best
    }

    #[derive(Debug, Clone)]
    enum Op {
        Push(usize, Key),
        Remove(usize),
        Pop,
        Clear,
        /// Translate vertices on a ring of `n` by an offset, dropping those past the end.
        Shift(usize),
    }

    fn op(n: usize) -> impl Strategy<Value = Op> {
        // Few distinct key values, so ties (in one or both parts) are common.
        let key = (0u8..6, 0u8..4).prop_map(|(a, b)| {
            let a = if a == 5 { f64::INFINITY } else { f64::from(a) };
            Key(a, f64::from(b))
        });
        prop_oneof![
            6 => (0..n, key).prop_map(|(v, k)| Op::Push(v, k)),
            2 => (0..n).prop_map(Op::Remove),
            2 => Just(Op::Pop),
            1 => (0..n).prop_map(Op::Shift),
            1 => Just(Op::Clear),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

        #[test]
        fn matches_a_scanned_reference(
            (n, ops) in (1usize..40).prop_flat_map(|n| (Just(n), prop::collection::vec(op(n), 0..300)))
        ) {
            let mut queue = KeyQueue::new(n);
            let mut keys: Vec<Option<Key>> = vec![None; n];
            for op in ops {
                match op {
                    Op::Push(v, k) => {
                        queue.push_or_update(v, k);
                        keys[v] = Some(k);
                    }
                    Op::Remove(v) => {
                        queue.remove(v);
                        keys[v] = None;
                    }
                    Op::Pop => {
                        let expected = reference_top(&keys);
                        prop_assert_eq!(queue.pop(), expected);
                        if let Some((_, v)) = expected {
                            keys[v] = None;
                        }
                    }
                    Op::Clear => {
                        queue.clear();
                        keys.fill(None);
                    }
                    Op::Shift(by) => {
                        queue.remap(|v| (v + by < n).then_some(v + by));
                        let mut moved = vec![None; n];
                        for (v, k) in keys.iter().enumerate() {
                            if v + by < n {
                                moved[v + by] = *k;
                            }
                        }
                        keys = moved;
                    }
                }
                prop_assert_eq!(queue.top(), reference_top(&keys));
                prop_assert_eq!(queue.len(), keys.iter().flatten().count());
                for (i, e) in queue.heap.iter().enumerate() {
                    prop_assert_eq!(queue.slot[e.vertex as usize] as usize, i);
                    prop_assert_eq!(Some(e.key), keys[e.vertex as usize]);
                }
            }
            // Draining gives every key in order.
            let mut drained = Vec::new();
            while let Some((k, v)) = queue.pop() {
                drained.push((k, v));
            }
            let mut expected: Vec<(Key, usize)> =
                keys.iter().enumerate().filter_map(|(v, k)| k.map(|k| (k, v))).collect();
            expected.sort_by(|a, b| {
                a.0.0.total_cmp(&b.0.0).then(a.0.1.total_cmp(&b.0.1)).then(a.1.cmp(&b.1))
            });
            prop_assert_eq!(drained, expected);
        }
    }
}
