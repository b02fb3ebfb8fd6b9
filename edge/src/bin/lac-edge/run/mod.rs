//! `lac-edge run`: the onboard process. A thin zenoh/tokio shell feeds frames, cloud
//! replies, goals and liveliness changes to the deterministic edge core on one thread and
//! publishes what it returns; an optional local HTTP endpoint serves its status.

pub mod clock;
pub mod cloud_query;
pub mod config;
pub mod core_loop;
pub mod events;
pub mod http;
pub mod latest;
pub mod metrics;
pub mod segmenter;
pub mod shell;
pub mod snapshots;
pub mod status_feed;
pub mod warn_limit;
