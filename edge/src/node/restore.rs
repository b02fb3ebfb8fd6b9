//! Restoring the map from the snapshot found at start: a usable one becomes the core's
//! memory; an unusable one is counted (`snapshot_rejected`) and the edge starts empty.

use crate::core::{Counter, EdgeCore};
use crate::map::MapSnapshot;

/// What the shell found in the snapshot file.
#[derive(Debug)]
pub enum StoredSnapshot {
    Absent,
    Loaded(Box<MapSnapshot>),
    /// The file could not be read or decoded (the shell has moved it aside).
    Unreadable(String),
}

/// What became of it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RestoreOutcome {
    Absent,
    Restored {
        hazard_cells: usize,
    },
    /// Not restored; `set_aside` when the file still has to be moved out of the way.
    Rejected {
        reason: String,
        set_aside: bool,
    },
}

/// Applies `stored` to `core`.
pub fn restore_stored(core: &mut EdgeCore, stored: StoredSnapshot) -> RestoreOutcome {
    let outcome = match stored {
        StoredSnapshot::Absent => return RestoreOutcome::Absent,
        StoredSnapshot::Loaded(snapshot) => {
            let hazard_cells = snapshot.hazard_accepted.iter().filter(|&&a| a).count();
            match core.restore_snapshot(*snapshot) {
                Ok(()) => return RestoreOutcome::Restored { hazard_cells },
                Err(e) => RestoreOutcome::Rejected { reason: e.to_string(), set_aside: true },
            }
        }
        StoredSnapshot::Unreadable(reason) => RestoreOutcome::Rejected { reason, set_aside: false },
    };
    core.count(Counter::SnapshotRejected);
    outcome
}
