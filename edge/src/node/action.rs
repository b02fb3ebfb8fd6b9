//! What the node asks its shell to do: publish bytes on a topic, send a keyframe query,
//! hand a snapshot to the writer, share the status with local readers.

use lac_shared::EdgeStatus;

use crate::map::MapSnapshot;

/// The edge's outgoing topics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Topic {
    CmdVel,
    Costmap,
    Hazards,
    Status,
}

impl Topic {
    /// The topic's name in logs and key expressions.
    pub fn name(self) -> &'static str {
        match self {
            Topic::CmdVel => "cmd_vel",
            Topic::Costmap => "costmap",
            Topic::Hazards => "hazards",
            Topic::Status => "status",
        }
    }
}

/// One status publish as local readers (the HTTP endpoint) see it: the status and the
/// exact JSON sent on the status and hazards topics.
#[derive(Debug, Clone, PartialEq)]
pub struct StatusShare {
    pub status: EdgeStatus,
    pub status_json: Vec<u8>,
    pub hazards_json: Vec<u8>,
}

/// One thing to do, in the order given.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// Put `payload` on `topic`; report a failure with [`super::Input::PublishFailed`].
    Publish { topic: Topic, payload: Vec<u8> },
    /// Query the cloud with the encoded keyframe `seq`; report how it ended with
    /// [`super::Input::QueryEnded`].
    SendKeyframeQuery { seq: u64, payload: Vec<u8> },
    /// Offer a periodic snapshot to the writer; report whether it took it with
    /// [`super::Input::SnapshotOffered`] and the write with [`super::Input::SnapshotWritten`].
    OfferSnapshot(Box<MapSnapshot>),
    /// Write `last` (if any) after everything queued, wait for the writer, and report
    /// every write with [`super::Input::SnapshotWritten`].
    FinishSnapshots { last: Option<Box<MapSnapshot>> },
    /// Replace what local readers see.
    ShareStatus(Box<StatusShare>),
}
