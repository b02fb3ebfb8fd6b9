//! Parsers of the TUM RGB-D text files: image lists (`timestamp filename`) and the
//! ground-truth trajectory (`timestamp tx ty tz qx qy qz qw`), `#` lines being comments.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};

use super::error::TumError;

/// One line of `rgb.txt` or `depth.txt`: a time stamp (s) and a file relative to the folder.
#[derive(Debug, Clone, PartialEq)]
pub struct StampedFile {
    pub stamp: f64,
    pub file: String,
}

/// One line of `groundtruth.txt`: the camera pose in the world at a time stamp (s).
#[derive(Debug, Clone, PartialEq)]
pub struct StampedPose {
    pub stamp: f64,
    pub pose: Isometry3<f64>,
}

/// Non-comment, non-blank lines with their 1-based line numbers.
fn content_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines()
        .enumerate()
        .map(|(i, line)| (i + 1, line.trim()))
        .filter(|(_, line)| !line.is_empty() && !line.starts_with('#'))
}

fn malformed(file: &str, line: usize, reason: impl Into<String>, text: &str) -> TumError {
    TumError::Malformed {
        file: file.to_owned(),
        line,
        reason: reason.into(),
        text: text.to_owned(),
    }
}

fn parse_number(
    field: &str,
    what: &str,
    file: &str,
    line: usize,
    text: &str,
) -> Result<f64, TumError> {
    match field.parse::<f64>() {
        Ok(value) if value.is_finite() => Ok(value),
        _ => Err(malformed(file, line, format!("{what} {field:?} is not a finite number"), text)),
    }
}

/// Parses an image list; `file` names the list in errors.
pub fn parse_image_list(text: &str, file: &str) -> Result<Vec<StampedFile>, TumError> {
    content_lines(text)
        .map(|(line, content)| {
            let fields: Vec<&str> = content.split_whitespace().collect();
            let [stamp, name] = fields[..] else {
                return Err(malformed(file, line, "expected `timestamp filename`", content));
            };
            Ok(StampedFile {
                stamp: parse_number(stamp, "time stamp", file, line, content)?,
                file: name.to_owned(),
            })
        })
        .collect()
}

/// Parses a ground-truth trajectory; `file` names it in errors.
pub fn parse_groundtruth(text: &str, file: &str) -> Result<Vec<StampedPose>, TumError> {
    const NAMES: [&str; 8] = ["timestamp", "tx", "ty", "tz", "qx", "qy", "qz", "qw"];
    content_lines(text)
        .map(|(line, content)| {
            let fields: Vec<&str> = content.split_whitespace().collect();
            if fields.len() != NAMES.len() {
                return Err(malformed(
                    file,
                    line,
                    format!("expected 8 fields `{}`, found {}", NAMES.join(" "), fields.len()),
                    content,
                ));
            }
            let mut v = [0.0; 8];
            for (slot, (field, name)) in v.iter_mut().zip(fields.iter().zip(NAMES)) {
                *slot = parse_number(field, name, file, line, content)?;
            }
            let q = Quaternion::new(v[7], v[4], v[5], v[6]);
            let norm = q.norm();
            if !norm.is_finite() || norm < 1e-9 {
                return Err(malformed(file, line, "rotation quaternion has no length", content));
            }
            Ok(StampedPose {
                stamp: v[0],
                pose: Isometry3::from_parts(
                    Translation3::new(v[1], v[2], v[3]),
                    UnitQuaternion::from_quaternion(q),
                ),
            })
        })
        .collect()
}
