//! ROS 2 sensor messages assembled into posed RGB-D frames, colour and depth paired by stamp.
