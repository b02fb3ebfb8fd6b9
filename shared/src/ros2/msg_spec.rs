//! Parser for ROS 2 `.msg` definitions: fields with their primitive, string or nested
//! types and array/sequence bounds. Constants and default values are read and skipped,
//! since neither the CDR layout nor the type hash depends on them.

use super::error::DefinitionError;

/// A primitive field type. `char` in a `.msg` file is `uint8` and `byte` is an octet,
/// as rosidl maps them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Primitive {
    Bool,
    Byte,
    Int8,
    UInt8,
    Int16,
    UInt16,
    Int32,
    UInt32,
    Int64,
    UInt64,
    Float32,
    Float64,
}

impl Primitive {
    fn parse(token: &str) -> Option<Self> {
        Some(match token {
            "bool" => Self::Bool,
            "byte" => Self::Byte,
            "char" | "uint8" => Self::UInt8,
            "int8" => Self::Int8,
            "int16" => Self::Int16,
            "uint16" => Self::UInt16,
            "int32" => Self::Int32,
            "uint32" => Self::UInt32,
            "int64" => Self::Int64,
            "uint64" => Self::UInt64,
            "float32" => Self::Float32,
            "float64" => Self::Float64,
            _ => return None,
        })
    }

    /// Size in bytes, which is also its CDR alignment.
    pub fn size(self) -> usize {
        match self {
            Self::Bool | Self::Byte | Self::Int8 | Self::UInt8 => 1,
            Self::Int16 | Self::UInt16 => 2,
            Self::Int32 | Self::UInt32 | Self::Float32 => 4,
            Self::Int64 | Self::UInt64 | Self::Float64 => 8,
        }
    }
}

/// The element type of a field.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum BaseType {
    Primitive(Primitive),
    /// `string` or `string<=N`.
    String {
        bound: Option<u32>,
    },
    /// Another message, by full name (`geometry_msgs/msg/Point`).
    Nested(String),
}

/// Whether a field holds one value, a fixed array or a sequence.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Multiplicity {
    Single,
    /// `T[N]`.
    Array(u32),
    /// `T[<=N]`.
    BoundedSequence(u32),
    /// `T[]`.
    Sequence,
}

/// One field of a message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldSpec {
    pub name: String,
    pub base: BaseType,
    pub multiplicity: Multiplicity,
}

/// A parsed message definition.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MessageSpec {
    /// Full type name, `package/msg/Type`.
    pub type_name: String,
    /// Fields in declaration order (the CDR order).
    pub fields: Vec<FieldSpec>,
}

impl MessageSpec {
    /// Names of the message types this one refers to directly.
    pub fn nested_types(&self) -> impl Iterator<Item = &str> {
        self.fields.iter().filter_map(|f| match &f.base {
            BaseType::Nested(name) => Some(name.as_str()),
            _ => None,
        })
    }
}

/// Parses the `.msg` text of `type_name` (`package/msg/Type`).
pub fn parse_definition(type_name: &str, text: &str) -> Result<MessageSpec, DefinitionError> {
    let package = type_name.split('/').next().unwrap_or_default();
    let mut fields = Vec::new();
    for (index, raw) in text.lines().enumerate() {
        let fail = |reason: String| DefinitionError {
            type_name: type_name.to_owned(),
            line: index + 1,
            reason,
        };
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let (type_token, rest) = line
            .split_once(char::is_whitespace)
            .ok_or_else(|| fail(format!("expected `type name`, got {line:?}")))?;
        let rest = rest.trim_start();
        let name_end = rest.find(|c: char| c.is_whitespace() || c == '=' || c == '#');
        let (name, after) = rest.split_at(name_end.unwrap_or(rest.len()));
        if after.trim_start().starts_with('=') {
            // A constant (`int32 ARROW=0`): not part of the layout or the hash.
            continue;
        }
        if name.is_empty() {
            return Err(fail(format!("missing field name after {type_token:?}")));
        }
        if !is_field_name(name) {
            return Err(fail(format!("invalid field name {name:?}")));
        }
        let (base, multiplicity) = parse_type(type_token, package).map_err(fail)?;
        fields.push(FieldSpec { name: name.to_owned(), base, multiplicity });
    }
    Ok(MessageSpec { type_name: type_name.to_owned(), fields })
}

fn is_field_name(name: &str) -> bool {
    let mut chars = name.chars();
    chars.next().is_some_and(|c| c.is_ascii_lowercase())
        && chars.all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
}

fn parse_type(token: &str, package: &str) -> Result<(BaseType, Multiplicity), String> {
    let (element, multiplicity) = match token.find('[') {
        None => (token, Multiplicity::Single),
        Some(open) => {
            let inner = token[open + 1..]
                .strip_suffix(']')
                .ok_or_else(|| format!("unterminated array bound in {token:?}"))?;
            let multiplicity = if inner.is_empty() {
                Multiplicity::Sequence
            } else if let Some(bound) = inner.strip_prefix("<=") {
                Multiplicity::BoundedSequence(parse_bound(bound, token)?)
            } else {
                Multiplicity::Array(parse_bound(inner, token)?)
            };
            (&token[..open], multiplicity)
        }
    };
    let base = if let Some(primitive) = Primitive::parse(element) {
        BaseType::Primitive(primitive)
    } else if element == "string" {
        BaseType::String { bound: None }
    } else if let Some(bound) = element.strip_prefix("string<=") {
        BaseType::String { bound: Some(parse_bound(bound, token)?) }
    } else if element.starts_with("wstring") {
        return Err(format!("wide strings are not supported ({token:?})"));
    } else {
        BaseType::Nested(resolve_nested(element, package)?)
    };
    Ok((base, multiplicity))
}

fn parse_bound(text: &str, token: &str) -> Result<u32, String> {
    text.parse::<u32>().map_err(|_| format!("invalid bound {text:?} in {token:?}"))
}

/// `Point` -> `<package>/msg/Point`, `std_msgs/Header` -> `std_msgs/msg/Header`, and the
/// bare `Header` means `std_msgs/msg/Header` as in rosidl.
fn resolve_nested(element: &str, package: &str) -> Result<String, String> {
    let valid = |s: &str| !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    match element.split_once('/') {
        Some((pkg, name)) if valid(pkg) && valid(name) => Ok(format!("{pkg}/msg/{name}")),
        None if element == "Header" => Ok("std_msgs/msg/Header".to_owned()),
        None if valid(element) && element.starts_with(|c: char| c.is_ascii_uppercase()) => {
            Ok(format!("{package}/msg/{element}"))
        }
        _ => Err(format!("unknown type {element:?}")),
    }
}
