//! MPPI (model predictive path integral) control of a Go1-sized robot on the fused cost
//! map: sampled rollouts of a unicycle or holonomic model, scored by critics (path, goal,
//! hazard cost, footprint collision, smoothness, prefer-forward), softmax-averaged into
//! the next velocity command under velocity and acceleration limits.

pub mod config;
pub mod critics;
pub mod distance;
pub mod error;
pub mod fields;
pub mod model;
pub mod mppi;
pub mod noise;
#[cfg(target_arch = "x86_64")]
mod noise_avx2;
pub mod path;
mod rollout;
mod rollout_scalar;

pub use config::{CriticConfig, MppiConfig, NoiseStd};
pub use critics::CriticCosts;
pub use error::ControlError;
pub use fields::CostGridRef;
pub use model::{AccelLimits, Command, MotionModel, Pose, RobotState, VelocityLimits};
pub use mppi::{ControlOutput, CostStats, Mppi};
pub use rollout::RolloutKernel;
