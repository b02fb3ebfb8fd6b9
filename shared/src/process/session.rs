//! Opening the zenoh session every binary uses, from validated [`ZenohSettings`].

use crate::zenoh_config::{ConfigError, ZenohSettings};

/// Why the session could not be opened.
#[derive(Debug, thiserror::Error)]
pub enum SessionError {
    #[error("zenoh configuration: {0}")]
    Config(#[from] ConfigError),
    #[error("cannot open the zenoh session: {0}")]
    Open(String),
}

/// Validates `settings`, builds the zenoh configuration and opens the session.
pub async fn open_session(settings: &ZenohSettings) -> Result<zenoh::Session, SessionError> {
    let config = settings.to_config()?;
    let session = zenoh::open(config).await.map_err(|e| SessionError::Open(e.to_string()))?;
    tracing::info!(
        mode = settings.mode.as_str(),
        listen = ?settings.listen,
        connect = ?settings.connect,
        zid = %session.zid(),
        "zenoh session open"
    );
    Ok(session)
}
