//! What every LaC binary does the same way around its work: logging set-up, SIGTERM and
//! SIGINT as one awaitable source, throttling of repeated warnings, and opening the zenoh
//! session from [`crate::ZenohSettings`]. Behind the `process` feature.

mod logging;
mod session;
mod signals;
mod warn_throttle;

pub use logging::init_logging;
pub use session::{SessionError, open_session};
pub use signals::ShutdownSignals;
pub use warn_throttle::WarnThrottle;
