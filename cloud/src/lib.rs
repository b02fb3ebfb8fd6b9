//! The offboard half of LaC: answers robots' keyframe queries with hazard reports
//! produced by a vision-language model (or a simulation oracle).

pub mod metrics;
pub mod reason;
pub mod store;
pub mod vlm;
