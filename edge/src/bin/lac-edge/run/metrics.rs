//! Prometheus text exposition (format 0.0.4) of the edge's status: rates, report age,
//! cloud link, stage timings, every status counter as one labelled line, and the map
//! summary's cell counts.

use std::fmt::Write;

use lac_edge::core::Counter;
use lac_shared::{CloudLink, EdgeStatus};

/// The `Content-Type` of [`render`]'s output.
pub const CONTENT_TYPE: &str = "text/plain; version=0.0.4; charset=utf-8";

/// Escapes a label value (backslash, double quote, newline).
fn label(value: &str) -> String {
    value.replace('\\', "\\\\").replace('"', "\\\"").replace('\n', "\\n")
}

struct Exposition(String);

impl Exposition {
    fn family(&mut self, name: &str, kind: &str, help: &str) {
        let _ = writeln!(self.0, "# HELP {name} {help}\n# TYPE {name} {kind}");
    }

    fn sample(&mut self, name: &str, labels: &[(&str, &str)], value: impl std::fmt::Display) {
        self.0.push_str(name);
        if !labels.is_empty() {
            let inner: Vec<String> =
                labels.iter().map(|(k, v)| format!("{k}=\"{}\"", label(v))).collect();
            let _ = write!(self.0, "{{{}}}", inner.join(","));
        }
        let _ = writeln!(self.0, " {value}");
    }

    fn gauge(&mut self, name: &str, help: &str, value: impl std::fmt::Display) {
        self.family(name, "gauge", help);
        self.sample(name, &[], value);
    }
}

/// The metrics page: `core_alive` always, the rest from the last status if there is one.
pub fn render(status: Option<&EdgeStatus>, core_alive: bool) -> String {
    let mut out = Exposition(String::new());
    out.gauge(
        "lac_edge_core_alive",
        "Whether the core loop ticked recently (1) or stalled or stopped (0).",
        u8::from(core_alive),
    );
    let Some(s) = status else { return out.0 };
    let counter = |c: Counter| s.counters.get(c.name()).copied().unwrap_or(0);
    out.family("lac_edge_frames_total", "counter", "RGB-D frames processed by the core.");
    out.sample("lac_edge_frames_total", &[], counter(Counter::FramesProcessed));
    out.family(
        "lac_edge_frames_rejected_total",
        "counter",
        "RGB-D payloads rejected (undecodable, oversized, wrong robot, failed in the core).",
    );
    out.sample("lac_edge_frames_rejected_total", &[], counter(Counter::FramesRejected));
    out.gauge("lac_edge_status_stamp_seconds", "Robot time of the status.", s.stamp);
    out.gauge("lac_edge_frame_rate_hz", "Rate of processed RGB-D frames.", s.frame_rate_hz);
    out.gauge("lac_edge_costmap_rate_hz", "Rate of published cost maps.", s.costmap_rate_hz);
    let up = s.cloud_link == CloudLink::Up;
    out.gauge("lac_edge_cloud_link_up", "Whether a cloud reasoner is reachable.", u8::from(up));
    if let Some(age) = s.report_age_s {
        out.gauge("lac_edge_report_age_seconds", "Age of the hazard report in use.", age);
    }
    out.gauge(
        "lac_edge_report_stale",
        "Whether the hazard report in use is older than the staleness limit.",
        u8::from(s.report_stale),
    );
    out.family("lac_edge_stage_milliseconds", "gauge", "Recent duration of each pipeline stage.");
    for (stage, ms) in &s.stage_ms {
        out.sample("lac_edge_stage_milliseconds", &[("stage", stage)], ms);
    }
    out.family("lac_edge_events_total", "counter", "The edge's status counters since start.");
    for (name, value) in &s.counters {
        out.sample("lac_edge_events_total", &[("counter", name)], value);
    }
    if let Some(map) = &s.map {
        out.gauge(
            "lac_edge_map_hazard_cells",
            "Accepted hazard cells in the map window.",
            map.hazard_cells,
        );
        out.family(
            "lac_edge_map_hazard_cells_by_level",
            "gauge",
            "Accepted hazard cells per anxiety level (0 = detected, not yet scored).",
        );
        for (level, n) in map.hazard_cells_by_level.iter().enumerate() {
            out.sample("lac_edge_map_hazard_cells_by_level", &[("level", &level.to_string())], n);
        }
        out.gauge(
            "lac_edge_map_obstacle_cells",
            "Obstacle cells in the map window.",
            map.obstacle_cells,
        );
        out.gauge(
            "lac_edge_map_remembered_hazard_cells",
            "Accepted hazard cells the map window has left behind, kept for its return.",
            map.remembered_hazard_cells,
        );
        out.gauge(
            "lac_edge_map_forgotten_hazard_cells",
            "Hazard cells that left the window while its memory was full, since start.",
            map.forgotten_hazard_cells,
        );
    }
    out.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use lac_shared::MapSummary;
    use std::collections::BTreeMap;

    #[test]
    fn every_counter_rate_and_map_count_is_a_line() {
        let status = EdgeStatus {
            robot_id: "go1".into(),
            stamp: 12.5,
            frame_rate_hz: 9.5,
            costmap_rate_hz: 4.0,
            cloud_link: CloudLink::Up,
            report_age_s: Some(1.25),
            stage_ms: BTreeMap::from([("map".into(), 3.5)]),
            counters: BTreeMap::from([
                ("frames_processed".into(), 40),
                ("frames_rejected".into(), 2),
                ("odd \"name\"\\".into(), 1),
            ]),
            map: Some(MapSummary {
                width: 400,
                height: 400,
                resolution: 0.05,
                hazard_cells: 5,
                hazard_cells_by_level: [1, 0, 0, 4],
                obstacle_cells: 30,
                remembered_hazard_cells: 12,
                forgotten_hazard_cells: 3,
                ..Default::default()
            }),
            ..Default::default()
        };
        let text = render(Some(&status), true);
        for line in [
            "lac_edge_core_alive 1",
            "lac_edge_frames_total 40",
            "lac_edge_frames_rejected_total 2",
            "lac_edge_frame_rate_hz 9.5",
            "lac_edge_costmap_rate_hz 4",
            "lac_edge_cloud_link_up 1",
            "lac_edge_report_age_seconds 1.25",
            "lac_edge_report_stale 0",
            "lac_edge_stage_milliseconds{stage=\"map\"} 3.5",
            "lac_edge_events_total{counter=\"frames_rejected\"} 2",
            "lac_edge_events_total{counter=\"odd \\\"name\\\"\\\\\"} 1",
            "lac_edge_map_hazard_cells 5",
            "lac_edge_map_hazard_cells_by_level{level=\"3\"} 4",
            "lac_edge_map_obstacle_cells 30",
            "lac_edge_map_remembered_hazard_cells 12",
            "lac_edge_map_forgotten_hazard_cells 3",
            "# TYPE lac_edge_events_total counter",
        ] {
            assert!(text.lines().any(|l| l == line), "missing {line:?} in\n{text}");
        }
        // Every sample line is `name{labels} value` with a numeric value.
        for l in text.lines().filter(|l| !l.starts_with('#')) {
            let value = l.rsplit(' ').next().unwrap();
            assert!(value.parse::<f64>().is_ok(), "{l}");
        }
    }

    #[test]
    fn before_the_first_status_only_liveness_is_exposed() {
        let text = render(None, false);
        assert!(text.lines().any(|l| l == "lac_edge_core_alive 0"), "{text}");
        assert!(!text.contains("lac_edge_frames_total"));
    }
}
