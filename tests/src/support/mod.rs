//! The helper modules behind the crate's root re-exports.

pub mod cargo_bin;
pub mod http;
pub mod ports;
pub mod process;
pub mod venv;
pub mod wait;
