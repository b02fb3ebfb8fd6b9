//! A one-slot mailbox between the rgbd subscriber and the node: a new frame
//! replaces one not yet taken (counted as dropped), so a slow core always works on the
//! newest frame and never builds a queue.

use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

/// Holds at most one value; offering a new one replaces the old.
#[derive(Debug, Default)]
pub struct LatestSlot<T> {
    slot: Mutex<Option<T>>,
    dropped: AtomicU64,
}

impl<T> LatestSlot<T> {
    pub fn new() -> Self {
        Self { slot: Mutex::new(None), dropped: AtomicU64::new(0) }
    }

    /// Stores `value`; returns `true` when the slot was empty (the taker must be woken),
    /// `false` when it replaced a value nobody took (that one counts as dropped).
    pub fn offer(&self, value: T) -> bool {
        let mut slot = self.slot.lock().unwrap_or_else(|p| p.into_inner());
        let replaced = slot.replace(value).is_some();
        if replaced {
            self.dropped.fetch_add(1, Ordering::Relaxed);
        }
        !replaced
    }

    /// Takes the newest value, if any.
    pub fn take(&self) -> Option<T> {
        self.slot.lock().unwrap_or_else(|p| p.into_inner()).take()
    }

    /// Values replaced before they were taken since the last call.
    pub fn take_dropped(&self) -> u64 {
        self.dropped.swap(0, Ordering::Relaxed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    #[test]
    fn keeps_the_newest_and_counts_the_rest() {
        let slot = LatestSlot::new();
        assert!(slot.offer(1));
        assert!(!slot.offer(2));
        assert!(!slot.offer(3));
        assert_eq!(slot.take(), Some(3));
        assert_eq!(slot.take(), None);
        assert_eq!(slot.take_dropped(), 2);
        assert_eq!(slot.take_dropped(), 0);
        assert!(slot.offer(4));
    }

    #[test]
    fn concurrent_offers_lose_nothing_uncounted() {
        let slot = Arc::new(LatestSlot::new());
        let writers: Vec<_> = (0..4)
            .map(|w| {
                let slot = slot.clone();
                std::thread::spawn(move || {
                    let mut wakeups = 0u64;
                    for i in 0..1000 {
                        wakeups += u64::from(slot.offer(w * 1000 + i));
                    }
                    wakeups
                })
            })
            .collect();
        let mut taken = 0u64;
        let mut done = false;
        while !done {
            done = writers.iter().all(|w| w.is_finished());
            taken += u64::from(slot.take().is_some());
        }
        taken += u64::from(slot.take().is_some());
        let wakeups: u64 = writers.into_iter().map(|w| w.join().unwrap()).sum();
        // Every offer was either taken or counted as dropped, and every taken value
        // was announced by exactly one wake-up.
        assert_eq!(taken + slot.take_dropped(), 4000);
        assert_eq!(wakeups, taken);
    }
}
