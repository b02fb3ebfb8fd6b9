//! Logging set-up shared by every binary: `tracing` to stderr, filtered by `RUST_LOG`
//! (or a default), ANSI colours only when stderr is a terminal.

use std::io::IsTerminal;

/// Installs the global subscriber; `default_filter` applies when `RUST_LOG` is unset or
/// invalid (e.g. `"info,zenoh=warn"`). A second call does nothing.
pub fn init_logging(default_filter: &str) {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(default_filter));
    // `try_init` fails only when a subscriber is already installed (tests, embedders).
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(std::io::stderr().is_terminal())
        .try_init();
}
