//! Walks an MCAP file's top-level records from any reader, keeping the byte offset of each,
//! with every length checked against a bound before it is allocated: the layer that lets
//! a truncated or corrupt file be reported by offset.

use std::io::Read;

/// The MCAP magic that opens and closes a file.
pub const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";
/// Opcode of the footer record.
pub const OP_FOOTER: u8 = 0x02;

/// One top-level record: opcode, the offset of its opcode byte, and its body.
#[derive(Debug, Clone)]
pub struct TopRecord {
    pub offset: u64,
    pub opcode: u8,
    pub body: Vec<u8>,
}

/// Why the walk stopped early.
#[derive(Debug)]
pub enum WalkError {
    Io(std::io::Error),
    /// The file ends at `offset` inside what is described.
    Truncated {
        offset: u64,
        what: String,
    },
    /// A length field beyond the bound.
    TooLarge {
        offset: u64,
        what: String,
    },
    /// Bytes that are not MCAP.
    BadMagic {
        offset: u64,
    },
}

/// Reads records one at a time.
pub struct RecordWalker<R> {
    reader: R,
    offset: u64,
    max_record_bytes: u64,
    finished: bool,
}

/// Reads exactly `buf.len()` bytes; `Ok(n)` with `n < len` means the file ended.
fn read_full<R: Read>(reader: &mut R, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut filled = 0;
    while filled < buf.len() {
        match reader.read(&mut buf[filled..]) {
            Ok(0) => break,
            Ok(n) => filled += n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(filled)
}

impl<R: Read> RecordWalker<R> {
    /// Checks the leading magic.
    pub fn new(mut reader: R, max_record_bytes: u64) -> Result<Self, WalkError> {
        let mut magic = [0u8; 8];
        let n = read_full(&mut reader, &mut magic).map_err(WalkError::Io)?;
        if n < magic.len() {
            return Err(WalkError::Truncated {
                offset: n as u64,
                what: format!("{n} of the 8 magic bytes"),
            });
        }
        if &magic != MAGIC {
            return Err(WalkError::BadMagic { offset: 0 });
        }
        Ok(Self { reader, offset: 8, max_record_bytes, finished: false })
    }

    /// The offset of the next byte to read.
    pub fn offset(&self) -> u64 {
        self.offset
    }

    /// The next record, `None` after the closing magic.
    pub fn next_record(&mut self) -> Option<Result<TopRecord, WalkError>> {
        if self.finished {
            return None;
        }
        let start = self.offset;
        let mut head = [0u8; 9];
        let n = match read_full(&mut self.reader, &mut head) {
            Ok(n) => n,
            Err(e) => return Some(Err(WalkError::Io(e))),
        };
        if n == 0 {
            self.finished = true;
            return Some(Err(WalkError::Truncated {
                offset: start,
                what: "the file ends without a footer and closing magic".into(),
            }));
        }
        // The closing magic follows the footer; its first byte is the opcode 0x89.
        if n == 8 && head[..8] == MAGIC[..] {
            self.finished = true;
            return None;
        }
        if n < 9 {
            self.finished = true;
            return Some(Err(WalkError::Truncated {
                offset: start,
                what: format!("record header: {n} of 9 bytes (opcode and length)"),
            }));
        }
        let opcode = head[0];
        let mut len_bytes = [0u8; 8];
        len_bytes.copy_from_slice(&head[1..9]);
        let len = u64::from_le_bytes(len_bytes);
        if opcode == MAGIC[0] && head[..8] == MAGIC[..] {
            // Closing magic with trailing bytes after it.
            self.finished = true;
            return Some(Err(WalkError::BadMagic { offset: start }));
        }
        if len > self.max_record_bytes {
            self.finished = true;
            return Some(Err(WalkError::TooLarge {
                offset: start,
                what: format!(
                    "record opcode 0x{opcode:02x} declares {len} bytes, limit {}",
                    self.max_record_bytes
                ),
            }));
        }
        let mut body = Vec::new();
        let got = match (&mut self.reader).take(len).read_to_end(&mut body) {
            Ok(got) => got as u64,
            Err(e) => return Some(Err(WalkError::Io(e))),
        };
        if got < len {
            self.finished = true;
            return Some(Err(WalkError::Truncated {
                offset: start,
                what: format!(
                    "record opcode 0x{opcode:02x} ({}) declares {len} bytes, only {got} follow",
                    opcode_name(opcode)
                ),
            }));
        }
        self.offset = start + 9 + len;
        Some(Ok(TopRecord { offset: start, opcode, body }))
    }
}

/// The MCAP name of an opcode, for messages.
pub fn opcode_name(opcode: u8) -> &'static str {
    match opcode {
        0x01 => "Header",
        0x02 => "Footer",
        0x03 => "Schema",
        0x04 => "Channel",
        0x05 => "Message",
        0x06 => "Chunk",
        0x07 => "MessageIndex",
        0x08 => "ChunkIndex",
        0x09 => "Attachment",
        0x0a => "AttachmentIndex",
        0x0b => "Statistics",
        0x0c => "Metadata",
        0x0d => "MetadataIndex",
        0x0e => "SummaryOffset",
        0x0f => "DataEnd",
        _ => "unknown",
    }
}
