//! SIGTERM and SIGINT as one awaitable source, registered at start so that a signal
//! arriving during start-up is a clean stop too.

use tokio::signal::unix::{Signal, SignalKind, signal};

/// SIGTERM and SIGINT, registered at once.
#[derive(Debug)]
pub struct ShutdownSignals {
    terminate: Signal,
    interrupt: Signal,
}

impl ShutdownSignals {
    /// Registers both handlers; needs a tokio runtime with I/O enabled.
    pub fn new() -> std::io::Result<Self> {
        Ok(Self {
            terminate: signal(SignalKind::terminate())?,
            interrupt: signal(SignalKind::interrupt())?,
        })
    }

    /// The name of the next signal that arrives (`"SIGTERM"` or `"SIGINT"`).
    pub async fn next(&mut self) -> &'static str {
        tokio::select! {
            _ = self.terminate.recv() => "SIGTERM",
            _ = self.interrupt.recv() => "SIGINT",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test(flavor = "current_thread")]
    async fn a_raised_signal_is_named() {
        let mut signals = ShutdownSignals::new().expect("handlers register");
        // The handlers are registered, so SIGINT reaches them instead of ending the test.
        let pid = std::process::id().to_string();
        let status = std::process::Command::new("kill")
            .args(["-s", "INT", &pid])
            .status()
            .expect("kill runs");
        assert!(status.success());
        let name = tokio::time::timeout(std::time::Duration::from_secs(10), signals.next())
            .await
            .expect("signal arrives");
        assert_eq!(name, "SIGINT");
    }
}
