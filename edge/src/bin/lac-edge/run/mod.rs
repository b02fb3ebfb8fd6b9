//! `lac-edge run`: the onboard process. A thin zenoh/tokio shell feeds frames, cloud
//! replies, goals and liveliness changes to the deterministic edge core on one thread and
//! publishes what it returns.

pub mod clock;
pub mod cloud_query;
pub mod config;
pub mod core_loop;
pub mod events;
pub mod latest;
pub mod segmenter;
pub mod shell;
pub mod snapshots;
pub mod warn_limit;
