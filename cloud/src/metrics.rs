//! Prometheus metrics of the cloud: reasoning cycles by outcome, latency per stage,
//! VLM attempts and retries, parse failures, in-flight work, superseded keyframes,
//! tracked robots with their evictions and refusals.
//! `GET /metrics` serves [`Metrics::encode`].

use prometheus_client::encoding::EncodeLabelSet;
use prometheus_client::metrics::counter::Counter;
use prometheus_client::metrics::family::Family;
use prometheus_client::metrics::gauge::Gauge;
use prometheus_client::metrics::histogram::Histogram;
use prometheus_client::registry::Registry;
use std::time::Duration;

#[derive(Clone, Debug, Hash, PartialEq, Eq, EncodeLabelSet)]
pub struct OutcomeLabels {
    pub source: String,
    pub outcome: String,
}

#[derive(Clone, Debug, Hash, PartialEq, Eq, EncodeLabelSet)]
pub struct StageLabels {
    pub stage: String,
}

#[derive(Clone, Debug, Hash, PartialEq, Eq, EncodeLabelSet)]
pub struct ReasonLabels {
    pub reason: String,
}

fn latency_histogram() -> Histogram {
    // 5 ms .. ~82 s: covers queueing overhead and multi-second VLM calls.
    Histogram::new(prometheus_client::metrics::histogram::exponential_buckets(0.005, 2.0, 15))
}

/// All metrics of one cloud process.
pub struct Metrics {
    registry: Registry,
    /// Reasoning cycles by backend and outcome (`ok`, `error`, `superseded`, `rejected`).
    pub cycles: Family<OutcomeLabels, Counter>,
    /// Seconds per stage: `queue`, `reasoner`, `evaluator`, `cycle`.
    pub stage_latency: Family<StageLabels, Histogram, fn() -> Histogram>,
    /// HTTP attempts to the VLM by result (`ok`, `http_429`, `http_500`, `timeout`, ...).
    pub vlm_attempts: Family<ReasonLabels, Counter>,
    /// Retries by cause.
    pub vlm_retries: Family<ReasonLabels, Counter>,
    /// Unusable model answers by stage (`reasoner`, `evaluator`).
    pub parse_failures: Family<StageLabels, Counter>,
    /// Re-asks after an unusable answer, by stage.
    pub repairs: Family<StageLabels, Counter>,
    /// Reasoning cycles running now.
    pub cycles_in_flight: Gauge,
    /// VLM HTTP requests running now.
    pub vlm_in_flight: Gauge,
    /// Keyframe queries that could not be decoded, by cause.
    pub rejected_queries: Family<ReasonLabels, Counter>,
    /// Reports and failures appended to the durable log; write errors.
    pub stored: Counter,
    pub store_errors: Counter,
    /// Robots the fleet state tracks now.
    pub robots_tracked: Gauge,
    /// Robots forgotten after being idle for `service.robot_idle_evict_s`.
    pub robots_evicted: Counter,
    /// Messages of new robots refused because `service.max_robots` were tracked.
    pub robots_refused: Counter,
}

impl Default for Metrics {
    fn default() -> Self {
        Self::new()
    }
}

impl Metrics {
    pub fn new() -> Self {
        let mut registry = Registry::with_prefix("lac_cloud");
        let metrics_cycles = Family::<OutcomeLabels, Counter>::default();
        let stage_latency =
            Family::<StageLabels, Histogram, fn() -> Histogram>::new_with_constructor(
                latency_histogram as fn() -> Histogram,
            );
        let vlm_attempts = Family::<ReasonLabels, Counter>::default();
        let vlm_retries = Family::<ReasonLabels, Counter>::default();
        let parse_failures = Family::<StageLabels, Counter>::default();
        let repairs = Family::<StageLabels, Counter>::default();
        let cycles_in_flight = Gauge::default();
        let vlm_in_flight = Gauge::default();
        let rejected_queries = Family::<ReasonLabels, Counter>::default();
        let stored = Counter::default();
        let store_errors = Counter::default();
        let robots_tracked = Gauge::default();
        let robots_evicted = Counter::default();
        let robots_refused = Counter::default();
        registry.register(
            "cycles",
            "Reasoning cycles by backend and outcome",
            metrics_cycles.clone(),
        );
        registry.register("stage_latency_seconds", "Latency per stage", stage_latency.clone());
        registry.register(
            "vlm_attempts",
            "HTTP attempts to the VLM by result",
            vlm_attempts.clone(),
        );
        registry.register("vlm_retries", "VLM request retries by cause", vlm_retries.clone());
        registry.register(
            "parse_failures",
            "Unusable model answers by stage",
            parse_failures.clone(),
        );
        registry.register("repairs", "Re-asks after an unusable answer by stage", repairs.clone());
        registry.register(
            "cycles_in_flight",
            "Reasoning cycles running now",
            cycles_in_flight.clone(),
        );
        registry.register("vlm_in_flight", "VLM HTTP requests running now", vlm_in_flight.clone());
        registry.register(
            "rejected_queries",
            "Keyframe queries rejected by cause",
            rejected_queries.clone(),
        );
        registry.register("stored_records", "Records appended to the report log", stored.clone());
        registry.register("store_errors", "Report log write errors", store_errors.clone());
        registry.register("robots_tracked", "Robots tracked now", robots_tracked.clone());
        registry.register(
            "robots_evicted",
            "Robots forgotten after being idle too long",
            robots_evicted.clone(),
        );
        registry.register(
            "robots_refused",
            "Messages of new robots refused at the tracked-robot cap",
            robots_refused.clone(),
        );
        Self {
            registry,
            cycles: metrics_cycles,
            stage_latency,
            vlm_attempts,
            vlm_retries,
            parse_failures,
            repairs,
            cycles_in_flight,
            vlm_in_flight,
            rejected_queries,
            stored,
            store_errors,
            robots_tracked,
            robots_evicted,
            robots_refused,
        }
    }

    /// Counts one finished cycle.
    pub fn cycle(&self, source: &str, outcome: &str) {
        self.cycles
            .get_or_create(&OutcomeLabels { source: source.into(), outcome: outcome.into() })
            .inc();
    }

    /// Records one stage's duration.
    pub fn stage(&self, stage: &str, elapsed: Duration) {
        self.stage_latency
            .get_or_create(&StageLabels { stage: stage.into() })
            .observe(elapsed.as_secs_f64());
    }

    pub fn attempt(&self, result: &str) {
        self.vlm_attempts.get_or_create(&ReasonLabels { reason: result.into() }).inc();
    }

    pub fn retry(&self, cause: &str) {
        self.vlm_retries.get_or_create(&ReasonLabels { reason: cause.into() }).inc();
    }

    pub fn parse_failure(&self, stage: &str) {
        self.parse_failures.get_or_create(&StageLabels { stage: stage.into() }).inc();
    }

    pub fn repair(&self, stage: &str) {
        self.repairs.get_or_create(&StageLabels { stage: stage.into() }).inc();
    }

    /// Counts a rejected keyframe query; returns how many of this cause there were so far.
    pub fn rejected(&self, cause: &str) -> u64 {
        self.rejected_queries.get_or_create(&ReasonLabels { reason: cause.into() }).inc() + 1
    }

    /// The Prometheus text exposition of every metric.
    pub fn encode(&self) -> String {
        let mut out = String::new();
        // Writing into a String cannot fail.
        let _ = prometheus_client::encoding::text::encode(&mut out, &self.registry);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exposition_names_the_counters() {
        let m = Metrics::new();
        m.cycle("openai", "ok");
        m.cycle("openai", "ok");
        m.retry("http_429");
        m.stage("reasoner", Duration::from_millis(30));
        let text = m.encode();
        assert!(
            text.contains(r#"lac_cloud_cycles_total{source="openai",outcome="ok"} 2"#),
            "{text}"
        );
        assert!(text.contains(r#"lac_cloud_vlm_retries_total{reason="http_429"} 1"#), "{text}");
        assert!(
            text.contains(
                r#"lac_cloud_stage_latency_seconds_bucket{le="0.04",stage="reasoner"} 1"#
            ),
            "{text}"
        );
        assert!(
            text.contains(
                r#"lac_cloud_stage_latency_seconds_bucket{le="0.02",stage="reasoner"} 0"#
            ),
            "{text}"
        );
    }
}
