//! Validation and resolution of ROS 2 names (topics, namespaces, node names): the rules
//! rmw applies (rmw_validate_full_topic_name, rmw_validate_node_name), so a name we publish under is one a ROS 2 tool can subscribe to.

use super::error::NameError;

/// Checks a topic name (absolute `/a/b` or relative `a/b`); `~` and substitutions are
/// not supported.
pub fn validate_topic(topic: &str) -> Result<(), NameError> {
    validate_path("topic", topic, false)
}

/// Checks a namespace: `/` or an absolute name such as `/robot1`.
pub fn validate_namespace(namespace: &str) -> Result<(), NameError> {
    if namespace == "/" {
        return Ok(());
    }
    if !namespace.starts_with('/') {
        return Err(invalid("namespace", namespace, "must start with '/'"));
    }
    validate_path("namespace", namespace, false)
}

/// Checks a node name: one token, no slashes.
pub fn validate_node_name(name: &str) -> Result<(), NameError> {
    if name.contains('/') {
        return Err(invalid("node name", name, "must not contain '/'"));
    }
    validate_path("node name", name, true)
}

/// The fully qualified topic: relative names go under `namespace`, absolute ones stay.
pub fn resolve_topic(namespace: &str, topic: &str) -> Result<String, NameError> {
    validate_namespace(namespace)?;
    validate_topic(topic)?;
    Ok(if topic.starts_with('/') {
        topic.to_owned()
    } else if namespace == "/" {
        format!("/{topic}")
    } else {
        format!("{namespace}/{topic}")
    })
}

fn validate_path(what: &'static str, name: &str, single: bool) -> Result<(), NameError> {
    let body = name.strip_prefix('/').unwrap_or(name);
    if body.is_empty() {
        return Err(invalid(what, name, "is empty"));
    }
    if body.ends_with('/') {
        return Err(invalid(what, name, "must not end with '/'"));
    }
    for token in body.split('/') {
        if token.is_empty() {
            return Err(invalid(what, name, "must not contain '//'"));
        }
        if token.starts_with(|c: char| c.is_ascii_digit()) {
            return Err(invalid(what, name, "a token must not start with a digit"));
        }
        if !token.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err(invalid(what, name, "only letters, digits, '_' and '/' are allowed"));
        }
    }
    if single && name.starts_with('/') {
        return Err(invalid(what, name, "must not start with '/'"));
    }
    Ok(())
}

fn invalid(what: &'static str, name: &str, reason: &'static str) -> NameError {
    NameError::InvalidName { what, name: name.to_owned(), reason }
}
