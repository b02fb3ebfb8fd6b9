//! Readers for recorded RGB-D runs that the edge can replay offline: each yields colour,
//! depth and pose frames in time order, decoded lazily one frame at a time.

pub mod input;
pub mod lac_mcap;
pub mod tum;

pub use input::{ReplayInput, ReplaySetup};
