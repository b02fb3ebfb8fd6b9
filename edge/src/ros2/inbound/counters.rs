//! Counts of what the frame assembler dropped and why, for status and replay summaries.

use serde::{Deserialize, Serialize};

/// Messages or pairs the assembler could not turn into frames, by reason.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct AssemblerCounters {
    /// Frames completed.
    pub frames: u64,
    /// Colour or depth images that found no partner within the pair tolerance.
    pub unpaired: u64,
    /// Images older than the last frame emitted (out of order or duplicate).
    pub stale: u64,
    /// Pairs dropped because no pose could be found at their stamp.
    pub no_pose: u64,
    /// Pairs dropped because no (matching) camera info arrived.
    pub no_camera_info: u64,
    /// Images with an unsupported encoding or undecodable bytes.
    pub bad_encoding: u64,
    /// Transforms, odometry or camera infos with unusable numbers.
    pub bad_pose: u64,
}
