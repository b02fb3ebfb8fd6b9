//! Helpers every LaC crate's tests share when they run real processes: free loopback
//! ports and zenoh settings on them, a spawned binary with its log that is killed when
//! dropped, polling until a condition holds, a minimal HTTP/1.1 client, and the project venv's Python.

mod support;

pub use support::cargo_bin::cargo_bin;
pub use support::http::{HttpResponse, http_get, http_request};
pub use support::ports::{free_port, loopback_client, loopback_peer, tcp_endpoint};
pub use support::process::{Spawned, SpawnedBuilder};
pub use support::venv::venv_python;
pub use support::wait::{wait_until, wait_until_async};
