//! The HTTP face of the cloud (axum): health, Prometheus metrics, the robots/reports
//! API, keyframe and cost-map images, `POST /api/v1/reason` for clients without zenoh,
//! and the live dashboard at `/`. Optional bearer token on everything but `/healthz`.

pub mod api;
pub mod auth;
pub mod costmap_image;
pub mod dashboard;

pub use api::{AppState, router};
