//! The hazard cost-map engine: grid geometry, depth projection, the obstacle, hazard
//! and experience layers, Gaussian propagation of anxiety into cost, and fusion into
//! the navigation map, all with bounded incremental updates on dense arrays.

pub mod grid;

pub use grid::{CellRect, GridGeometry};
