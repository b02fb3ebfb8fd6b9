//! The RGB-D frame published on `lac/robot/{id}/rgbd` by a robot driver or the simulator.
//! Colour, depth and the optional ground-truth label image are aligned: all three have the
//! size of `header.intrinsics`, and pixel `(u, v)` is index `v * width + u` in each.

use crate::compact;
use crate::error::WireError;
use crate::geometry::{CameraIntrinsics, Pose3};
use crate::jpeg::jpeg_dimensions;
use crate::limits::{Limits, check_finite, check_len, check_positive, check_robot_id};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// `scale_m_per_unit` of millimetre depth.
pub const DEPTH_SCALE_MM: f32 = 0.001;
/// Largest accepted `scale_m_per_unit` (one metre per unit).
pub const MAX_DEPTH_SCALE: f32 = 1.0;

/// One aligned RGB-D capture with the robot's pose at capture time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RgbdFrame {
    pub header: FrameHeader,
    pub color: ColorImage,
    pub depth: DepthImage,
    /// Ground-truth instance labels (simulator only).
    #[serde(default)]
    pub labels: Option<LabelImage>,
    /// Ground-truth facts about visible objects (simulator only), e.g. sign text.
    #[serde(default)]
    pub annotations: Vec<Annotation>,
}

/// Who captured the frame, when, with which camera, from where.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrameHeader {
    pub robot_id: String,
    /// Increasing per robot; gaps mean dropped frames.
    pub seq: u64,
    /// Capture time in seconds on the robot's clock.
    pub stamp: f64,
    pub intrinsics: CameraIntrinsics,
    /// Camera optical frame -> base frame.
    pub camera_to_base: Pose3,
    /// Base frame -> world frame at `stamp`.
    pub base_in_world: Pose3,
}

/// How [`ColorImage::data`] is encoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ColorEncoding {
    /// Row-major `R, G, B` bytes, `width * height * 3` of them.
    Rgb8,
    /// A baseline or progressive JPEG of `width x height`.
    Jpeg,
}

/// The colour image.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ColorImage {
    pub width: u32,
    pub height: u32,
    pub encoding: ColorEncoding,
    #[serde(with = "serde_bytes")]
    pub data: Vec<u8>,
}

impl ColorImage {
    /// A raw RGB8 image (not validated).
    pub fn rgb8(width: u32, height: u32, data: Vec<u8>) -> Self {
        ColorImage { width, height, encoding: ColorEncoding::Rgb8, data }
    }

    /// A JPEG image (not validated).
    pub fn jpeg(width: u32, height: u32, data: Vec<u8>) -> Self {
        ColorImage { width, height, encoding: ColorEncoding::Jpeg, data }
    }

    /// Checks the size against `limits`, then the data against the size: the byte count
    /// for RGB8, the frame header for JPEG. `field` is the image's path, e.g. `color`.
    pub fn validate(&self, field: &str, limits: &Limits) -> Result<(), WireError> {
        limits.check_image(field, self.width, self.height)?;
        let (w, h) = (self.width, self.height);
        match self.encoding {
            ColorEncoding::Rgb8 => {
                let expected = u64::from(w) * u64::from(h) * 3;
                check_len(&format!("{field}.data"), self.data.len(), expected, "bytes", || {
                    format!("{w}x{h}x3")
                })
            }
            ColorEncoding::Jpeg => {
                let (jw, jh) = jpeg_dimensions(&self.data)
                    .map_err(|reason| WireError::invalid(format!("{field}.data"), reason))?;
                if (u32::from(jw), u32::from(jh)) != (w, h) {
                    return Err(WireError::invalid(
                        format!("{field}.data"),
                        format!("JPEG is {jw}x{jh}, {field} declares {w}x{h}"),
                    ));
                }
                Ok(())
            }
        }
    }
}

/// The depth image, aligned with the colour image.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DepthImage {
    pub width: u32,
    pub height: u32,
    pub data: DepthData,
}

/// Depth samples along the optical axis (z), row-major.
///
/// "No reading" is `0` for `U16`; `0`, NaN or `+inf` for `F32`. Negative depths are
/// rejected by validation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DepthData {
    /// Integer depth: metres = value * `scale_m_per_unit` ([`DEPTH_SCALE_MM`] for millimetres).
    U16 {
        scale_m_per_unit: f32,
        #[serde(with = "compact::u16s")]
        values: Vec<u16>,
    },
    /// Depth in metres.
    F32 {
        #[serde(with = "compact::f32s")]
        metres: Vec<f32>,
    },
}

impl DepthImage {
    /// Millimetre depth (not validated).
    pub fn millimetres(width: u32, height: u32, values: Vec<u16>) -> Self {
        DepthImage {
            width,
            height,
            data: DepthData::U16 { scale_m_per_unit: DEPTH_SCALE_MM, values },
        }
    }

    /// Metre depth (not validated).
    pub fn metres(width: u32, height: u32, metres: Vec<f32>) -> Self {
        DepthImage { width, height, data: DepthData::F32 { metres } }
    }

    /// Number of samples stored.
    pub fn len(&self) -> usize {
        match &self.data {
            DepthData::U16 { values, .. } => values.len(),
            DepthData::F32 { metres } => metres.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Depth of sample `index` in metres, or `None` for "no reading" or out of bounds.
    pub fn depth_m(&self, index: usize) -> Option<f32> {
        match &self.data {
            DepthData::U16 { scale_m_per_unit, values } => match values.get(index) {
                Some(0) | None => None,
                Some(v) => Some(f32::from(*v) * scale_m_per_unit),
            },
            DepthData::F32 { metres } => {
                metres.get(index).copied().filter(|d| d.is_finite() && *d > 0.0)
            }
        }
    }

    /// Checks the size, the sample count and the depth scale; rejects negative depths.
    pub fn validate(&self, field: &str, limits: &Limits) -> Result<(), WireError> {
        limits.check_image(field, self.width, self.height)?;
        let (w, h) = (self.width, self.height);
        let expected = u64::from(w) * u64::from(h);
        match &self.data {
            DepthData::U16 { scale_m_per_unit, values } => {
                let scale_field = format!("{field}.scale_m_per_unit");
                check_positive(&scale_field, f64::from(*scale_m_per_unit))?;
                if *scale_m_per_unit > MAX_DEPTH_SCALE {
                    return Err(WireError::out_of_range(
                        scale_field,
                        scale_m_per_unit,
                        format!("at most {MAX_DEPTH_SCALE} m per unit"),
                    ));
                }
                check_len(&format!("{field}.values"), values.len(), expected, "values", || {
                    format!("{w}x{h}")
                })
            }
            DepthData::F32 { metres } => {
                check_len(&format!("{field}.metres"), metres.len(), expected, "values", || {
                    format!("{w}x{h}")
                })?;
                if let Some(i) = metres.iter().position(|d| *d < 0.0) {
                    return Err(WireError::out_of_range(
                        format!("{field}.metres[{i}]"),
                        metres[i],
                        "depth must not be negative",
                    ));
                }
                Ok(())
            }
        }
    }
}

/// Per-pixel instance ids and the label of each instance (simulator ground truth).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LabelImage {
    pub width: u32,
    pub height: u32,
    /// Row-major instance id per pixel; `0` means no instance.
    #[serde(with = "compact::u16s")]
    pub ids: Vec<u16>,
    /// One entry per instance id used in `ids` (ids unique, never `0`).
    pub names: Vec<InstanceLabel>,
}

/// The semantic label of one instance id.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct InstanceLabel {
    pub id: u16,
    pub label: String,
}

impl LabelImage {
    /// The label of an instance id, if it has one.
    pub fn label_of(&self, id: u16) -> Option<&str> {
        self.names.iter().find(|n| n.id == id).map(|n| n.label.as_str())
    }

    /// Checks the size and id count, that names are bounded with unique non-zero ids,
    /// and that every non-zero id in the image has a name.
    pub fn validate(&self, field: &str, limits: &Limits) -> Result<(), WireError> {
        limits.check_image(field, self.width, self.height)?;
        let (w, h) = (self.width, self.height);
        let expected = u64::from(w) * u64::from(h);
        check_len(&format!("{field}.ids"), self.ids.len(), expected, "ids", || format!("{w}x{h}"))?;
        limits.check_list(&format!("{field}.names"), self.names.len())?;
        let mut named = vec![false; usize::from(u16::MAX) + 1];
        for (i, name) in self.names.iter().enumerate() {
            if name.id == 0 {
                return Err(WireError::invalid(
                    format!("{field}.names[{i}].id"),
                    "id 0 is reserved for pixels without an instance",
                ));
            }
            if std::mem::replace(&mut named[usize::from(name.id)], true) {
                return Err(WireError::invalid(
                    format!("{field}.names[{i}].id"),
                    format!("id {} is listed twice", name.id),
                ));
            }
            limits.check_string(&format!("{field}.names[{i}].label"), &name.label)?;
        }
        if let Some(i) = self.ids.iter().position(|id| *id != 0 && !named[usize::from(*id)]) {
            return Err(WireError::invalid(
                format!("{field}.ids[{i}]"),
                format!("instance id {} has no entry in {field}.names", self.ids[i]),
            ));
        }
        Ok(())
    }
}

/// A fact about one object in view, e.g. `{label: "sign", attributes: {text: "WET FLOOR"}}`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Annotation {
    /// Instance id in the label image (`0` if the object has none).
    pub instance_id: u16,
    pub label: String,
    #[serde(default)]
    pub attributes: BTreeMap<String, String>,
}

impl Annotation {
    /// Checks the label and attribute counts and lengths.
    pub fn validate(&self, field: &str, limits: &Limits) -> Result<(), WireError> {
        limits.check_string(&format!("{field}.label"), &self.label)?;
        limits.check_list(&format!("{field}.attributes"), self.attributes.len())?;
        for (key, value) in &self.attributes {
            limits.check_string(&format!("{field}.attributes key"), key)?;
            limits.check_string(&format!("{field}.attributes.{key}"), value)?;
        }
        Ok(())
    }
}

/// Validates a list of annotations: its length and every entry.
pub(crate) fn validate_annotations(
    field: &str,
    annotations: &[Annotation],
    limits: &Limits,
) -> Result<(), WireError> {
    limits.check_list(field, annotations.len())?;
    for (i, annotation) in annotations.iter().enumerate() {
        annotation.validate(&format!("{field}[{i}]"), limits)?;
    }
    Ok(())
}

impl FrameHeader {
    /// Checks the robot id, the stamp, the intrinsics and both poses.
    pub fn validate(&self, field: &str, limits: &Limits) -> Result<(), WireError> {
        check_robot_id(&format!("{field}.robot_id"), &self.robot_id)?;
        check_finite(&format!("{field}.stamp"), self.stamp)?;
        self.intrinsics.validate(&format!("{field}.intrinsics"), limits)?;
        self.camera_to_base.validate(&format!("{field}.camera_to_base"))?;
        self.base_in_world.validate(&format!("{field}.base_in_world"))
    }
}

impl RgbdFrame {
    /// Checks the header, that colour, depth and labels have the intrinsics' size, each
    /// image's own shape, and the annotations.
    pub fn validate(&self, limits: &Limits) -> Result<(), WireError> {
        self.header.validate("header", limits)?;
        let k = &self.header.intrinsics;
        let same_size = |field: &str, width: u32, height: u32| {
            for (name, got, expected) in [("width", width, k.width), ("height", height, k.height)] {
                if got != expected {
                    return Err(WireError::ShapeMismatch {
                        field: format!("{field}.{name}"),
                        expected: u64::from(expected),
                        got: u64::from(got),
                        unit: "pixels",
                        shape: format!("header.intrinsics.{name}"),
                    });
                }
            }
            Ok(())
        };
        same_size("color", self.color.width, self.color.height)?;
        self.color.validate("color", limits)?;
        same_size("depth", self.depth.width, self.depth.height)?;
        self.depth.validate("depth", limits)?;
        if let Some(labels) = &self.labels {
            same_size("labels", labels.width, labels.height)?;
            labels.validate("labels", limits)?;
        }
        validate_annotations("annotations", &self.annotations, limits)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(w: u32, h: u32) -> RgbdFrame {
        let n = (w * h) as usize;
        RgbdFrame {
            header: FrameHeader {
                robot_id: "go1".into(),
                seq: 3,
                stamp: 1.5,
                intrinsics: CameraIntrinsics::from_hfov(w, h, 1.2),
                camera_to_base: Pose3::identity(),
                base_in_world: Pose3::from_xyz_yaw(1.0, 2.0, 0.0, 0.3),
            },
            color: ColorImage::rgb8(w, h, vec![7; n * 3]),
            depth: DepthImage::millimetres(w, h, vec![1500; n]),
            labels: Some(LabelImage {
                width: w,
                height: h,
                ids: vec![0; n],
                names: vec![InstanceLabel { id: 4, label: "door".into() }],
            }),
            annotations: vec![Annotation {
                instance_id: 4,
                label: "door".into(),
                attributes: BTreeMap::from([("state".into(), "closed".into())]),
            }],
        }
    }

    fn field_of(frame: &RgbdFrame) -> String {
        frame.validate(&Limits::default()).unwrap_err().field().unwrap_or("").to_string()
    }

    #[test]
    fn a_consistent_frame_is_valid() {
        assert_eq!(frame(4, 3).validate(&Limits::default()), Ok(()));
    }

    #[test]
    fn color_byte_count_error_names_the_shape() {
        let mut f = frame(640, 480);
        f.color.data.truncate(12);
        let err = f.validate(&Limits::default()).unwrap_err();
        assert_eq!(err.to_string(), "color.data: expected 921600 bytes (640x480x3), got 12");
    }

    #[test]
    fn sizes_must_match_the_intrinsics() {
        let mut f = frame(4, 3);
        f.depth.width = 3;
        assert_eq!(field_of(&f), "depth.width");
        let mut f = frame(4, 3);
        f.labels.as_mut().unwrap().height = 4;
        assert_eq!(field_of(&f), "labels.height");
        let mut f = frame(4, 3);
        f.color.width = 8;
        assert_eq!(field_of(&f), "color.width");
    }

    #[test]
    fn depth_shape_scale_and_sign() {
        let mut f = frame(4, 3);
        f.depth = DepthImage::millimetres(4, 3, vec![1; 11]);
        assert_eq!(field_of(&f), "depth.values");
        f.depth = DepthImage {
            width: 4,
            height: 3,
            data: DepthData::U16 { scale_m_per_unit: 0.0, values: vec![1; 12] },
        };
        assert_eq!(field_of(&f), "depth.scale_m_per_unit");
        f.depth = DepthImage {
            width: 4,
            height: 3,
            data: DepthData::U16 { scale_m_per_unit: f32::NAN, values: vec![1; 12] },
        };
        assert_eq!(field_of(&f), "depth.scale_m_per_unit");
        let mut metres = vec![1.0; 12];
        metres[5] = -0.5;
        f.depth = DepthImage::metres(4, 3, metres.clone());
        assert_eq!(field_of(&f), "depth.metres[5]");
        metres[5] = f32::NAN;
        metres[6] = f32::INFINITY;
        metres[7] = 0.0;
        f.depth = DepthImage::metres(4, 3, metres);
        assert_eq!(f.validate(&Limits::default()), Ok(()));
        assert_eq!(f.depth.depth_m(5), None);
        assert_eq!(f.depth.depth_m(6), None);
        assert_eq!(f.depth.depth_m(7), None);
        assert_eq!(f.depth.depth_m(0), Some(1.0));
        assert_eq!(f.depth.depth_m(12), None);
        let mm = DepthImage::millimetres(2, 1, vec![0, 1500]);
        assert_eq!(mm.depth_m(0), None);
        assert!((mm.depth_m(1).unwrap() - 1.5).abs() < 1e-6);
    }

    #[test]
    fn label_ids_must_be_named() {
        let mut f = frame(4, 3);
        f.labels.as_mut().unwrap().ids[7] = 4;
        assert_eq!(f.validate(&Limits::default()), Ok(()));
        f.labels.as_mut().unwrap().ids[9] = 5;
        assert_eq!(field_of(&f), "labels.ids[9]");
        let mut f = frame(4, 3);
        f.labels.as_mut().unwrap().names.push(InstanceLabel { id: 4, label: "x".into() });
        assert_eq!(field_of(&f), "labels.names[1].id");
        let mut f = frame(4, 3);
        f.labels.as_mut().unwrap().names[0].id = 0;
        assert_eq!(field_of(&f), "labels.names[0].id");
        let mut f = frame(4, 3);
        f.labels.as_mut().unwrap().ids.pop();
        assert_eq!(field_of(&f), "labels.ids");
        assert_eq!(frame(4, 3).labels.unwrap().label_of(4), Some("door"));
    }

    #[test]
    fn header_fields_are_checked() {
        let mut f = frame(4, 3);
        f.header.base_in_world.translation[1] = f64::INFINITY;
        assert_eq!(field_of(&f), "header.base_in_world.translation[1]");
        let mut f = frame(4, 3);
        f.header.intrinsics.fx = -1.0;
        assert_eq!(field_of(&f), "header.intrinsics.fx");
        let mut f = frame(4, 3);
        f.header.stamp = f64::NAN;
        assert_eq!(field_of(&f), "header.stamp");
        let mut f = frame(4, 3);
        f.header.robot_id = "go/1".into();
        assert_eq!(field_of(&f), "header.robot_id");
        let mut f = frame(4, 3);
        f.header.camera_to_base.rotation = [0.9, 0.0, 0.0, 0.0];
        assert_eq!(field_of(&f), "header.camera_to_base.rotation");
    }

    #[test]
    fn annotations_are_bounded() {
        let limits = Limits { max_string_bytes: 8, max_list_len: 2, ..Limits::default() };
        let mut f = frame(4, 3);
        f.annotations[0].attributes.insert("text".into(), "WET FLOOR!".into());
        let err = f.validate(&limits).unwrap_err();
        assert_eq!(err.field(), Some("annotations[0].attributes.text"));
        let mut f = frame(4, 3);
        f.annotations = vec![Annotation::default(); 3];
        assert_eq!(f.validate(&limits).unwrap_err().field(), Some("annotations"));
    }

    #[test]
    fn jpeg_color_size_is_checked_from_its_header() {
        let sof = |w: u16, h: u16| {
            let mut d = vec![0xFF, 0xD8, 0xFF, 0xC0, 0x00, 0x08, 0x08];
            d.extend(h.to_be_bytes());
            d.extend(w.to_be_bytes());
            d.push(3);
            d
        };
        let mut f = frame(4, 3);
        f.color = ColorImage::jpeg(4, 3, sof(4, 3));
        assert_eq!(f.validate(&Limits::default()), Ok(()));
        f.color = ColorImage::jpeg(4, 3, sof(8, 3));
        assert_eq!(field_of(&f), "color.data");
        f.color = ColorImage::jpeg(4, 3, vec![1, 2, 3]);
        assert_eq!(field_of(&f), "color.data");
    }
}
