//! The edge protocol as a library state machine with no I/O of its own: wire bytes,
//! query outcomes, liveliness changes and ticks go in with their arrival times; actions
//! (publish, query, write a snapshot) come out for a shell to carry out. An optional
//! recording hands copies of the core's inputs and outputs to its own writer thread.

pub mod action;
pub mod config;
pub mod edge_node;
pub mod input;
pub mod latest;
pub mod payload_gate;
pub mod query_replies;
pub mod restore;
pub mod robot_clock;
pub mod timers;

mod cloud_tokens;
mod frame_input;
mod query_input;
mod recording;
mod status_output;

pub use action::{Action, StatusShare, Topic};
pub use config::{NodeConfig, Periods};
pub use edge_node::EdgeNode;
pub use edge_node::RECORD_DROPPED;
pub use input::{Input, QueryOutcome, SnapshotWrite};
pub use latest::LatestSlot;
pub use payload_gate::PayloadGate;
pub use query_replies::ReplyCollector;
pub use restore::{RestoreOutcome, StoredSnapshot, restore_stored};
pub use robot_clock::RobotClock;
