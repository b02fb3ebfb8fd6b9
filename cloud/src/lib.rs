//! The offboard half of LaC: answers robots' keyframe queries with hazard reports
//! produced by a vision-language model (or a simulation oracle).

pub mod config;
pub mod http;
pub mod metrics;
pub mod reason;
pub mod schedule;
pub mod service;
pub mod state;
pub mod store;
pub mod vlm;
