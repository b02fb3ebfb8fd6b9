//! Types every LaC process agrees on: the wire messages exchanged over zenoh, their
//! codecs and size limits, the key expressions, and configuration shared by edge,
//! cloud and simulator. Nothing here performs I/O beyond encoding and decoding, except
//! the opt-in `process` module.
//!
//! # The wire
//!
//! Keys are built by [`KeySpace`] (prefix `lac` by default, configurable, may have several
//! chunks such as `site1/lac`); ids are validated by [`RobotId`] (1..=64 bytes, no
//! `/ * $ ? #`, whitespace or control characters).
//!
//! | key | from -> to | type | encoding |
//! | --- | --- | --- | --- |
//! | `lac/robot/{id}/rgbd` | driver/sim -> edge | [`RgbdFrame`] | binary envelope, kind 1 |
//! | `lac/robot/{id}/cmd_vel` | edge -> driver/sim | [`VelocityCommand`] | binary envelope, kind 4 |
//! | `lac/robot/{id}/costmap` | edge -> any | [`CostMapMsg`] | binary envelope, kind 3 |
//! | `lac/robot/{id}/hazards` | edge -> any | [`ActiveHazards`] | JSON |
//! | `lac/robot/{id}/status` | edge -> any | [`EdgeStatus`] | JSON |
//! | `lac/robot/{id}/goal` | any -> edge | [`Goal`] | JSON |
//! | `lac/cloud/reason/{id}` | edge -> cloud, `get` | [`KeyframeRequest`] -> [`HazardReport`] | binary envelope, kind 2 -> JSON |
//! | `lac/health/edge/{id}`, `lac/health/cloud/{id}` | liveliness tokens | — | — |
//!
//! A `get` on `lac/cloud/reason/{id}` that no cloud answers yields zero replies and no
//! error: treat it as "cloud unavailable". Clouds serve `lac/cloud/reason/**`.
//!
//! ## Binary envelope
//!
//! ```text
//! offset  size  content
//! 0       4     magic "LAC\0"
//! 4       2     format version, u16 little-endian (FORMAT_VERSION = 1)
//! 6       1     message kind (1 frame, 2 keyframe, 3 cost map, 4 velocity command)
//! 7       ..    postcard body: the message's fields in declaration order
//! ```
//!
//! Postcard writes unsigned integers as LEB128 varints (signed ones zigzag first),
//! `f32`/`f64` as little-endian IEEE 754, strings and byte strings as a varint length
//! then the bytes, `Option` as a 0/1 tag then the value, enums as a varint variant index
//! then the variant's fields, lists and maps as a varint count then the entries. The bulky
//! arrays — colour and JPEG bytes, depth `u16`/`f32` values, label ids, cost-map cells —
//! are one byte string each holding the values little-endian, so a 640x480 frame with
//! RGB8 colour and millimetre depth costs 5 bytes a pixel plus a header of a few
//! hundred bytes at most. Trailing bytes after the body are an error.
//!
//! ## JSON messages
//!
//! Hazard reports, status, hazards and goals are JSON objects with a top-level
//! `"format_version"` key written first. On input the key is optional (absent means the
//! current version), so the [`HazardReport`] contract of DESIGN.md parses as written;
//! another version is rejected. JSON cannot carry NaN or infinities, so the JSON encoders
//! validate value rules before writing ([`codec::encode_json`]).
//!
//! ## Limits and errors
//!
//! Every decoder takes [`Limits`] (defaults: 64 MiB binary payload, 1 MiB JSON, images up
//! to 4096 x 4096, grids up to 16 Mi cells, strings 4096 bytes, lists 4096 entries),
//! checks the payload size before parsing, then validates the decoded message: shapes
//! (`width * height * channels == bytes`; colour, depth and labels the size of the
//! intrinsics; every label id named), ranges (positive focal lengths, depth scale in
//! (0, 1] m, unit quaternions, cost values -1..=100, anxiety 1..=3), finiteness, id
//! syntax and lengths. Failures are a [`WireError`] naming the field, e.g.
//! `color.data: expected 921600 bytes (640x480x3), got 12` or
//! `header.base_in_world.translation[1] = NaN is not finite`. Decoding never panics, and
//! since postcard checks every declared length against the bytes left, memory use is
//! bounded by a small multiple of the payload size whatever the lengths claim.
//!
//! ## Conventions
//!
//! Metres, seconds, radians; right-handed frames; world and base z-up (base x forward);
//! camera optical frame x right, y down, z forward. Quaternions are `[w, x, y, z]`.
//! `camera_to_base` maps camera points into the base frame, `base_in_world` base points
//! into the world ([`Pose3`]). Image pixel `(u, v)` and grid cell `(col, row)` are at
//! index `v * width + u` / `row * width + col`; grid row 0 is the lowest y.
//!
//! ## Features
//!
//! - default: no transport dependency.
//! - `zenoh`: `ZenohSettings::to_config` builds a `zenoh::Config` (zenoh 1.x, tcp
//!   transport only).
//! - `zenoh-tls`: adds zenoh's TLS transport.
//! - `process`: the I/O half of [`process`], what every binary shares around its work (logging set-up,
//!   shutdown signals, warning throttling, opening the zenoh session); the one module
//!   here that touches the process and the network.
//!
//! ```
//! use lac_shared::{Limits, VelocityCommand};
//!
//! let cmd = VelocityCommand { stamp: 1.0, linear_x: 0.3, linear_y: 0.0, angular_z: 0.1 };
//! let bytes = cmd.encode().unwrap();
//! assert_eq!(&bytes[..4], b"LAC\0");
//! assert_eq!(VelocityCommand::decode(&bytes, &Limits::default()), Ok(cmd));
//! ```

pub mod cmd;
pub mod codec;
mod compact;
pub mod config_keys;
pub mod costmap;
pub mod error;
pub mod frame;
pub mod geometry;
pub mod goal;
pub mod hazards;
pub mod jpeg;
pub mod keyframe;
pub mod keys;
pub mod label;
pub mod limits;
pub mod process;
pub mod report;
pub mod ros2;
pub mod status;
pub mod zenoh_config;

pub use cmd::VelocityCommand;
pub use codec::{AnyBinary, BinaryMessage, FORMAT_VERSION, JsonMessage, MessageKind};
pub use config_keys::{Renamed, RenamedKeyError, check_renamed};
pub use costmap::CostMapMsg;
pub use error::{ReportError, WireError};
pub use frame::{
    Annotation, ColorEncoding, ColorImage, DepthData, DepthImage, FrameHeader, InstanceLabel,
    LabelImage, RgbdFrame,
};
pub use geometry::{CameraIntrinsics, Pose2, Pose3};
pub use goal::Goal;
pub use hazards::ActiveHazards;
pub use keyframe::KeyframeRequest;
pub use keys::{KeyError, KeySpace, ParsedKey, RobotId, RobotTopic};
pub use label::{HazardLabel, MAX_LABEL_CHARS, normalize_label};
pub use limits::Limits;
pub use report::{Hazard, HazardReport};
pub use status::{CloudLink, EdgeStatus, MapSummary};
pub use zenoh_config::{ConfigError, ZenohMode, ZenohSettings};
