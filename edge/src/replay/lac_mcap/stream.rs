//! A streaming MCAP record reader over a file (the `mcap` crate's sans-io linear reader):
//! bounded record sizes, chunk CRCs checked, records inside chunks yielded in order,
//! each error carrying the byte offset reached.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::Read;
use std::path::{Path, PathBuf};

use mcap::records::Record;
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};

use super::error::LacMcapError;
use crate::record::input_codec::MAX_INPUT_BYTES;

/// The records the LaC reader cares about, owned.
pub(crate) enum StreamRecord {
    Header,
    Metadata { name: String, metadata: BTreeMap<String, String> },
    Attachment { name: String, data: Vec<u8> },
    Channel { id: u16, topic: String },
    Message { channel_id: u16, data: Vec<u8> },
    Other,
}

pub(crate) struct McapStream {
    path: PathBuf,
    file: File,
    reader: LinearReader,
    offset: u64,
    records: u64,
}

impl McapStream {
    pub(crate) fn open(path: &Path) -> Result<Self, LacMcapError> {
        let file = File::open(path).map_err(|e| LacMcapError::open(path, e))?;
        let options = LinearReaderOptions::default()
            .with_validate_chunk_crcs(true)
            .with_record_length_limit(MAX_INPUT_BYTES + (1 << 20));
        Ok(Self {
            path: path.to_path_buf(),
            file,
            reader: LinearReader::new_with_options(options),
            offset: 0,
            records: 0,
        })
    }

    /// An error at the current position.
    pub(crate) fn error(&self, what: impl Into<String>) -> LacMcapError {
        LacMcapError {
            path: self.path.clone(),
            offset: self.offset,
            records: self.records,
            inputs_read: 0,
            what: what.into(),
        }
    }

    /// The next record, or `None` at a clean end of file (after the closing magic).
    pub(crate) fn next_record(&mut self) -> Result<Option<StreamRecord>, LacMcapError> {
        loop {
            let event = match self.reader.next_event() {
                None => return Ok(None),
                Some(Err(e)) => {
                    let what = match e {
                        mcap::McapError::UnexpectedEof => {
                            "unexpected end of file (truncated recording)".to_owned()
                        }
                        other => format!("corrupt MCAP: {other}"),
                    };
                    return Err(self.error(what));
                }
                Some(Ok(event)) => event,
            };
            match event {
                LinearReadEvent::ReadRequest(n) => {
                    let buf = self.reader.insert(n);
                    let got = match self.file.read(buf) {
                        Ok(got) => got,
                        Err(e) => {
                            self.reader.notify_read(0);
                            return Err(self.error(format!("read error: {e}")));
                        }
                    };
                    self.reader.notify_read(got);
                    self.offset += got as u64;
                }
                LinearReadEvent::Record { data, opcode } => {
                    let parsed = match mcap::parse_record(opcode, data) {
                        Ok(record) => own(record),
                        Err(e) => {
                            let what = format!("corrupt record (opcode {opcode:#04x}): {e}");
                            return Err(LacMcapError {
                                path: self.path.clone(),
                                offset: self.offset,
                                records: self.records,
                                inputs_read: 0,
                                what,
                            });
                        }
                    };
                    self.records += 1;
                    return Ok(Some(parsed));
                }
            }
        }
    }
}

fn own(record: Record<'_>) -> StreamRecord {
    match record {
        Record::Header(_) => StreamRecord::Header,
        Record::Metadata(m) => StreamRecord::Metadata { name: m.name, metadata: m.metadata },
        Record::Attachment { header, data, .. } => {
            StreamRecord::Attachment { name: header.name, data: data.into_owned() }
        }
        Record::Channel(c) => StreamRecord::Channel { id: c.id, topic: c.topic },
        Record::Message { header, data } => {
            StreamRecord::Message { channel_id: header.channel_id, data: data.into_owned() }
        }
        _ => StreamRecord::Other,
    }
}
