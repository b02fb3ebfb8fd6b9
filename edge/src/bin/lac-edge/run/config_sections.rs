//! The tables of the `lac-edge run` file beside the core's `[edge]`: the start goal,
//! snapshots, the MCAP recording, publishing periods and the local HTTP endpoint.
//! Unknown keys are rejected.

use std::net::SocketAddr;
use std::path::PathBuf;

use anyhow::anyhow;
use lac_edge::record::{Backpressure, RecorderConfig};
use lac_shared::Goal;
use serde::{Deserialize, Serialize};

/// A goal in world coordinates: `goal = { x = 4.0, y = 1.5 }` (optional `yaw`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalConfig {
    pub x: f64,
    pub y: f64,
    #[serde(default)]
    pub yaw: Option<f64>,
}

impl From<GoalConfig> for Goal {
    fn from(g: GoalConfig) -> Self {
        Goal { x: g.x, y: g.y, yaw: g.yaw }
    }
}

/// Periodic crash-safe snapshots of the map's memory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SnapshotConfig {
    /// Snapshot file; none disables snapshots.
    pub path: Option<PathBuf>,
    /// Seconds between snapshots (wall clock); a final one is written at shutdown.
    pub interval_s: f64,
    /// Restore the map from `path` at start when the file exists.
    pub restore: bool,
}

impl Default for SnapshotConfig {
    fn default() -> Self {
        Self { path: None, interval_s: 30.0, restore: true }
    }
}

/// An MCAP recording of the run (`[record]`, `--record FILE.mcap`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RecordConfig {
    /// Recording file; none records nothing. An existing file is replaced.
    pub path: Option<PathBuf>,
    /// Map channels (cost map, layers, hazard markers, status) at most this often, in
    /// robot seconds; 0 writes them with every frame.
    pub map_period_s: f64,
    /// Events the recorder's queue holds; beyond that they are dropped and counted
    /// (`record_dropped`), so the frame loop never waits for the disk.
    pub queue_capacity: usize,
}

impl Default for RecordConfig {
    fn default() -> Self {
        let recorder = RecorderConfig::default();
        Self {
            path: None,
            map_period_s: recorder.map_period_s,
            queue_capacity: recorder.queue_capacity,
        }
    }
}

impl RecordConfig {
    /// The recorder's settings: these values, dropping when full (a real-time loop).
    pub fn recorder_config(&self) -> RecorderConfig {
        RecorderConfig {
            queue_capacity: self.queue_capacity,
            map_period_s: self.map_period_s,
            backpressure: Backpressure::Drop,
            ..RecorderConfig::default()
        }
    }

    /// Checks the values; the error names the key.
    pub fn validate(&self) -> anyhow::Result<()> {
        if self.path.as_ref().is_some_and(|p| p.as_os_str().is_empty()) {
            return Err(anyhow!("`record.path` is empty"));
        }
        let period = self.map_period_s;
        if !(period.is_finite() && period >= 0.0) {
            return Err(anyhow!("`record.map_period_s`: {period} must be >= 0"));
        }
        if self.queue_capacity == 0 {
            return Err(anyhow!("`record.queue_capacity` must be >= 1"));
        }
        Ok(())
    }
}

/// How often the slow outputs go out (wall clock).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PublishConfig {
    /// Seconds between `status` and `hazards` messages.
    pub status_interval_s: f64,
    /// Seconds between one-line summaries in the log (0 disables them).
    pub summary_interval_s: f64,
}

impl Default for PublishConfig {
    fn default() -> Self {
        Self { status_interval_s: 0.5, summary_interval_s: 10.0 }
    }
}

/// The local HTTP endpoint (`/healthz`, `/status`, `/hazards`, `/metrics`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HttpConfig {
    /// Serve the endpoint. Off by default, so several edges on one host do not clash
    /// on the port; `--http LISTEN` (or `LAC_EDGE_HTTP`) turns it on.
    pub enabled: bool,
    /// Socket address to listen on, e.g. `127.0.0.1:9090` (loopback) or `0.0.0.0:9090`.
    #[serde(deserialize_with = "socket_addr")]
    pub listen: SocketAddr,
    /// `/healthz` answers 503 once the core loop has not ticked for this long (s).
    pub unhealthy_after_s: f64,
}

impl Default for HttpConfig {
    fn default() -> Self {
        Self {
            enabled: false,
            listen: SocketAddr::from(([127, 0, 0, 1], 9090)),
            unhealthy_after_s: 30.0,
        }
    }
}

/// Parses a listen address; the message names the key or option it came from.
pub fn parse_listen(what: &str, value: &str) -> anyhow::Result<SocketAddr> {
    value.trim().parse().map_err(|e| {
        anyhow!("`{what}`: {value:?} is not a socket address like 127.0.0.1:9090 ({e})")
    })
}

fn socket_addr<'de, D: serde::Deserializer<'de>>(d: D) -> Result<SocketAddr, D::Error> {
    let text = String::deserialize(d)?;
    parse_listen("http.listen", &text).map_err(|e| serde::de::Error::custom(format!("{e:#}")))
}

impl HttpConfig {
    /// Applies `--http`: `off` disables the endpoint, an address enables it there.
    pub fn apply(&mut self, value: &str) -> anyhow::Result<()> {
        if value.trim().eq_ignore_ascii_case("off") {
            self.enabled = false;
        } else {
            self.listen = parse_listen("--http", value)?;
            self.enabled = true;
        }
        Ok(())
    }
}
