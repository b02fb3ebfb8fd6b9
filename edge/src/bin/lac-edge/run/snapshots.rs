//! Map snapshots on a background thread: periodic ones are skipped while a write is
//! still running, the final one waits for its turn; writes happen in the order they were
//! handed over, so an older snapshot never replaces a newer one. Restores at start.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, SyncSender, TrySendError};
use std::thread::JoinHandle;
use std::time::Instant;

use lac_edge::map::MapSnapshot;
use lac_edge::node::{SnapshotWrite, StoredSnapshot};
use tracing::{error, info, warn};

/// The writer thread and its one-deep queue.
pub struct SnapshotWriter {
    tx: Option<SyncSender<MapSnapshot>>,
    thread: Option<JoinHandle<()>>,
}

impl SnapshotWriter {
    /// Starts the writer; `report` gets every write's outcome.
    pub fn start(
        path: PathBuf,
        report: impl Fn(SnapshotWrite) + Send + 'static,
    ) -> std::io::Result<Self> {
        let (tx, rx) = mpsc::sync_channel::<MapSnapshot>(1);
        let thread =
            std::thread::Builder::new().name("lac-edge-snapshot".into()).spawn(move || {
                for snapshot in rx {
                    let started = Instant::now();
                    let error = snapshot.write_atomic(&path).err().map(|e| e.to_string());
                    if let Some(e) = &error {
                        error!(path = %path.display(), error = %e, "map snapshot failed");
                    }
                    report(SnapshotWrite { duration: started.elapsed(), error });
                }
            })?;
        Ok(Self { tx: Some(tx), thread: Some(thread) })
    }

    /// Hands over a periodic snapshot; `false` when the previous one is still being
    /// written (this one is skipped).
    pub fn offer(&self, snapshot: MapSnapshot) -> bool {
        let Some(tx) = self.tx.as_ref() else { return false };
        match tx.try_send(snapshot) {
            Ok(()) => true,
            Err(TrySendError::Full(_) | TrySendError::Disconnected(_)) => false,
        }
    }

    /// Writes `last` (if any) after everything queued, and waits until it is on disk.
    pub fn finish(mut self, last: Option<MapSnapshot>) {
        if let (Some(tx), Some(snapshot)) = (self.tx.as_ref(), last)
            && tx.send(snapshot).is_err()
        {
            warn!("snapshot writer stopped before the final snapshot");
        }
        self.tx = None;
        if let Some(thread) = self.thread.take()
            && thread.join().is_err()
        {
            error!("snapshot writer panicked");
        }
    }
}

impl Drop for SnapshotWriter {
    fn drop(&mut self) {
        self.tx = None;
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// Reads the snapshot at `path` if there is one; an unreadable file is moved aside (so
/// the next snapshot does not overwrite the evidence), and where it went is returned.
pub fn read_existing(path: &Path) -> (StoredSnapshot, Option<PathBuf>) {
    if !path.exists() {
        return (StoredSnapshot::Absent, None);
    }
    match MapSnapshot::read(path) {
        Ok(snapshot) => {
            info!(path = %path.display(), cells = snapshot.geometry.len(), "map snapshot read");
            (StoredSnapshot::Loaded(Box::new(snapshot)), None)
        }
        Err(e) => (StoredSnapshot::Unreadable(e.to_string()), set_aside(path)),
    }
}

/// Moves an unusable snapshot out of the way (`<name>.rejected`); where it went.
pub fn set_aside(path: &Path) -> Option<PathBuf> {
    let mut target = path.as_os_str().to_owned();
    target.push(".rejected");
    let target = PathBuf::from(target);
    match std::fs::rename(path, &target) {
        Ok(()) => Some(target),
        Err(e) => {
            warn!(path = %path.display(), error = %e, "cannot move the rejected snapshot aside");
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lac_edge::map::GridGeometry;
    use std::sync::{Arc, Mutex};

    fn snapshot(marker: u8) -> MapSnapshot {
        let geometry =
            GridGeometry { width: 4, height: 3, resolution: 0.1, origin_x: 0.0, origin_y: 0.0 };
        MapSnapshot {
            geometry,
            labels: vec!["door".into()],
            hazard_level: vec![marker; 12],
            hazard_label: vec![0; 12],
            hazard_accepted: vec![true; 12],
            obstacle_log_odds: vec![0.0; 12],
            obstacle_observed: vec![false; 12],
            events: vec![],
            remembered: vec![],
        }
    }

    #[test]
    fn final_snapshot_lands_last_and_reads_back() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sub/map.snap");
        let results = Arc::new(Mutex::new(Vec::new()));
        let sink = results.clone();
        let writer =
            SnapshotWriter::start(path.clone(), move |r| sink.lock().unwrap().push(r)).unwrap();
        let mut offered = 0;
        for marker in [1, 2] {
            offered += usize::from(writer.offer(snapshot(marker)));
        }
        writer.finish(Some(snapshot(3)));
        let results = results.lock().unwrap();
        assert_eq!(results.len(), offered + 1);
        assert!(results.iter().all(|r| r.error.is_none()));
        match read_existing(&path) {
            (StoredSnapshot::Loaded(s), None) => assert_eq!(*s, snapshot(3)),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn absent_and_corrupt_files() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("map.snap");
        assert!(matches!(read_existing(&path), (StoredSnapshot::Absent, None)));
        std::fs::write(&path, b"LACMAP01 not postcard").unwrap();
        match read_existing(&path) {
            (StoredSnapshot::Unreadable(reason), moved_to) => {
                assert!(reason.contains("map.snap"), "{reason}");
                let moved = moved_to.unwrap();
                assert!(moved.ends_with("map.snap.rejected"));
                assert!(moved.exists() && !path.exists());
            }
            other => panic!("{other:?}"),
        }
    }
}
