//! Size limits every decoder enforces, and the small validation checks messages share.
//! The payload size is checked before parsing, so a hostile or corrupt message can make a
//! decoder allocate at most about its own (bounded) size.

use crate::error::WireError;
use serde::{Deserialize, Serialize};

/// Upper bounds applied when decoding and validating wire messages.
///
/// The defaults accept any sane robot camera and map; deployments with larger sensors
/// raise them in configuration (`[limits]` table, every key optional).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Limits {
    /// Largest binary envelope (frame, keyframe, cost map, command), in bytes.
    pub max_payload_bytes: usize,
    /// Largest JSON message (report, status, hazards, goal), in bytes.
    pub max_json_bytes: usize,
    /// Largest image width or height, in pixels.
    pub max_image_side: u32,
    /// Largest image area (width x height), in pixels.
    pub max_image_pixels: u64,
    /// Largest cost-map width or height, in cells.
    pub max_grid_side: u32,
    /// Largest cost-map area, in cells.
    pub max_grid_cells: u64,
    /// Longest string (labels, names, attribute values, sign texts), in bytes.
    pub max_string_bytes: usize,
    /// Longest list or map (annotations, labels, counters, attributes), in entries.
    pub max_list_len: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_payload_bytes: 64 << 20,
            max_json_bytes: 1 << 20,
            max_image_side: 4096,
            max_image_pixels: 4096 * 4096,
            max_grid_side: 16384,
            max_grid_cells: 4096 * 4096,
            max_string_bytes: 4096,
            max_list_len: 4096,
        }
    }
}

impl Limits {
    /// No size limits at all: only value rules (finite, ranges, ids) apply. Used by the
    /// JSON encoders to catch a sender's mistakes that JSON cannot carry (NaN becomes
    /// `null`), without imposing the receiver's size limits.
    pub const fn unbounded() -> Self {
        Limits {
            max_payload_bytes: usize::MAX,
            max_json_bytes: usize::MAX,
            max_image_side: u32::MAX,
            max_image_pixels: u64::MAX,
            max_grid_side: u32::MAX,
            max_grid_cells: u64::MAX,
            max_string_bytes: usize::MAX,
            max_list_len: usize::MAX,
        }
    }

    /// Checks an image size against `max_image_side` and `max_image_pixels`; zero sides
    /// are rejected. `field` names the image, e.g. `depth`.
    pub fn check_image(&self, field: &str, width: u32, height: u32) -> Result<(), WireError> {
        check_dims(field, width, height, self.max_image_side, self.max_image_pixels, "pixels")
    }

    /// Checks a grid size against `max_grid_side` and `max_grid_cells`.
    pub fn check_grid(&self, field: &str, width: u32, height: u32) -> Result<(), WireError> {
        check_dims(field, width, height, self.max_grid_side, self.max_grid_cells, "cells")
    }

    /// Checks a string's byte length against `max_string_bytes`.
    pub fn check_string(&self, field: &str, value: &str) -> Result<(), WireError> {
        if value.len() > self.max_string_bytes {
            return Err(WireError::TooLong {
                field: field.to_string(),
                len: value.len(),
                limit: self.max_string_bytes,
            });
        }
        Ok(())
    }

    /// Checks a list's length against `max_list_len`.
    pub fn check_list(&self, field: &str, len: usize) -> Result<(), WireError> {
        if len > self.max_list_len {
            return Err(WireError::TooLong {
                field: field.to_string(),
                len,
                limit: self.max_list_len,
            });
        }
        Ok(())
    }

    /// Checks a list of strings: its length and every entry's length.
    pub fn check_strings(&self, field: &str, values: &[String]) -> Result<(), WireError> {
        self.check_list(field, values.len())?;
        for (i, value) in values.iter().enumerate() {
            if value.len() > self.max_string_bytes {
                self.check_string(&format!("{field}[{i}]"), value)?;
            }
        }
        Ok(())
    }
}

fn check_dims(
    field: &str,
    width: u32,
    height: u32,
    max_side: u32,
    max_area: u64,
    unit: &str,
) -> Result<(), WireError> {
    for (name, side) in [("width", width), ("height", height)] {
        if side == 0 || side > max_side {
            return Err(WireError::out_of_range(
                format!("{field}.{name}"),
                side,
                format!("must be 1..={max_side} {unit}"),
            ));
        }
    }
    let area = u64::from(width) * u64::from(height);
    if area > max_area {
        return Err(WireError::out_of_range(
            format!("{field}.width x {field}.height"),
            format!("{width}x{height}"),
            format!("{area} {unit}, limit {max_area}"),
        ));
    }
    Ok(())
}

/// Rejects NaN and infinities; `field` is the full path of the value.
pub(crate) fn check_finite(field: &str, value: f64) -> Result<(), WireError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(WireError::NonFinite { field: field.to_string(), value })
    }
}

/// Requires a finite value that is zero or more.
pub(crate) fn check_non_negative(field: &str, value: f64) -> Result<(), WireError> {
    check_finite(field, value)?;
    if value < 0.0 {
        return Err(WireError::out_of_range(field, value, "must not be negative"));
    }
    Ok(())
}

/// Requires a finite value greater than zero.
pub(crate) fn check_positive(field: &str, value: f64) -> Result<(), WireError> {
    check_finite(field, value)?;
    if value <= 0.0 {
        return Err(WireError::out_of_range(field, value, "must be positive"));
    }
    Ok(())
}

/// Requires `got == expected` for an array whose shape is described by `shape`.
pub(crate) fn check_len(
    field: &str,
    got: usize,
    expected: u64,
    unit: &'static str,
    shape: impl FnOnce() -> String,
) -> Result<(), WireError> {
    if got as u64 != expected {
        return Err(WireError::ShapeMismatch {
            field: field.to_string(),
            expected,
            got: got as u64,
            unit,
            shape: shape(),
        });
    }
    Ok(())
}

/// Checks a robot id embedded in a message body with the key-expression rules.
pub(crate) fn check_robot_id(field: &str, id: &str) -> Result<(), WireError> {
    crate::keys::validate_id(id).map_err(|e| WireError::invalid(field, e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn image_limits_name_the_side() {
        let limits = Limits::default();
        let err = limits.check_image("depth", 0, 10).unwrap_err();
        assert_eq!(err.field(), Some("depth.width"));
        let err = limits.check_image("depth", 10, 4097).unwrap_err();
        assert_eq!(err.field(), Some("depth.height"));
        let small = Limits { max_image_pixels: 99, ..Limits::default() };
        assert!(small.check_image("color", 10, 10).is_err());
        assert!(small.check_image("color", 9, 11).is_ok());
    }

    #[test]
    fn strings_and_lists_are_bounded() {
        let limits = Limits { max_string_bytes: 3, max_list_len: 2, ..Limits::default() };
        assert!(limits.check_string("a", "abc").is_ok());
        assert_eq!(
            limits.check_string("a", "abcd"),
            Err(WireError::TooLong { field: "a".into(), len: 4, limit: 3 })
        );
        let err = limits.check_strings("names", &["x".into(), "long".into()]).unwrap_err();
        assert_eq!(err.field(), Some("names[1]"));
        let err = limits.check_strings("names", &["x".into(), "y".into(), "z".into()]);
        assert_eq!(err.unwrap_err().field(), Some("names"));
    }

    #[test]
    fn numeric_checks() {
        assert!(check_finite("f", 1.0).is_ok());
        assert!(matches!(check_finite("f", f64::NAN), Err(WireError::NonFinite { .. })));
        assert!(check_positive("f", 0.0).is_err());
        assert!(check_non_negative("f", 0.0).is_ok());
        assert!(check_non_negative("f", -1e-9).is_err());
    }

    #[test]
    fn limits_parse_from_partial_toml_like_json() {
        let limits: Limits = serde_json::from_str(r#"{"max_image_side": 8192}"#).unwrap();
        assert_eq!(limits.max_image_side, 8192);
        assert_eq!(limits.max_payload_bytes, Limits::default().max_payload_bytes);
    }
}
