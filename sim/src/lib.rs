//! The LaC simulator: worlds, a ray-cast RGB-D camera, a Go1-sized robot and the
//! paper's scenarios, speaking the same protocol as a robot driver.
//!
//! A run builds a [`stepper::WorldStepper`] on a route of a [`Scenario`] and loops with a
//! virtual clock: the stepper drives the [`Robot`] with the controller's latest command,
//! steps the [`World`] (events fire by time or distance), checks contact, goal and time
//! limit; [`Renderer::render_robot`] renders at the camera rate.

pub mod collision;
pub mod experiment;
pub mod font;
pub mod geom;
pub mod perception;
pub mod render;
pub mod robot;
pub mod scenario;
pub mod serve;
pub mod stepper;
pub mod world;

pub use collision::Contact;
pub use geom::{PlanarPose, Quat, RigidPose, Vec2, Vec3};
pub use lac_shared::{Pose2, Pose3, VelocityCommand};
pub use render::{Annotation, CameraConfig, Intrinsics, RenderError, RenderedFrame, Renderer};
pub use robot::{CameraMount, DriveModel, Robot, RobotConfig, RobotLimits};
pub use scenario::{Route, Scenario, ScenarioError};
pub use world::events;
pub use world::events::{Action, Event, FiredEvent, Trigger};
pub use world::{Object, Shape, World};
