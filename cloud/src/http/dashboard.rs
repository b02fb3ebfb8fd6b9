//! The dashboard page served at `/`: one self-contained HTML file (no external assets)
//! whose script polls the API and draws robots, keyframes, hazards and cost maps.

/// The page.
pub const PAGE: &str = include_str!("../../assets/dashboard.html");
