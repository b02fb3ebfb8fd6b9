//! Walks a CDR payload against a message definition before anything is decoded, so
//! that a string or sequence length larger than the bytes left is an error and never an
//! allocation (the `cdr` crate sizes a string's buffer from its length before reading).

use super::msg_spec::{BaseType, FieldSpec, MessageSpec, Multiplicity, Primitive};
use super::schema::Schema;

/// Byte order of the payload, from its encapsulation header.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ByteOrder {
    Little,
    Big,
}

/// Checks that `body` (the bytes after the 4-byte encapsulation header) holds one
/// complete `spec` and returns how many bytes it takes. Alignment is relative to the
/// start of `body`, as in ROS 2's CDR.
pub fn checked_length(
    schema: &Schema,
    spec: &MessageSpec,
    body: &[u8],
    order: ByteOrder,
) -> Result<usize, String> {
    let mut walker = Walker { schema, body, order, pos: 0, path: Vec::new() };
    walker.message(spec, 0)?;
    Ok(walker.pos)
}

/// Nesting limit; the embedded types nest at most a handful deep.
const MAX_DEPTH: usize = 32;

struct Walker<'a> {
    schema: &'a Schema,
    body: &'a [u8],
    order: ByteOrder,
    pos: usize,
    path: Vec<&'a str>,
}

impl<'a> Walker<'a> {
    fn message(&mut self, spec: &'a MessageSpec, depth: usize) -> Result<(), String> {
        if depth > MAX_DEPTH {
            return Err(format!("{}: nested deeper than {MAX_DEPTH}", spec.type_name));
        }
        for field in &spec.fields {
            self.path.push(&field.name);
            self.field(field, depth)?;
            self.path.pop();
        }
        Ok(())
    }

    fn field(&mut self, field: &'a FieldSpec, depth: usize) -> Result<(), String> {
        let count = match field.multiplicity {
            Multiplicity::Single => return self.element(&field.base, depth),
            Multiplicity::Array(n) => n as usize,
            Multiplicity::BoundedSequence(bound) => {
                let count = self.length("sequence")?;
                if count > bound as usize {
                    return Err(self.fail(format!("sequence of {count} exceeds its bound {bound}")));
                }
                count
            }
            Multiplicity::Sequence => self.length("sequence")?,
        };
        match &field.base {
            BaseType::Primitive(p) if count > 0 => {
                self.align(p.size())?;
                let bytes = count.saturating_mul(p.size());
                self.skip(bytes, || format!("{count} elements of {} bytes", p.size()))
            }
            BaseType::Primitive(_) => Ok(()),
            base => {
                // Every element takes at least one byte: a count above the bytes left
                // cannot be honest, and iterating is bounded by the payload.
                if count > self.left() {
                    return Err(self.fail(format!(
                        "sequence of {count} elements, only {} bytes left",
                        self.left()
                    )));
                }
                for _ in 0..count {
                    self.element(base, depth)?;
                }
                Ok(())
            }
        }
    }

    fn element(&mut self, base: &'a BaseType, depth: usize) -> Result<(), String> {
        match base {
            BaseType::Primitive(p) => {
                let size = p.size();
                self.align(size)?;
                if *p == Primitive::Bool
                    && let Some(&b) = self.body.get(self.pos)
                    && b > 1
                {
                    return Err(self.fail(format!("bool byte {b} is neither 0 nor 1")));
                }
                self.skip(size, || format!("a {size}-byte value"))
            }
            BaseType::String { bound } => {
                let len = self.length("string")?;
                if let Some(bound) = bound
                    && len > *bound as usize + 1
                {
                    return Err(
                        self.fail(format!("string of {len} bytes exceeds its bound {bound}"))
                    );
                }
                self.skip(len, || format!("a string of {len} bytes"))
            }
            BaseType::Nested(name) => {
                let spec = self.schema.get(name).map_err(|e| e.to_string())?;
                self.message(spec, depth + 1)
            }
        }
    }

    /// Reads an aligned `uint32` length.
    fn length(&mut self, what: &str) -> Result<usize, String> {
        self.align(4)?;
        let at = self.pos;
        let raw = self.body.get(at..at + 4).ok_or_else(|| {
            self.fail(format!("{what} length needs 4 bytes, {} left", self.left()))
        })?;
        let bytes = [raw[0], raw[1], raw[2], raw[3]];
        self.pos += 4;
        let value = match self.order {
            ByteOrder::Little => u32::from_le_bytes(bytes),
            ByteOrder::Big => u32::from_be_bytes(bytes),
        };
        let value = value as usize;
        if what == "string" && value > self.left() {
            return Err(self.fail(format!(
                "string length {value} at offset {at} exceeds the {} bytes left",
                self.left()
            )));
        }
        if what == "sequence" && value > self.left() {
            // Checked again with the element size; this keeps the message about the length.
            return Err(self.fail(format!(
                "sequence length {value} at offset {at} exceeds the {} bytes left",
                self.left()
            )));
        }
        Ok(value)
    }

    fn align(&mut self, alignment: usize) -> Result<(), String> {
        let padding = (alignment - self.pos % alignment) % alignment;
        self.skip(padding, || format!("{padding} bytes of alignment"))
    }

    fn skip(&mut self, bytes: usize, what: impl FnOnce() -> String) -> Result<(), String> {
        if bytes > self.left() {
            return Err(self.fail(format!("{} need {bytes} bytes, {} left", what(), self.left())));
        }
        self.pos += bytes;
        Ok(())
    }

    fn left(&self) -> usize {
        self.body.len() - self.pos
    }

    fn fail(&self, reason: String) -> String {
        let path = if self.path.is_empty() { "message".to_owned() } else { self.path.join(".") };
        format!("{path}: {reason} (offset {} of {})", self.pos, self.body.len())
    }
}
