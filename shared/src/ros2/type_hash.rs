//! RIHS01 type hashes (REP 2011) computed from the message definitions: SHA-256 over the
//! JSON of the type description (the type and every type it refers to, sorted by name),
//! written as rosidl writes it (`json.dumps` spacing, field ids of type_description_interfaces).

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;

use sha2::{Digest, Sha256};

use super::error::NameError;
use super::msg_spec::{BaseType, FieldSpec, MessageSpec, Multiplicity, Primitive};
use super::schema::{Schema, embedded_schema};

/// The RIHS01 hash of an embedded type, e.g. `RIHS01_d31d41a9...` for
/// `sensor_msgs/msg/Image`.
pub fn type_hash(type_name: &str) -> Result<String, NameError> {
    type_hash_in(embedded_schema()?, type_name)
}

/// The RIHS01 hash of `type_name` with its references resolved in `schema`.
pub fn type_hash_in(schema: &Schema, type_name: &str) -> Result<String, NameError> {
    let json = type_description_json(schema, type_name)?;
    let digest = Sha256::digest(json.as_bytes());
    let mut out = String::with_capacity(7 + 64);
    out.push_str("RIHS01_");
    for byte in digest {
        let _ = write!(out, "{byte:02x}");
    }
    Ok(out)
}

/// The hashed JSON text: `{"type_description": {...}, "referenced_type_descriptions": [...]}`.
pub fn type_description_json(schema: &Schema, type_name: &str) -> Result<String, NameError> {
    let main = schema.get(type_name)?;
    let mut referenced = BTreeMap::new();
    let mut pending: Vec<&str> = main.nested_types().collect();
    let mut seen = BTreeSet::new();
    while let Some(name) = pending.pop() {
        if name == type_name || !seen.insert(name.to_owned()) {
            continue;
        }
        let spec = schema.get(name)?;
        pending.extend(spec.nested_types());
        referenced.insert(name.to_owned(), spec);
    }
    let mut json = String::from("{\"type_description\": ");
    write_struct(&mut json, main);
    json.push_str(", \"referenced_type_descriptions\": [");
    for (index, spec) in referenced.values().enumerate() {
        if index > 0 {
            json.push_str(", ");
        }
        write_struct(&mut json, spec);
    }
    json.push_str("]}");
    Ok(json)
}

fn write_struct(json: &mut String, spec: &MessageSpec) {
    json.push_str("{\"type_name\": ");
    write_string(json, &spec.type_name);
    json.push_str(", \"fields\": [");
    if spec.fields.is_empty() {
        // rosidl gives empty messages one placeholder member.
        let placeholder = FieldSpec {
            name: "structure_needs_at_least_one_member".to_owned(),
            base: BaseType::Primitive(Primitive::UInt8),
            multiplicity: Multiplicity::Single,
        };
        write_field(json, &placeholder);
    }
    for (index, field) in spec.fields.iter().enumerate() {
        if index > 0 {
            json.push_str(", ");
        }
        write_field(json, field);
    }
    json.push_str("]}");
}

fn write_field(json: &mut String, field: &FieldSpec) {
    let (offset, capacity) = match field.multiplicity {
        Multiplicity::Single => (0, 0),
        Multiplicity::Array(n) => (48, n),
        Multiplicity::BoundedSequence(n) => (96, n),
        Multiplicity::Sequence => (144, 0),
    };
    let (id, string_capacity, nested) = match &field.base {
        BaseType::Primitive(p) => (primitive_id(*p), 0, ""),
        BaseType::String { bound: None } => (17, 0, ""),
        BaseType::String { bound: Some(n) } => (21, *n, ""),
        BaseType::Nested(name) => (1, 0, name.as_str()),
    };
    json.push_str("{\"name\": ");
    write_string(json, &field.name);
    let _ = write!(
        json,
        ", \"type\": {{\"type_id\": {}, \"capacity\": {capacity}, \"string_capacity\": \
         {string_capacity}, \"nested_type_name\": ",
        offset + id
    );
    write_string(json, nested);
    json.push_str("}}");
}

/// Field type ids of `type_description_interfaces/msg/FieldType`.
fn primitive_id(p: Primitive) -> u32 {
    match p {
        Primitive::Int8 => 2,
        Primitive::UInt8 => 3,
        Primitive::Int16 => 4,
        Primitive::UInt16 => 5,
        Primitive::Int32 => 6,
        Primitive::UInt32 => 7,
        Primitive::Int64 => 8,
        Primitive::UInt64 => 9,
        Primitive::Float32 => 10,
        Primitive::Float64 => 11,
        Primitive::Bool => 15,
        Primitive::Byte => 16,
    }
}

/// A JSON string as Python's `json.dumps` writes it (ASCII only, `\uXXXX` escapes).
fn write_string(json: &mut String, s: &str) {
    json.push('"');
    for c in s.chars() {
        match c {
            '"' => json.push_str("\\\""),
            '\\' => json.push_str("\\\\"),
            '\n' => json.push_str("\\n"),
            '\r' => json.push_str("\\r"),
            '\t' => json.push_str("\\t"),
            ' '..='~' => json.push(c),
            _ => {
                let mut units = [0u16; 2];
                for unit in c.encode_utf16(&mut units) {
                    let _ = write!(json, "\\u{unit:04x}");
                }
            }
        }
    }
    json.push('"');
}
