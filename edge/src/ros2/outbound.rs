//! The edge core's outputs as ROS 2 messages: cost map, hazard markers, path and velocity command.
