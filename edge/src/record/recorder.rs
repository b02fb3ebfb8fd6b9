//! The frame loop's side of the recorder: it only moves owned data into a bounded
//! channel; a writer thread encodes and writes. A full queue drops the event and counts
//! it (real-time loops) or waits (virtual-time loops such as `lac-sim run`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, SyncSender, TrySendError};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use lac_shared::{CostMapMsg, EdgeStatus, Pose2, VelocityCommand};
use serde::Serialize;

use super::error::RecordError;
use super::events::{Backpressure, RecordEvent, RecordSetup, RecorderConfig, RobotSideSetup};
use super::map_sample::MapSample;
use super::writer::{RecordWriter, WriterCounts};
use crate::core::FrameOutput;
use crate::core::replay_input::ReplayInput;
use crate::map::CostMapEngine;

/// What a finished recording holds.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct RecordSummary {
    pub path: PathBuf,
    /// Messages written per channel.
    pub messages: BTreeMap<String, u64>,
    /// Events dropped because the queue was full, by kind (`input_frame`, `output`, ...).
    /// Any dropped input makes the `/lac/edge_input` replay inexact.
    pub dropped: BTreeMap<String, u64>,
    /// Messages that could not be encoded (e.g. a bad JPEG), skipped.
    pub encode_errors: u64,
}

impl RecordSummary {
    /// Whether every core input reached the file.
    pub fn inputs_complete(&self) -> bool {
        !self.dropped.keys().any(|k| k.starts_with("input"))
    }
}

/// A running recording.
pub struct Recorder {
    path: PathBuf,
    tx: Option<SyncSender<RecordEvent>>,
    worker: Option<JoinHandle<Result<WriterCounts, RecordError>>>,
    backpressure: Backpressure,
    map_period_s: f64,
    next_map_at: f64,
    dropped: Arc<Mutex<BTreeMap<String, u64>>>,
}

impl Recorder {
    /// Creates `path` and starts the writer thread; the set-up is written first.
    pub fn create(
        path: impl AsRef<Path>,
        setup: RecordSetup,
        config: RecorderConfig,
    ) -> Result<Self, RecordError> {
        let path = path.as_ref().to_path_buf();
        let writer = RecordWriter::create(&path, &setup, &config)?;
        Self::start(path, writer, config)
    }

    /// Creates `path` for a recording of the robot's side of a run (no edge core here:
    /// no config or initial map attached) and starts the writer thread.
    pub fn create_robot_side(
        path: impl AsRef<Path>,
        setup: RobotSideSetup,
        config: RecorderConfig,
    ) -> Result<Self, RecordError> {
        let path = path.as_ref().to_path_buf();
        let writer = RecordWriter::create_robot_side(&path, &setup, &config)?;
        Self::start(path, writer, config)
    }

    fn start(
        path: PathBuf,
        writer: RecordWriter,
        config: RecorderConfig,
    ) -> Result<Self, RecordError> {
        let (tx, rx) = mpsc::sync_channel::<RecordEvent>(config.queue_capacity.max(1));
        let dropped = Arc::new(Mutex::new(BTreeMap::new()));
        let writer_dropped = Arc::clone(&dropped);
        let worker = std::thread::Builder::new()
            .name("lac-recorder".to_owned())
            .spawn(move || writer.run(rx, &writer_dropped))
            .map_err(RecordError::Spawn)?;
        Ok(Self {
            path,
            tx: Some(tx),
            worker: Some(worker),
            backpressure: config.backpressure,
            map_period_s: config.map_period_s.max(0.0),
            next_map_at: f64::NEG_INFINITY,
            dropped,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    fn send(&mut self, event: RecordEvent) {
        let Some(tx) = &self.tx else { return };
        let kind = event.kind();
        let sent = match self.backpressure {
            Backpressure::Block => tx.send(event).is_ok(),
            Backpressure::Drop => match tx.try_send(event) {
                Ok(()) => true,
                Err(TrySendError::Full(_)) => false,
                // The writer stopped (an I/O error); finish() reports why.
                Err(TrySendError::Disconnected(_)) => false,
            },
        };
        if !sent && let Ok(mut dropped) = self.dropped.lock() {
            *dropped.entry(kind.to_owned()).or_default() += 1;
        }
    }

    /// An input the core received (call in the order the core receives them).
    pub fn input(&mut self, input: ReplayInput) {
        self.send(RecordEvent::Input(input));
    }

    /// What `on_frame` returned at `t`.
    pub fn output(&mut self, t: f64, output: FrameOutput) {
        self.send(RecordEvent::Output { t, output: Box::new(output) });
    }

    /// A velocity command the robot received at `t`.
    pub fn command(&mut self, t: f64, cmd: VelocityCommand) {
        self.send(RecordEvent::Command { t, cmd });
    }

    /// A cost map the robot received from an edge at `t`.
    pub fn observed_costmap(&mut self, t: f64, map: CostMapMsg) {
        self.send(RecordEvent::ObservedCostmap { t, map: Box::new(map) });
    }

    /// A planar pose on `topic` at `t`.
    pub fn pose(&mut self, topic: &'static str, t: f64, pose: Pose2) {
        self.send(RecordEvent::Pose { topic, t, pose });
    }

    /// JSON text on `topic` at `t`.
    pub fn json(&mut self, topic: &'static str, t: f64, value: serde_json::Value) {
        self.send(RecordEvent::Json { topic, t, value });
    }

    /// Events dropped so far because the queue was full, by kind.
    pub fn dropped(&self) -> BTreeMap<String, u64> {
        self.dropped.lock().map(|d| d.clone()).unwrap_or_default()
    }

    /// Whether the map channels are due at `t`.
    pub fn map_due(&self, t: f64) -> bool {
        t >= self.next_map_at
    }

    /// Records the map and status if they are due at `t`: the copy happens only then.
    pub fn maybe_map(&mut self, engine: Option<&CostMapEngine>, status: EdgeStatus, t: f64) {
        if !self.map_due(t) {
            return;
        }
        self.force_map(engine, status, t);
    }

    /// Records the map and status now (e.g. the final map at the end of a run).
    pub fn force_map(&mut self, engine: Option<&CostMapEngine>, status: EdgeStatus, t: f64) {
        self.next_map_at = t + self.map_period_s;
        if let Some(engine) = engine {
            self.send(RecordEvent::Map(Box::new(MapSample::capture(engine, t))));
        }
        self.send(RecordEvent::Status { t, status: Box::new(status) });
    }

    /// Flushes and closes the file (summary and index written) and says what it holds.
    pub fn finish(mut self) -> Result<RecordSummary, RecordError> {
        self.stop()
    }

    fn stop(&mut self) -> Result<RecordSummary, RecordError> {
        drop(self.tx.take());
        let Some(worker) = self.worker.take() else {
            return Ok(RecordSummary { path: self.path.clone(), ..RecordSummary::default() });
        };
        let counts =
            worker.join().map_err(|_| RecordError::WriterPanicked(self.path.clone()))??;
        Ok(RecordSummary {
            path: self.path.clone(),
            messages: counts.messages,
            dropped: self.dropped.lock().map(|d| d.clone()).unwrap_or_default(),
            encode_errors: counts.encode_errors,
        })
    }
}

impl Drop for Recorder {
    /// A recorder dropped without [`Recorder::finish`] still closes its file.
    fn drop(&mut self) {
        if self.worker.is_some()
            && let Err(e) = self.stop()
        {
            tracing::warn!(error = %e, "recording did not finish cleanly");
        }
    }
}
