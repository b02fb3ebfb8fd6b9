//! Mutex locking for the serve threads: a holder that panicked leaves its data usable,
//! so one failed thread does not take the status and recording down with it.

use std::sync::{Mutex, MutexGuard};

/// Locks a mutex, carrying on with the data if a holder panicked.
pub fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}
