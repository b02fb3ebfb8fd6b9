//! The ROS 2 Jazzy `.msg` definitions of every message type LaC exchanges, embedded as
//! text (shared/src/ros2/msg/). Type hashes and the CDR bounds check are derived from them.

/// `(type name, definition text)` for every embedded type, e.g.
/// `("sensor_msgs/msg/Image", "std_msgs/Header header\n...")`.
pub const DEFINITIONS: &[(&str, &str)] = &[
    ("builtin_interfaces/msg/Duration", include_str!("msg/builtin_interfaces/Duration.msg")),
    ("builtin_interfaces/msg/Time", include_str!("msg/builtin_interfaces/Time.msg")),
    ("geometry_msgs/msg/Point", include_str!("msg/geometry_msgs/Point.msg")),
    ("geometry_msgs/msg/Pose", include_str!("msg/geometry_msgs/Pose.msg")),
    ("geometry_msgs/msg/PoseStamped", include_str!("msg/geometry_msgs/PoseStamped.msg")),
    (
        "geometry_msgs/msg/PoseWithCovariance",
        include_str!("msg/geometry_msgs/PoseWithCovariance.msg"),
    ),
    ("geometry_msgs/msg/Quaternion", include_str!("msg/geometry_msgs/Quaternion.msg")),
    ("geometry_msgs/msg/Transform", include_str!("msg/geometry_msgs/Transform.msg")),
    ("geometry_msgs/msg/TransformStamped", include_str!("msg/geometry_msgs/TransformStamped.msg")),
    ("geometry_msgs/msg/Twist", include_str!("msg/geometry_msgs/Twist.msg")),
    ("geometry_msgs/msg/TwistStamped", include_str!("msg/geometry_msgs/TwistStamped.msg")),
    (
        "geometry_msgs/msg/TwistWithCovariance",
        include_str!("msg/geometry_msgs/TwistWithCovariance.msg"),
    ),
    ("geometry_msgs/msg/Vector3", include_str!("msg/geometry_msgs/Vector3.msg")),
    ("nav_msgs/msg/MapMetaData", include_str!("msg/nav_msgs/MapMetaData.msg")),
    ("nav_msgs/msg/OccupancyGrid", include_str!("msg/nav_msgs/OccupancyGrid.msg")),
    ("nav_msgs/msg/Odometry", include_str!("msg/nav_msgs/Odometry.msg")),
    ("nav_msgs/msg/Path", include_str!("msg/nav_msgs/Path.msg")),
    ("sensor_msgs/msg/CameraInfo", include_str!("msg/sensor_msgs/CameraInfo.msg")),
    ("sensor_msgs/msg/CompressedImage", include_str!("msg/sensor_msgs/CompressedImage.msg")),
    ("sensor_msgs/msg/Image", include_str!("msg/sensor_msgs/Image.msg")),
    ("sensor_msgs/msg/RegionOfInterest", include_str!("msg/sensor_msgs/RegionOfInterest.msg")),
    ("std_msgs/msg/ColorRGBA", include_str!("msg/std_msgs/ColorRGBA.msg")),
    ("std_msgs/msg/Header", include_str!("msg/std_msgs/Header.msg")),
    ("std_msgs/msg/String", include_str!("msg/std_msgs/String.msg")),
    ("tf2_msgs/msg/TFMessage", include_str!("msg/tf2_msgs/TFMessage.msg")),
    ("visualization_msgs/msg/Marker", include_str!("msg/visualization_msgs/Marker.msg")),
    ("visualization_msgs/msg/MarkerArray", include_str!("msg/visualization_msgs/MarkerArray.msg")),
    ("visualization_msgs/msg/MeshFile", include_str!("msg/visualization_msgs/MeshFile.msg")),
    (
        "visualization_msgs/msg/UVCoordinate",
        include_str!("msg/visualization_msgs/UVCoordinate.msg"),
    ),
];

/// The embedded definition text of `type_name`, if there is one.
pub fn definition(type_name: &str) -> Option<&'static str> {
    DEFINITIONS.iter().find(|(name, _)| *name == type_name).map(|(_, text)| *text)
}
