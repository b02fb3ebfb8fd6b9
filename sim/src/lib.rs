//! The LaC simulator: worlds, a ray-cast RGB-D camera, a Go1-sized robot and the
//! paper's scenarios, speaking the same protocol as a robot driver.
//!
//! A run loads a [`Scenario`], clones its [`World`], puts a [`Robot`] at a route's start,
//! and loops with a virtual clock: [`Robot::step`] with the controller's command,
//! [`World::step`] with the robot's pose (events fire by time or distance),
//! [`collision::first_contact`], and [`Renderer::render_robot`] at the camera rate.

pub mod collision;
pub mod events;
pub mod experiment;
pub mod font;
pub mod geom;
pub mod render;
pub mod robot;
pub mod scenario;
pub mod serve;
pub mod world;

pub use collision::Contact;
pub use events::{Action, Event, FiredEvent, Trigger};
pub use geom::{Pose2, Pose3, Quat, Vec2, Vec3};
pub use render::{Annotation, CameraConfig, Intrinsics, RenderError, RenderedFrame, Renderer};
pub use robot::{CameraMount, DriveModel, Robot, RobotConfig, RobotLimits, VelocityCommand};
pub use scenario::{Route, Scenario, ScenarioError};
pub use world::{Object, Shape, World};
