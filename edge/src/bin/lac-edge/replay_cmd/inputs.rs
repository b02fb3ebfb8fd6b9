//! Which recording `--input` names (a TUM RGB-D folder, a rosbag2 MCAP, a LaC recording)
//! and the replay input stream of each, errors as `anyhow` with the file named.

use std::path::Path;

use anyhow::{Context, bail};
use lac_edge::replay::ReplayInput;
use lac_edge::replay::rosbag2::{Rosbag2Reader, is_rosbag2_mcap};
use lac_edge::replay::tum::TumSequence;
use lac_edge::replay::tum_frames::tum_inputs;
use lac_edge::ros2::inbound::AssemblerConfig;

/// The kinds of recording replay reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputKind {
    Tum,
    Rosbag2,
    /// A recording `lac-edge run --record` or the simulator wrote.
    Lac,
}

impl InputKind {
    pub fn name(self) -> &'static str {
        match self {
            InputKind::Tum => "tum",
            InputKind::Rosbag2 => "rosbag2",
            InputKind::Lac => "lac",
        }
    }
}

/// Detects the kind of recording at `path`.
pub fn detect(path: &Path) -> anyhow::Result<InputKind> {
    if path.is_dir() {
        if path.join("rgb.txt").is_file() {
            return Ok(InputKind::Tum);
        }
        bail!("{} is a folder without rgb.txt: not a TUM RGB-D sequence", path.display());
    }
    if !path.is_file() {
        bail!("--input {} does not exist", path.display());
    }
    // LaC recordings are checked first: they carry ROS 2 channels too.
    if lac_edge::replay::lac_mcap::is_lac_recording(path).unwrap_or(false) {
        return Ok(InputKind::Lac);
    }
    if is_rosbag2_mcap(path) {
        return Ok(InputKind::Rosbag2);
    }
    bail!(
        "{} is neither a TUM RGB-D folder, a LaC recording nor a rosbag2 MCAP (profile `ros2`)",
        path.display()
    )
}

/// A boxed stream of replay inputs with errors as `anyhow`.
pub type Inputs<'a> = Box<dyn Iterator<Item = anyhow::Result<ReplayInput>> + 'a>;

/// Opens a TUM sequence.
pub fn open_tum(path: &Path) -> anyhow::Result<TumSequence> {
    TumSequence::open(path).with_context(|| format!("opening TUM sequence {}", path.display()))
}

/// The inputs of a TUM sequence.
pub fn tum_stream<'a>(seq: &'a TumSequence, robot_id: &'a str, k: [f64; 4]) -> Inputs<'a> {
    Box::new(tum_inputs(seq, robot_id, k).map(|r| r.map_err(anyhow::Error::from)))
}

/// Opens a rosbag2 MCAP.
pub fn open_rosbag2(path: &Path, config: AssemblerConfig) -> anyhow::Result<Rosbag2Reader> {
    Ok(Rosbag2Reader::open(path, config)?)
}
