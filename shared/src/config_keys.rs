//! Configuration-key conventions every LaC config follows: a key that was renamed is
//! rejected with a message naming its new spelling, instead of serde's generic
//! "unknown field". Call [`check_renamed`] on the parsed TOML table before deserialising.

use std::fmt;

/// One renamed key: dotted paths from the file's root, e.g. `edge.robot_id` -> `robot_id`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Renamed {
    pub old: &'static str,
    pub new: &'static str,
}

/// A configuration still uses a key's old spelling.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub struct RenamedKeyError {
    pub old: String,
    pub new: String,
}

impl fmt::Display for RenamedKeyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "key `{}` was renamed to `{}`", self.old, self.new)
    }
}

/// Looks up a dotted path in nested tables.
fn contains_path(table: &toml::Table, path: &str) -> bool {
    let mut current = table;
    let mut parts = path.split('.').peekable();
    while let Some(part) = parts.next() {
        let Some(value) = current.get(part) else { return false };
        if parts.peek().is_none() {
            return true;
        }
        match value.as_table() {
            Some(t) => current = t,
            None => return false,
        }
    }
    false
}

/// The first old spelling of `renames` present in `table`, as an error.
pub fn check_renamed(table: &toml::Table, renames: &[Renamed]) -> Result<(), RenamedKeyError> {
    match renames.iter().find(|r| contains_path(table, r.old)) {
        Some(r) => Err(RenamedKeyError { old: r.old.to_string(), new: r.new.to_string() }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const RENAMES: &[Renamed] = &[
        Renamed { old: "edge.robot_id", new: "robot_id" },
        Renamed { old: "service.link_timeout_ms", new: "service.link_timeout_s" },
    ];

    fn table(text: &str) -> toml::Table {
        text.parse().expect("test TOML parses")
    }

    #[test]
    fn old_spelling_names_the_new_one() {
        let err = check_renamed(&table("[edge]\nrobot_id = \"go1\"\n"), RENAMES).unwrap_err();
        assert_eq!(err.to_string(), "key `edge.robot_id` was renamed to `robot_id`");
        let err = check_renamed(&table("[service]\nlink_timeout_ms = 5\n"), RENAMES).unwrap_err();
        assert_eq!(err.new, "service.link_timeout_s");
    }

    #[test]
    fn new_spelling_and_lookalikes_pass() {
        assert!(check_renamed(&table("robot_id = \"go1\"\n[edge]\nseed = 1\n"), RENAMES).is_ok());
        // A scalar where a table is expected is not the renamed key.
        assert!(check_renamed(&table("edge = 3\n"), RENAMES).is_ok());
    }
}
