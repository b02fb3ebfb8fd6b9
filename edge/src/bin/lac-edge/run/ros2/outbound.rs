//! The ROS 2 outputs: whatever the node publishes on its LaC topics is also published as
//! ROS 2 messages: the cost map as a latched `nav_msgs/OccupancyGrid`, the hazard regions
//! as `visualization_msgs/MarkerArray` at the status rate, and, unless only the cost map
//! is wanted, the path being followed and the velocity command (`Twist` or `TwistStamped`).

use lac_edge::core::PlanState;
use lac_edge::node::{EdgeNode, Topic};
use lac_edge::ros2::outbound::{
    hazard_markers, hazard_regions, occupancy_grid, path_message, twist, twist_stamped,
};
use lac_shared::ros2::msgs::geometry_msgs::{Twist, TwistStamped};
use lac_shared::ros2::msgs::nav_msgs::{OccupancyGrid, Path};
use lac_shared::ros2::msgs::visualization_msgs::MarkerArray;
use lac_shared::{CostMapMsg, Limits, VelocityCommand};
use tracing::warn;

use super::config::Ros2Config;
use super::endpoints::{Ros2Node, RosPublisher};

/// The command publisher in the configured message type.
enum CommandPublisher {
    Plain(RosPublisher<Twist>),
    Stamped(RosPublisher<TwistStamped>),
}

/// The ROS 2 publishers and what they need to convert the node's outputs.
pub struct Ros2Outputs {
    costmap: RosPublisher<OccupancyGrid>,
    hazards: RosPublisher<MarkerArray>,
    path: Option<RosPublisher<Path>>,
    command: Option<CommandPublisher>,
    map_frame: String,
    base_frame: String,
    limits: Limits,
    /// The last path published had poses (an empty one clears it once).
    path_shown: bool,
    /// Conversions or puts that failed.
    pub failures: u64,
}

impl Ros2Outputs {
    /// Declares the output publishers on `node`.
    pub async fn declare(
        node: &mut Ros2Node,
        config: &Ros2Config,
        limits: Limits,
    ) -> anyhow::Result<Self> {
        let t = &config.topics;
        let costmap = node.publisher::<OccupancyGrid>(&t.costmap, true).await?;
        let hazards = node.publisher::<MarkerArray>(&t.hazards, false).await?;
        let (path, command) = if config.costmap_only {
            (None, None)
        } else {
            let path = node.publisher::<Path>(&t.path, false).await?;
            let command = if config.cmd_vel_stamped {
                CommandPublisher::Stamped(node.publisher::<TwistStamped>(&t.cmd_vel, false).await?)
            } else {
                CommandPublisher::Plain(node.publisher::<Twist>(&t.cmd_vel, false).await?)
            };
            (Some(path), Some(command))
        };
        Ok(Self {
            costmap,
            hazards,
            path,
            command,
            map_frame: config.map_frame.clone(),
            base_frame: config.base_frame.clone(),
            limits,
            path_shown: false,
            failures: 0,
        })
    }

    /// Republishes what the node just put on `topic` (`payload`, its LaC encoding).
    pub fn on_publish(&mut self, topic: Topic, payload: &[u8], node: &EdgeNode) {
        let result = match topic {
            Topic::CmdVel => self.command(payload, node),
            Topic::Costmap => CostMapMsg::decode(payload, &self.limits)
                .map_err(anyhow::Error::from)
                .and_then(|map| self.costmap.put(&occupancy_grid(&map, &self.map_frame))),
            Topic::Hazards => {
                let regions = node.core().map().map(hazard_regions).unwrap_or_default();
                self.hazards.put(&hazard_markers(&regions, &self.map_frame, node.now()))
            }
            Topic::Status => Ok(()),
        };
        if let Err(e) = result {
            self.failures += 1;
            warn!(topic = topic.name(), error = %format!("{e:#}"), "ROS 2 publish failed");
        }
    }

    fn command(&mut self, payload: &[u8], node: &EdgeNode) -> anyhow::Result<()> {
        let (Some(command), Some(path)) = (&self.command, &self.path) else { return Ok(()) };
        let cmd = VelocityCommand::decode(payload, &self.limits)?;
        match command {
            CommandPublisher::Plain(p) => p.put(&twist(&cmd))?,
            CommandPublisher::Stamped(p) => p.put(&twist_stamped(&cmd, &self.base_frame))?,
        }
        let points: &[(f64, f64)] = match node.last_plan() {
            PlanState::Following { path, .. } => path,
            _ => &[],
        };
        if points.is_empty() && !self.path_shown {
            return Ok(());
        }
        self.path_shown = !points.is_empty();
        path.put(&path_message(points, &self.map_frame, cmd.stamp))
    }

    /// Undeclares the publishers.
    pub fn undeclare(self) {
        self.costmap.undeclare();
        self.hazards.undeclare();
        if let Some(path) = self.path {
            path.undeclare();
        }
        match self.command {
            Some(CommandPublisher::Plain(p)) => p.undeclare(),
            Some(CommandPublisher::Stamped(p)) => p.undeclare(),
            None => {}
        }
    }
}
