//! The offboard half of LaC: answers robots' keyframe queries with hazard reports
//! produced by a vision-language model (or, in simulation, a scene oracle), logs every
//! outcome durably, and serves an HTTP API with a live dashboard.
//!
//! Layers: [`vlm`] (OpenAI-compatible client), [`reason`] (the `openai` backend here;
//! prompts, parsing and the other backends behind [`reason::Reasoner`] /
//! [`reason::SyncReasoner`] from `lac-reason`), [`schedule`] (one cycle in flight per
//! robot), [`store`] (report log), [`state`] (live, bounded fleet view), [`intake`]
//! (the query path's decisions, no I/O), [`http`] (API and dashboard), [`service`] (the
//! zenoh shell), [`config`], [`seconds`], [`metrics`].

pub mod config;
pub mod http;
pub mod intake;
pub mod metrics;
pub mod reason;
pub mod schedule;
pub mod seconds;
pub mod service;
pub mod state;
pub mod store;
pub mod vlm;
