//! The offboard half of LaC: answers robots' keyframe queries with hazard reports
//! produced by a vision-language model (or, in simulation, a scene oracle), logs every
//! outcome durably, and serves an HTTP API with a live dashboard.
//!
//! Layers: [`vlm`] (OpenAI-compatible client), [`reason`] (prompts, parsing, backends
//! behind [`reason::Reasoner`] / [`reason::SyncReasoner`]), [`schedule`] (one cycle in
//! flight per robot), [`store`] (report log), [`state`] (live fleet view), [`http`]
//! (API and dashboard), [`service`] (the zenoh shell), [`config`], [`metrics`].

pub mod config;
pub mod http;
pub mod metrics;
pub mod reason;
pub mod schedule;
pub mod service;
pub mod state;
pub mod store;
pub mod vlm;
