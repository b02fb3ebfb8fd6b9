//! The parsed set of embedded message definitions, with every nested reference
//! resolved: the one place the type hash and the CDR bounds check look types up.

use std::collections::BTreeMap;
use std::sync::OnceLock;

use super::definitions::DEFINITIONS;
use super::error::{DefinitionError, NameError};
use super::msg_spec::{MessageSpec, parse_definition};

/// Message specs by full type name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Schema {
    specs: BTreeMap<String, MessageSpec>,
}

impl Schema {
    /// Parses `(type name, .msg text)` pairs and checks every nested type is among them.
    pub fn from_definitions<'a>(
        definitions: impl IntoIterator<Item = (&'a str, &'a str)>,
    ) -> Result<Self, DefinitionError> {
        let mut specs = BTreeMap::new();
        for (name, text) in definitions {
            specs.insert(name.to_owned(), parse_definition(name, text)?);
        }
        for spec in specs.values() {
            if let Some(missing) = spec.nested_types().find(|n| !specs.contains_key(*n)) {
                return Err(DefinitionError {
                    type_name: spec.type_name.clone(),
                    line: 0,
                    reason: format!("refers to {missing}, which has no definition"),
                });
            }
        }
        Ok(Self { specs })
    }

    /// The spec of `type_name`.
    pub fn get(&self, type_name: &str) -> Result<&MessageSpec, NameError> {
        self.specs.get(type_name).ok_or_else(|| NameError::UnknownType(type_name.to_owned()))
    }

    /// Every type name, sorted.
    pub fn type_names(&self) -> impl Iterator<Item = &str> {
        self.specs.keys().map(String::as_str)
    }
}

/// The schema of the embedded Jazzy definitions, parsed once.
pub fn embedded_schema() -> Result<&'static Schema, NameError> {
    static SCHEMA: OnceLock<Result<Schema, DefinitionError>> = OnceLock::new();
    SCHEMA
        .get_or_init(|| Schema::from_definitions(DEFINITIONS.iter().copied()))
        .as_ref()
        .map_err(|e| NameError::Definition(e.clone()))
}

/// The line rosbag2 and Foxglove put between a type's definition and each dependency's.
pub const ROS2MSG_SEPARATOR: &str =
    "================================================================================";

/// The `ros2msg` schema text of `type_name` as rosbag2 writes it into MCAP: the type's
/// `.msg` followed by every type it depends on (depth first, each once) as
/// `SEPARATOR\nMSG: pkg/Type\n<definition>`.
pub fn ros2msg_schema_text(type_name: &str) -> Result<String, NameError> {
    let schema = embedded_schema()?;
    let text_of = |name: &str| {
        super::definitions::definition(name).ok_or_else(|| NameError::UnknownType(name.to_owned()))
    };
    let mut out = text_of(type_name)?.trim_end().to_owned();
    out.push('\n');
    let mut seen = vec![type_name.to_owned()];
    let mut stack: Vec<String> = schema.get(type_name)?.nested_types().map(str::to_owned).collect();
    stack.reverse();
    while let Some(name) = stack.pop() {
        if seen.contains(&name) {
            continue;
        }
        out.push_str(ROS2MSG_SEPARATOR);
        out.push_str("\nMSG: ");
        out.push_str(&name.replacen("/msg/", "/", 1));
        out.push('\n');
        out.push_str(text_of(&name)?.trim_end());
        out.push('\n');
        let nested: Vec<String> = schema.get(&name)?.nested_types().map(str::to_owned).collect();
        stack.extend(nested.into_iter().rev());
        seen.push(name);
    }
    Ok(out)
}
