//! `lac-sim serve`: the simulator as a real-time robot stand-in on zenoh. The world stepper
//! ([`crate::stepper::WorldStepper`]: world, robot, watchdog, collisions, goal) runs on its own thread
//! against a scaled wall clock; a thin shell publishes RGB-D frames, takes velocity
//! commands, hands the edge its goal, watches what the edge sends back, and serves the
//! run state over HTTP (docs/sim-serve.md); with `--record` it writes the robot side of the
//! run to an MCAP recording (docs/recordings.md).

pub mod clock;
pub mod config;
pub mod frames;
pub mod http;
pub mod observed;
pub mod poison;
pub mod publish;
pub mod recording;
pub mod shell;
pub mod snapshot;
pub mod state;
pub mod world_loop;

pub use config::{DEFAULT_HTTP, ServeConfig, sim_status_key};
pub use shell::{ServeOptions, run};
pub use snapshot::CoreSnapshot;
