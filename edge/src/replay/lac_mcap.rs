//! Reader of LaC's own MCAP recordings (`--record`): the run's set-up (edge config and
//! initial map, from the attachments) and every input its edge core received, in the
//! order the core received them (non-decreasing time), from `/lac/edge_input`.
//!
//! The file is streamed (bounded memory, chunk CRCs checked); a truncated or corrupt
//! file ends the iteration with an error naming the byte offset and what was read.

mod error;
mod stream;

pub use error::LacMcapError;
use stream::{McapStream, StreamRecord};

use std::fs::File;
use std::io::Read;
use std::path::{Path, PathBuf};

use super::{ReplayInput, ReplaySetup};
use crate::core::EdgeConfig;
use crate::map::MapSnapshot;
use crate::map::PriorMapFiles;
use crate::map::prior_files::{PRIOR_IMAGE_NAMES, PRIOR_YAML_NAME};
use crate::record::decode_input;
use crate::record::topics;

/// Whether `path` is a LaC recording: an MCAP file whose first record after the header is
/// the `lac_recording` metadata. Files that are not MCAP at all are `Ok(false)`.
pub fn is_lac_recording(path: impl AsRef<Path>) -> Result<bool, LacMcapError> {
    let path = path.as_ref();
    let mut file = File::open(path).map_err(|e| LacMcapError::open(path, e))?;
    let mut magic = [0u8; 8];
    let mut got = 0;
    while got < magic.len() {
        match file.read(&mut magic[got..]) {
            Ok(0) => return Ok(false),
            Ok(n) => got += n,
            Err(e) => return Err(LacMcapError::open(path, e)),
        }
    }
    if magic[..] != *mcap::MAGIC {
        return Ok(false);
    }
    let mut stream = McapStream::open(path)?;
    loop {
        match stream.next_record()? {
            None => return Ok(false),
            Some(StreamRecord::Header) => continue,
            Some(StreamRecord::Metadata { name, .. }) => {
                return Ok(name == topics::RECORDING_METADATA);
            }
            Some(_) => return Ok(false),
        }
    }
}

/// An open LaC recording: its set-up, then its inputs as an iterator.
pub struct LacRecording {
    path: PathBuf,
    setup: ReplaySetup,
    metadata: std::collections::BTreeMap<String, String>,
    stream: McapStream,
    edge_input_channel: Option<u16>,
    pending: Option<ReplayInput>,
    inputs_read: u64,
    done: bool,
}

impl LacRecording {
    /// Opens `path` and reads the set-up (everything before the first channel or message).
    pub fn open(path: impl AsRef<Path>) -> Result<Self, LacMcapError> {
        let path = path.as_ref().to_path_buf();
        let mut stream = McapStream::open(&path)?;
        let mut setup = ReplaySetup::default();
        let mut prior_parts = Vec::new();
        let mut metadata = None;
        let mut recording = loop {
            let record = stream.next_record()?;
            match record {
                Some(StreamRecord::Header) => {}
                Some(StreamRecord::Metadata { name, metadata: m }) => {
                    if name == topics::RECORDING_METADATA {
                        metadata = Some(m);
                    }
                }
                Some(StreamRecord::Attachment { name, data }) => {
                    if PRIOR_IMAGE_NAMES.contains(&name.as_str()) || name == PRIOR_YAML_NAME {
                        prior_parts.push((name, data));
                    } else {
                        Self::read_attachment(&stream, &mut setup, &name, &data)?;
                    }
                }
                other => {
                    let Some(metadata) = metadata.take() else {
                        return Err(stream.error(
                            "not a LaC recording: no `lac_recording` metadata before the first message",
                        ));
                    };
                    let mut rec = Self {
                        path: path.clone(),
                        setup: ReplaySetup::default(),
                        metadata,
                        stream,
                        edge_input_channel: None,
                        pending: None,
                        inputs_read: 0,
                        done: other.is_none(),
                    };
                    if let Some(record) = other {
                        rec.pending = rec.handle(record)?;
                    }
                    break rec;
                }
            }
        };
        let version = recording.metadata.get("edge_input_format_version").map(String::as_str);
        if version != Some("1") {
            return Err(recording.stream.error(format!(
                "edge input format version {version:?} is not one this build reads (1)"
            )));
        }
        setup.prior_map = PriorMapFiles::from_attachments(&prior_parts)
            .map_err(|e| recording.stream.error(e.to_string()))?;
        recording.setup = setup;
        Ok(recording)
    }

    fn read_attachment(
        stream: &McapStream,
        setup: &mut ReplaySetup,
        name: &str,
        data: &[u8],
    ) -> Result<(), LacMcapError> {
        if name == topics::CONFIG_ATTACHMENT {
            let config: EdgeConfig = serde_json::from_slice(data)
                .map_err(|e| stream.error(format!("attachment {name}: {e}")))?;
            setup.config = Some(config);
        } else if name == topics::INITIAL_MAP_ATTACHMENT {
            let map = MapSnapshot::from_bytes(data)
                .map_err(|e| stream.error(format!("attachment {name}: {e}")))?;
            setup.initial_map = Some(map);
        }
        Ok(())
    }

    /// The path the recording was opened from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The edge config and initial map the recorded run used.
    pub fn setup(&self) -> &ReplaySetup {
        &self.setup
    }

    /// The `lac_recording` metadata (format version, robot id, lac-edge version).
    pub fn metadata(&self) -> &std::collections::BTreeMap<String, String> {
        &self.metadata
    }

    /// Edge inputs returned so far.
    pub fn inputs_read(&self) -> u64 {
        self.inputs_read
    }

    /// Reads channel definitions and `/lac/edge_input` messages; other records are skipped.
    fn handle(&mut self, record: StreamRecord) -> Result<Option<ReplayInput>, LacMcapError> {
        match record {
            StreamRecord::Channel { id, topic } => {
                if topic == topics::EDGE_INPUT {
                    self.edge_input_channel = Some(id);
                }
                Ok(None)
            }
            StreamRecord::Message { channel_id, data } => {
                if self.edge_input_channel != Some(channel_id) {
                    return Ok(None);
                }
                let input = decode_input(&data).map_err(|e| {
                    self.stream
                        .error(format!("edge input {} does not decode: {e}", self.inputs_read + 1))
                })?;
                Ok(Some(input))
            }
            _ => Ok(None),
        }
    }

    fn next_input(&mut self) -> Result<Option<ReplayInput>, LacMcapError> {
        if let Some(input) = self.pending.take() {
            return Ok(Some(input));
        }
        loop {
            let Some(record) = self.stream.next_record()? else { return Ok(None) };
            if let Some(input) = self.handle(record)? {
                return Ok(Some(input));
            }
        }
    }

    /// Reads the set-up and every input at once (small recordings, tests).
    pub fn read_all(
        path: impl AsRef<Path>,
    ) -> Result<(ReplaySetup, Vec<ReplayInput>), LacMcapError> {
        let mut recording = Self::open(path)?;
        let setup = recording.setup.clone();
        let inputs = recording.by_ref().collect::<Result<Vec<_>, _>>()?;
        Ok((setup, inputs))
    }
}

impl Iterator for LacRecording {
    type Item = Result<ReplayInput, LacMcapError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        match self.next_input() {
            Ok(Some(input)) => {
                self.inputs_read += 1;
                Some(Ok(input))
            }
            Ok(None) => {
                self.done = true;
                None
            }
            Err(e) => {
                self.done = true;
                Some(Err(e.with_inputs_read(self.inputs_read)))
            }
        }
    }
}
