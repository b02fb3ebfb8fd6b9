//! `lac-edge run`: the onboard process. A thin zenoh/tokio shell turns samples into the
//! edge node's inputs on one thread and its actions into puts, queries and snapshot
//! writes; an optional local HTTP endpoint serves its status.

pub mod cloud_query;
pub mod config;
mod config_sections;
pub mod events;
pub mod http;
pub mod metrics;
pub mod node_loop;
pub mod ros2;
pub mod segmenter;
pub mod shell;
pub mod snapshots;
pub mod status_feed;
