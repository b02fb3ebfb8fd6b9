//! LaC's onboard runtime: turns RGB-D frames and the cloud's hazard reports into a
//! fused navigation cost map, plans on it and drives the robot.

pub mod control;
pub mod core;
pub mod map;
pub mod monotonic;
pub mod node;
pub mod perceive;
pub mod plan;
pub mod record;
pub mod replay;
pub mod ros2;
