//! What every LaC binary does the same way around its work: logging set-up, SIGTERM and
//! SIGINT as one awaitable source, throttling of repeated warnings, and opening the zenoh
//! session from [`crate::ZenohSettings`]. The throttle is plain logic and always here;
//! the rest, which touches the process and the network, is behind the `process` feature.

#[cfg(feature = "process")]
mod logging;
#[cfg(feature = "process")]
mod session;
#[cfg(feature = "process")]
mod signals;
mod warn_throttle;

#[cfg(feature = "process")]
pub use logging::init_logging;
#[cfg(feature = "process")]
pub use session::{SessionError, open_session};
#[cfg(feature = "process")]
pub use signals::ShutdownSignals;
pub use warn_throttle::WarnThrottle;
