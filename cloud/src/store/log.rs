//! The durable report log: JSON lines in size-bounded segment files, written by one
//! thread with group commit (one `fsync` per batch), recovered on open by dropping a
//! torn final line, and indexed in memory by robot and time for queries.

use crate::metrics::Metrics;
use crate::store::LogRecord;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Write};
use std::os::unix::fs::FileExt;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::sync::{Arc, Mutex, RwLock};
use std::thread::JoinHandle;

/// When appended records are forced to disk.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FsyncPolicy {
    /// After every batch of appends (group commit).
    #[default]
    Batch,
    /// Never explicitly; the OS writes back when it likes.
    Never,
}

/// `[store]` settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StoreSettings {
    /// Folder of the segment files.
    pub dir: PathBuf,
    /// A segment is closed once it reaches this size.
    pub segment_bytes: u64,
    /// Oldest segments beyond this count are deleted.
    pub max_segments: usize,
    pub fsync: FsyncPolicy,
}

impl Default for StoreSettings {
    fn default() -> Self {
        Self {
            dir: PathBuf::from("lac-cloud-data/reports"),
            segment_bytes: 64 << 20,
            max_segments: 32,
            fsync: FsyncPolicy::Batch,
        }
    }
}

/// A report log failure.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("report log {path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("report log is closed")]
    Closed,
    #[error("report log write failed: {0}")]
    Write(String),
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> StoreError + '_ {
    move |source| StoreError::Io { path: path.to_path_buf(), source }
}

/// What recovery found when opening the log.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Recovery {
    pub segments: usize,
    pub records: usize,
    /// Complete lines that were not valid records (skipped).
    pub corrupt_lines: usize,
    /// Bytes of a torn final line removed from the last segment.
    pub truncated_bytes: u64,
}

/// Per-robot counts for listings.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobotSummary {
    pub robot_id: String,
    pub records: usize,
    pub failures: usize,
    pub last_time_unix_ms: u64,
    pub last_keyframe_seq: u64,
}

#[derive(Debug, Clone, Copy)]
struct Entry {
    time_unix_ms: u64,
    segment: u32,
    offset: u64,
    len: u32,
}

#[derive(Debug, Default)]
struct RobotIndex {
    entries: Vec<Entry>,
    failures: usize,
    latest: Option<LogRecord>,
    latest_report: Option<LogRecord>,
}

#[derive(Debug, Default)]
struct Index {
    robots: HashMap<String, RobotIndex>,
    segments: BTreeMap<u32, PathBuf>,
}

impl Index {
    fn add(&mut self, record: &LogRecord, entry: Entry) {
        let robot = self.robots.entry(record.robot_id.clone()).or_default();
        robot.entries.push(entry);
        if record.report.is_some() {
            robot.latest_report = Some(record.clone());
        } else {
            robot.failures += 1;
        }
        robot.latest = Some(record.clone());
    }

    fn forget_segment(&mut self, segment: u32) {
        self.segments.remove(&segment);
        for robot in self.robots.values_mut() {
            robot.entries.retain(|e| e.segment != segment);
        }
    }
}

enum Command {
    Append(Box<LogRecord>, Option<tokio::sync::oneshot::Sender<Result<(), String>>>),
    Flush(mpsc::SyncSender<Result<(), String>>),
}

/// Resolves once an appended record is written, synced (under [`FsyncPolicy::Batch`])
/// and visible to queries.
pub struct Commit(tokio::sync::oneshot::Receiver<Result<(), String>>);

impl Commit {
    pub async fn wait(self) -> Result<(), StoreError> {
        self.0.await.map_err(|_| StoreError::Closed)?.map_err(StoreError::Write)
    }

    pub fn wait_blocking(self) -> Result<(), StoreError> {
        self.0.blocking_recv().map_err(|_| StoreError::Closed)?.map_err(StoreError::Write)
    }
}

/// Handle to the log; cheap to share behind an `Arc`.
pub struct ReportLog {
    index: Arc<RwLock<Index>>,
    sender: Mutex<Option<mpsc::Sender<Command>>>,
    writer: Mutex<Option<JoinHandle<()>>>,
    recovery: Recovery,
}

fn segment_name(id: u32) -> String {
    format!("reports-{id:08}.jsonl")
}

fn segment_id(name: &str) -> Option<u32> {
    name.strip_prefix("reports-")?.strip_suffix(".jsonl")?.parse().ok()
}

fn sync_dir(dir: &Path) -> Result<(), StoreError> {
    File::open(dir).and_then(|d| d.sync_all()).map_err(io_error(dir))
}

/// Reads one segment into the index; returns the offset after the last complete line.
fn scan_segment(
    path: &Path,
    id: u32,
    index: &mut Index,
    recovery: &mut Recovery,
) -> Result<u64, StoreError> {
    let file = File::open(path).map_err(io_error(path))?;
    let mut reader = BufReader::new(file);
    let mut line = Vec::new();
    let mut offset = 0u64;
    loop {
        line.clear();
        let n = reader.read_until(b'\n', &mut line).map_err(io_error(path))?;
        if n == 0 || line.last() != Some(&b'\n') {
            return Ok(offset);
        }
        match serde_json::from_slice::<LogRecord>(&line[..n - 1]) {
            Ok(record) if record.is_well_formed() => {
                let entry = Entry {
                    time_unix_ms: record.time_unix_ms,
                    segment: id,
                    offset,
                    len: (n - 1) as u32,
                };
                index.add(&record, entry);
                recovery.records += 1;
            }
            _ => recovery.corrupt_lines += 1,
        }
        offset += n as u64;
    }
}

impl ReportLog {
    /// Opens (creating if needed) the log in `settings.dir`, recovering its index.
    pub fn open(settings: StoreSettings, metrics: Arc<Metrics>) -> Result<Self, StoreError> {
        let dir = settings.dir.clone();
        std::fs::create_dir_all(&dir).map_err(io_error(&dir))?;
        let mut ids: Vec<u32> = std::fs::read_dir(&dir)
            .map_err(io_error(&dir))?
            .filter_map(|e| e.ok())
            .filter_map(|e| e.file_name().to_str().and_then(segment_id))
            .collect();
        ids.sort_unstable();
        let mut index = Index::default();
        let mut recovery = Recovery { segments: ids.len(), ..Default::default() };
        let mut tail = None;
        for (i, &id) in ids.iter().enumerate() {
            let path = dir.join(segment_name(id));
            let good_end = scan_segment(&path, id, &mut index, &mut recovery)?;
            let len = std::fs::metadata(&path).map_err(io_error(&path))?.len();
            if i + 1 == ids.len() {
                if len > good_end {
                    // A torn final line: the append never completed, drop it.
                    let file =
                        OpenOptions::new().write(true).open(&path).map_err(io_error(&path))?;
                    file.set_len(good_end)
                        .and_then(|_| file.sync_all())
                        .map_err(io_error(&path))?;
                    recovery.truncated_bytes = len - good_end;
                    tracing::warn!(path = %path.display(), bytes = len - good_end, "report log: removed a torn final record");
                }
                tail = Some((id, good_end));
            }
            index.segments.insert(id, path);
        }
        if recovery.corrupt_lines > 0 {
            tracing::warn!(lines = recovery.corrupt_lines, "report log: skipped corrupt lines");
        }
        let (id, len) = match tail {
            Some((id, len)) if len < settings.segment_bytes => (id, len),
            Some((id, _)) => (id + 1, 0),
            None => (1, 0),
        };
        let path = dir.join(segment_name(id));
        let file =
            OpenOptions::new().create(true).append(true).open(&path).map_err(io_error(&path))?;
        sync_dir(&dir)?;
        index.segments.insert(id, path);
        let index = Arc::new(RwLock::new(index));
        let (sender, receiver) = mpsc::channel();
        let writer = Writer { settings, index: index.clone(), file, segment: id, len, metrics };
        let handle = std::thread::Builder::new()
            .name("report-log".into())
            .spawn(move || writer.run(receiver))
            .map_err(io_error(&dir))?;
        Ok(Self {
            index,
            sender: Mutex::new(Some(sender)),
            writer: Mutex::new(Some(handle)),
            recovery,
        })
    }

    /// What opening the log found.
    pub fn recovery(&self) -> Recovery {
        self.recovery
    }

    /// Queues a record for the writer, which commits batches as fast as the disk allows;
    /// the returned [`Commit`] resolves when this record is durable and queryable.
    pub fn append(&self, record: LogRecord) -> Result<Commit, StoreError> {
        let (done, commit) = tokio::sync::oneshot::channel();
        let sender = self.sender.lock().unwrap_or_else(|p| p.into_inner());
        sender
            .as_ref()
            .ok_or(StoreError::Closed)?
            .send(Command::Append(Box::new(record), Some(done)))
            .map_err(|_| StoreError::Closed)?;
        Ok(Commit(commit))
    }

    /// Waits until every record appended before this call is written (and synced,
    /// under [`FsyncPolicy::Batch`]). Blocking: call from a blocking context.
    pub fn flush(&self) -> Result<(), StoreError> {
        let (done, wait) = mpsc::sync_channel(1);
        {
            let sender = self.sender.lock().unwrap_or_else(|p| p.into_inner());
            sender
                .as_ref()
                .ok_or(StoreError::Closed)?
                .send(Command::Flush(done))
                .map_err(|_| StoreError::Closed)?;
        }
        wait.recv().map_err(|_| StoreError::Closed)?.map_err(StoreError::Write)
    }

    /// Flushes and stops the writer; later appends fail with [`StoreError::Closed`].
    pub fn close(&self) -> Result<(), StoreError> {
        let flushed = self.flush();
        self.sender.lock().unwrap_or_else(|p| p.into_inner()).take();
        if let Some(handle) = self.writer.lock().unwrap_or_else(|p| p.into_inner()).take() {
            let _ = handle.join();
        }
        flushed
    }

    /// Robots with at least one record.
    pub fn robots(&self) -> Vec<RobotSummary> {
        let index = self.index.read().unwrap_or_else(|p| p.into_inner());
        let mut robots: Vec<RobotSummary> = index
            .robots
            .iter()
            .filter_map(|(id, robot)| {
                let latest = robot.latest.as_ref()?;
                Some(RobotSummary {
                    robot_id: id.clone(),
                    records: robot.entries.len(),
                    failures: robot.failures,
                    last_time_unix_ms: latest.time_unix_ms,
                    last_keyframe_seq: latest.keyframe_seq,
                })
            })
            .collect();
        robots.sort_by(|a, b| a.robot_id.cmp(&b.robot_id));
        robots
    }

    /// The newest successful report of a robot.
    pub fn latest_report(&self, robot_id: &str) -> Option<LogRecord> {
        let index = self.index.read().unwrap_or_else(|p| p.into_inner());
        index.robots.get(robot_id)?.latest_report.clone()
    }

    /// The newest record (report or failure) of a robot.
    pub fn latest(&self, robot_id: &str) -> Option<LogRecord> {
        let index = self.index.read().unwrap_or_else(|p| p.into_inner());
        index.robots.get(robot_id)?.latest.clone()
    }

    /// The newest `limit` records of a robot finished at or after `since_unix_ms`, oldest first.
    pub fn query(
        &self,
        robot_id: &str,
        since_unix_ms: u64,
        limit: usize,
    ) -> Result<Vec<LogRecord>, StoreError> {
        let (picked, paths) = {
            let index = self.index.read().unwrap_or_else(|p| p.into_inner());
            let Some(robot) = index.robots.get(robot_id) else { return Ok(Vec::new()) };
            let mut picked: Vec<Entry> = robot
                .entries
                .iter()
                .rev()
                .filter(|e| e.time_unix_ms >= since_unix_ms)
                .take(limit)
                .copied()
                .collect();
            picked.reverse();
            (picked, index.segments.clone())
        };
        let mut files: HashMap<u32, File> = HashMap::new();
        let mut records = Vec::with_capacity(picked.len());
        for entry in picked {
            let Some(path) = paths.get(&entry.segment) else { continue };
            let file = match files.entry(entry.segment) {
                std::collections::hash_map::Entry::Occupied(open) => open.into_mut(),
                std::collections::hash_map::Entry::Vacant(slot) => match File::open(path) {
                    Ok(file) => slot.insert(file),
                    // Deleted by retention meanwhile.
                    Err(e) if e.kind() == std::io::ErrorKind::NotFound => continue,
                    Err(e) => return Err(StoreError::Io { path: path.clone(), source: e }),
                },
            };
            let mut buf = vec![0u8; entry.len as usize];
            file.read_exact_at(&mut buf, entry.offset).map_err(io_error(path))?;
            match serde_json::from_slice::<LogRecord>(&buf) {
                Ok(record) => records.push(record),
                Err(e) => {
                    tracing::warn!(path = %path.display(), offset = entry.offset, error = %e, "report log: unreadable record")
                }
            }
        }
        Ok(records)
    }
}

impl Drop for ReportLog {
    fn drop(&mut self) {
        let _ = self.close();
    }
}

struct Writer {
    settings: StoreSettings,
    index: Arc<RwLock<Index>>,
    file: File,
    segment: u32,
    len: u64,
    metrics: Arc<Metrics>,
}

impl Writer {
    fn run(mut self, receiver: mpsc::Receiver<Command>) {
        while let Ok(first) = receiver.recv() {
            let mut batch = vec![first];
            while batch.len() < 4096 {
                match receiver.try_recv() {
                    Ok(command) => batch.push(command),
                    Err(_) => break,
                }
            }
            let mut waiters = Vec::new();
            let mut commits = Vec::new();
            let mut result = Ok(());
            let mut appended = Vec::new();
            for command in batch {
                match command {
                    Command::Append(record, done) => match self.write(&record) {
                        Ok(entry) => {
                            appended.push((*record, entry));
                            commits.extend(done);
                        }
                        Err(e) => {
                            self.metrics.store_errors.inc();
                            tracing::error!(error = %e, "report log: append failed");
                            if let Some(done) = done {
                                let _ = done.send(Err(e.to_string()));
                            }
                            result = Err(e.to_string());
                        }
                    },
                    Command::Flush(waiter) => waiters.push(waiter),
                }
            }
            if self.settings.fsync == FsyncPolicy::Batch
                && !appended.is_empty()
                && let Err(e) = self.file.sync_data()
            {
                self.metrics.store_errors.inc();
                tracing::error!(error = %e, "report log: fsync failed");
                result = Err(e.to_string());
            }
            {
                let mut index = self.index.write().unwrap_or_else(|p| p.into_inner());
                for (record, entry) in &appended {
                    index.add(record, *entry);
                }
            }
            self.metrics.stored.inc_by(appended.len() as u64);
            for done in commits {
                let _ = done.send(result.clone());
            }
            for waiter in waiters {
                let _ = waiter.send(result.clone());
            }
        }
    }

    fn write(&mut self, record: &LogRecord) -> Result<Entry, StoreError> {
        let mut line = serde_json::to_vec(record).map_err(|e| StoreError::Write(e.to_string()))?;
        line.push(b'\n');
        if self.len > 0 && self.len + line.len() as u64 > self.settings.segment_bytes {
            self.rotate()?;
        }
        let path = self.settings.dir.join(segment_name(self.segment));
        if let Err(e) = self.file.write_all(&line) {
            // Cut a partial line off so the next record starts on a clean line.
            let _ = self.file.set_len(self.len);
            return Err(StoreError::Io { path, source: e });
        }
        let entry = Entry {
            time_unix_ms: record.time_unix_ms,
            segment: self.segment,
            offset: self.len,
            len: (line.len() - 1) as u32,
        };
        self.len += line.len() as u64;
        Ok(entry)
    }

    fn rotate(&mut self) -> Result<(), StoreError> {
        let dir = self.settings.dir.clone();
        if self.settings.fsync == FsyncPolicy::Batch {
            self.file.sync_data().map_err(io_error(&dir))?;
        }
        let next = self.segment + 1;
        let path = dir.join(segment_name(next));
        self.file =
            OpenOptions::new().create(true).append(true).open(&path).map_err(io_error(&path))?;
        sync_dir(&dir)?;
        self.segment = next;
        self.len = 0;
        let mut index = self.index.write().unwrap_or_else(|p| p.into_inner());
        index.segments.insert(next, path);
        while index.segments.len() > self.settings.max_segments.max(1) {
            let Some((&oldest, path)) = index.segments.iter().next() else { break };
            let path = path.clone();
            index.forget_segment(oldest);
            if let Err(e) = std::fs::remove_file(&path) {
                tracing::warn!(path = %path.display(), error = %e, "report log: cannot delete old segment");
            }
        }
        Ok(())
    }
}
