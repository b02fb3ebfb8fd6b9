//! ROS 2 type names and their DDS spelling: `sensor_msgs/msg/Image` is
//! `sensor_msgs::msg::dds_::Image_` on DDS and in rmw_zenoh key expressions.

use super::error::NameError;

/// `package/msg/Type` -> `package::msg::dds_::Type_`.
pub fn dds_type_name(type_name: &str) -> Result<String, NameError> {
    let (package, name) = split_type_name(type_name)?;
    Ok(format!("{package}::msg::dds_::{name}_"))
}

/// `package::msg::dds_::Type_` -> `package/msg/Type`.
pub fn ros_type_name(dds_name: &str) -> Result<String, NameError> {
    let invalid = || NameError::InvalidTypeName(dds_name.to_owned());
    let (package, rest) = dds_name.split_once("::msg::dds_::").ok_or_else(invalid)?;
    let name = rest.strip_suffix('_').ok_or_else(invalid)?;
    let type_name = format!("{package}/msg/{name}");
    split_type_name(&type_name).map_err(|_| invalid())?;
    Ok(type_name)
}

/// Splits `package/msg/Type` into `(package, Type)`, checking both are identifiers.
pub fn split_type_name(type_name: &str) -> Result<(&str, &str), NameError> {
    let invalid = || NameError::InvalidTypeName(type_name.to_owned());
    let mut parts = type_name.split('/');
    let (Some(package), Some("msg"), Some(name), None) =
        (parts.next(), parts.next(), parts.next(), parts.next())
    else {
        return Err(invalid());
    };
    let identifier = |s: &str| {
        s.starts_with(|c: char| c.is_ascii_alphabetic())
            && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
    };
    if identifier(package) && identifier(name) { Ok((package, name)) } else { Err(invalid()) }
}
