//! Reader of rosbag2 MCAP files (ROS 2 Humble/Jazzy, profile `ros2`, CDR messages): the
//! configured colour, depth, camera info and TF/odometry topics go through the ROS 2
//! [`FrameAssembler`] and come out as [`ReplayInput::Frame`]s in stamp order. The file is
//! streamed record by record (one chunk in memory at a time); a truncated or corrupt file
//! ends the stream with an error naming the offset and what was read.

pub mod error;
pub mod records;

use std::cmp::Reverse;
use std::collections::{BTreeMap, BinaryHeap, HashMap, VecDeque};
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};

use mcap::records::Record;

pub use error::{Progress, Rosbag2Error};
use records::{OP_FOOTER, RecordWalker, TopRecord, WalkError, opcode_name};

use super::ReplayInput;
use crate::ros2::inbound::{AssemblerConfig, AssemblerCounters, FrameAssembler};

/// Largest top-level record (e.g. a chunk) read into memory.
pub const DEFAULT_MAX_RECORD_BYTES: u64 = 1 << 30;
/// Messages held to put slightly out-of-order log times in order.
const REORDER_WINDOW: usize = 32;

/// What the reader saw, per topic, and what the assembler dropped.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BagStats {
    /// Messages per topic (every topic in the file).
    pub messages_by_topic: BTreeMap<String, u64>,
    /// Messages on the configured topics that did not decode as their type.
    pub undecodable: u64,
    /// Messages the assembler rejected (bad image, bad transform...).
    pub rejected: u64,
    /// The assembler's counters.
    pub assembler: AssemblerCounters,
    /// The file's profile (`ros2` for rosbag2).
    pub profile: Option<String>,
}

#[derive(Debug, Clone)]
struct ChannelInfo {
    topic: String,
    schema: String,
    encoding: String,
}

/// A message waiting in the reorder window: ordered by log time, then file order.
#[derive(Debug, PartialEq, Eq, PartialOrd, Ord)]
struct Queued {
    log_time: u64,
    index: u64,
    channel: u16,
    data: Vec<u8>,
}

/// A rosbag2 MCAP opened for replay; iterate it for frames.
pub struct Rosbag2Reader<R: Read = BufReader<File>> {
    path: PathBuf,
    walker: RecordWalker<R>,
    assembler: FrameAssembler,
    schemas: HashMap<u16, String>,
    channels: HashMap<u16, ChannelInfo>,
    /// Messages read from the current chunk, in file order.
    chunk_messages: VecDeque<Queued>,
    window: BinaryHeap<Reverse<Queued>>,
    out: VecDeque<ReplayInput>,
    progress: Progress,
    stats: BagStats,
    next_index: u64,
    file_done: bool,
    failed: bool,
}

/// Whether `path` starts with the MCAP magic and its header names the `ros2` profile.
pub fn is_rosbag2_mcap(path: &Path) -> bool {
    let Ok(file) = File::open(path) else { return false };
    let Ok(mut walker) = RecordWalker::new(BufReader::new(file), 1 << 20) else { return false };
    match walker.next_record() {
        Some(Ok(TopRecord { opcode: 0x01, body, .. })) => {
            matches!(mcap::read::parse_record(0x01, &body), Ok(Record::Header(h)) if h.profile == "ros2")
        }
        _ => false,
    }
}

impl Rosbag2Reader<BufReader<File>> {
    /// Opens a bag file for the topics `config` names.
    pub fn open(path: &Path, config: AssemblerConfig) -> Result<Self, Rosbag2Error> {
        let file =
            File::open(path).map_err(|source| Rosbag2Error::Io { path: path.into(), source })?;
        Self::from_reader(
            path,
            BufReader::with_capacity(1 << 20, file),
            config,
            DEFAULT_MAX_RECORD_BYTES,
        )
    }
}

impl<R: Read> Rosbag2Reader<R> {
    /// Reads a bag from any reader; `path` only names it in errors.
    pub fn from_reader(
        path: &Path,
        reader: R,
        config: AssemblerConfig,
        max_record_bytes: u64,
    ) -> Result<Self, Rosbag2Error> {
        let path = path.to_owned();
        let assembler = FrameAssembler::new(config)
            .map_err(|e| Rosbag2Error::NotMcap { path: path.clone(), reason: e.to_string() })?;
        let walker = RecordWalker::new(reader, max_record_bytes).map_err(|e| match e {
            WalkError::Io(source) => Rosbag2Error::Io { path: path.clone(), source },
            WalkError::BadMagic { .. } => Rosbag2Error::NotMcap {
                path: path.clone(),
                reason: "it does not start with the MCAP magic".into(),
            },
            WalkError::Truncated { offset, what } | WalkError::TooLarge { offset, what } => {
                Rosbag2Error::Truncated {
                    path: path.clone(),
                    offset,
                    what,
                    progress: Progress::default(),
                }
            }
        })?;
        Ok(Self {
            path,
            walker,
            assembler,
            schemas: HashMap::new(),
            channels: HashMap::new(),
            chunk_messages: VecDeque::new(),
            window: BinaryHeap::new(),
            out: VecDeque::new(),
            progress: Progress::default(),
            stats: BagStats::default(),
            next_index: 0,
            file_done: false,
            failed: false,
        })
    }

    /// What was read so far.
    pub fn stats(&self) -> BagStats {
        BagStats { assembler: self.assembler.counters(), ..self.stats.clone() }
    }

    pub fn progress(&self) -> &Progress {
        &self.progress
    }

    fn corrupt(&self, offset: u64, what: String) -> Rosbag2Error {
        Rosbag2Error::Corrupt {
            path: self.path.clone(),
            offset,
            what,
            progress: self.progress.clone(),
        }
    }

    fn walk_error(&self, e: WalkError) -> Rosbag2Error {
        match e {
            WalkError::Io(source) => Rosbag2Error::Io { path: self.path.clone(), source },
            WalkError::Truncated { offset, what } => Rosbag2Error::Truncated {
                path: self.path.clone(),
                offset,
                what,
                progress: self.progress.clone(),
            },
            WalkError::TooLarge { offset, what } => self.corrupt(offset, what),
            WalkError::BadMagic { offset } => {
                self.corrupt(offset, "bytes after the closing magic".into())
            }
        }
    }

    /// Takes one record (top-level or inside a chunk) into the reader's state.
    fn take_record(&mut self, offset: u64, record: Record<'_>) -> Result<(), Rosbag2Error> {
        match record {
            Record::Header(h) => self.stats.profile = Some(h.profile),
            Record::Schema { header, .. } => {
                self.schemas.insert(header.id, header.name);
            }
            Record::Channel(c) => {
                let schema = self.schemas.get(&c.schema_id).cloned().unwrap_or_default();
                let info = ChannelInfo { topic: c.topic, schema, encoding: c.message_encoding };
                let config = self.assembler.config();
                let used = [&config.color_topic, &config.depth_topic, &config.camera_info_topic]
                    .contains(&&info.topic);
                if used && info.encoding != "cdr" {
                    return Err(Rosbag2Error::NotCdr {
                        path: self.path.clone(),
                        topic: info.topic,
                        encoding: info.encoding,
                    });
                }
                self.channels.insert(c.id, info);
            }
            Record::Message { header, data } => {
                if !self.channels.contains_key(&header.channel_id) {
                    return Err(self.corrupt(
                        offset,
                        format!(
                            "message on channel {} before its channel record",
                            header.channel_id
                        ),
                    ));
                }
                self.chunk_messages.push_back(Queued {
                    log_time: header.log_time,
                    index: self.next_index,
                    channel: header.channel_id,
                    data: data.into_owned(),
                });
                self.next_index += 1;
            }
            _ => {}
        }
        Ok(())
    }

    /// Reads the next top-level record; false at the end of the file.
    fn read_record(&mut self) -> Result<bool, Rosbag2Error> {
        let record = match self.walker.next_record() {
            None => return Ok(false),
            Some(Err(e)) => return Err(self.walk_error(e)),
            Some(Ok(r)) => r,
        };
        let TopRecord { offset, opcode, body } = record;
        let parsed = mcap::read::parse_record(opcode, &body).map_err(|e| {
            self.corrupt(offset, format!("{} record does not parse: {e}", opcode_name(opcode)))
        })?;
        if let Record::Chunk { header, data } = parsed {
            let limit = DEFAULT_MAX_RECORD_BYTES;
            if header.uncompressed_size > limit {
                return Err(self.corrupt(
                    offset,
                    format!(
                        "chunk declares {} uncompressed bytes, limit {limit}",
                        header.uncompressed_size
                    ),
                ));
            }
            let chunk = mcap::read::ChunkReader::new(header, &data)
                .map_err(|e| self.corrupt(offset, format!("chunk: {e}")))?;
            let mut inner = Vec::new();
            for record in chunk {
                let record =
                    record.map_err(|e| self.corrupt(offset, format!("inside chunk: {e}")))?;
                inner.push(record.into_owned());
            }
            for record in inner {
                self.take_record(offset, record)?;
            }
            self.progress.chunks += 1;
        } else {
            let is_footer = opcode == OP_FOOTER;
            self.take_record(offset, parsed.into_owned())?;
            if is_footer {
                // The closing magic follows; anything else is reported by the walker.
                if let Some(Err(e)) = self.walker.next_record() {
                    return Err(self.walk_error(e));
                }
                self.progress.records += 1;
                return Ok(false);
            }
        }
        self.progress.records += 1;
        Ok(true)
    }

    /// Hands one message to the assembler; frames completed go to the output queue.
    fn deliver(&mut self, queued: Queued) {
        let Some(info) = self.channels.get(&queued.channel) else { return };
        *self.stats.messages_by_topic.entry(info.topic.clone()).or_default() += 1;
        self.progress.messages += 1;
        self.progress.last_log_time_s = Some(queued.log_time as f64 * 1e-9);
        let message = match self.assembler.decode(&info.topic, &info.schema, &queued.data) {
            Ok(Some(m)) => m,
            Ok(None) => return,
            Err(e) => {
                self.stats.undecodable += 1;
                tracing::warn!(topic = %info.topic, error = %e, "message does not decode; skipped");
                return;
            }
        };
        match self.assembler.push(message) {
            Ok(frames) => self.queue_frames(frames),
            Err(e) => {
                self.stats.rejected += 1;
                tracing::warn!(error = %e, "message rejected");
            }
        }
    }

    fn queue_frames(&mut self, frames: Vec<lac_shared::RgbdFrame>) {
        for frame in frames {
            self.progress.frames += 1;
            self.out
                .push_back(ReplayInput::Frame { t: frame.header.stamp, frame: Box::new(frame) });
        }
    }

    fn advance(&mut self) -> Result<(), Rosbag2Error> {
        while self.out.is_empty() {
            if let Some(m) = self.chunk_messages.pop_front() {
                self.window.push(Reverse(m));
                if self.window.len() > REORDER_WINDOW
                    && let Some(Reverse(oldest)) = self.window.pop()
                {
                    self.deliver(oldest);
                }
                continue;
            }
            if !self.file_done {
                if !self.read_record()? {
                    self.file_done = true;
                }
                continue;
            }
            if let Some(Reverse(oldest)) = self.window.pop() {
                self.deliver(oldest);
                continue;
            }
            let frames = self.assembler.finish();
            if frames.is_empty() {
                return Ok(());
            }
            self.queue_frames(frames);
        }
        Ok(())
    }
}

impl<R: Read> Iterator for Rosbag2Reader<R> {
    type Item = Result<ReplayInput, Rosbag2Error>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.failed {
            return None;
        }
        if let Err(e) = self.advance() {
            self.failed = true;
            return Some(Err(e));
        }
        self.out.pop_front().map(Ok)
    }
}
