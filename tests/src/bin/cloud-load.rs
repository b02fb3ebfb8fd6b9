//! Load test of lac-cloud: many simulated robots send keyframe queries over zenoh to an
//! in-process cloud whose `openai` backend talks to a fixture VLM (127.0.0.1 only) that
//! sleeps a given latency per cycle. Reports throughput, the cloud's overhead beyond the
//! VLM's latency (p50/p99/max), and dropped (superseded) and failed counts.
//!
//! Each robot behaves like an edge: it sends a keyframe every `--keyframe-interval-ms`,
//! never with more than one query outstanding (the next keyframe goes out when the
//! interval has passed and the previous answer is in).

use anyhow::{Context, bail};
use axum::Router;
use axum::body::Bytes;
use axum::extract::State;
use axum::response::IntoResponse;
use axum::routing::post;
use clap::Parser;
use lac_cloud::config::{BackendKind, CloudConfig};
use lac_cloud::service::RunningCloud;
use lac_shared::{HazardReport, KeySpace, KeyframeRequest, RobotId, ZenohSettings};
use serde_json::{Value, json};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

#[derive(Parser, Debug, Clone)]
#[command(about = "Load test of lac-cloud with a fixture VLM")]
struct Args {
    /// Simulated robots.
    #[arg(long, default_value_t = 500)]
    robots: usize,
    /// Latency of one VLM cycle (reasoner + evaluator) at the fixture, ms.
    #[arg(long, default_value_t = 4000)]
    vlm_latency_ms: u64,
    /// Share of the cycle's latency spent in the reasoner stage.
    #[arg(long, default_value_t = 0.75)]
    reasoner_share: f64,
    /// Time each robot keeps sending keyframes, s.
    #[arg(long, default_value_t = 30)]
    duration_s: u64,
    /// Keyframe period per robot, ms.
    #[arg(long, default_value_t = 4000)]
    keyframe_interval_ms: u64,
    /// Zenoh sessions the robots are spread over.
    #[arg(long, default_value_t = 4)]
    sessions: usize,
    /// Keyframe JPEG size (width; height is 3/4 of it).
    #[arg(long, default_value_t = 320)]
    image_width: u32,
    /// Worker threads of the cloud's runtime.
    #[arg(long, default_value_t = 2)]
    cloud_threads: usize,
    /// Report-log fsync policy of the cloud: `batch` (group commit, the default) or `never`.
    #[arg(long, default_value = "batch")]
    fsync: String,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(Default)]
struct Fixture {
    requests: AtomicU64,
    reasoner_ms: u64,
    evaluator_ms: u64,
}

fn completion(model: &str, content: &Value) -> Value {
    json!({
        "id": "chatcmpl-load", "object": "chat.completion", "model": model,
        "choices": [{ "index": 0, "message": { "role": "assistant", "content": content.to_string() }, "finish_reason": "stop" }]
    })
}

/// The fixture VLM: sleeps the stage's share of the cycle latency, then answers.
async fn chat(State(fixture): State<Arc<Fixture>>, body: Bytes) -> axum::response::Response {
    fixture.requests.fetch_add(1, Ordering::Relaxed);
    let body: Value = serde_json::from_slice(&body).unwrap_or(Value::Null);
    let model = body["model"].as_str().unwrap_or("").to_string();
    if model == "fixture-evaluator" {
        tokio::time::sleep(Duration::from_millis(fixture.evaluator_ms)).await;
        let scores = json!({"evaluations": [{"label": "closed door", "anxiety_reasoning": "It may swing open.", "anxiety_score": 2}]});
        axum::Json(completion(&model, &scores)).into_response()
    } else {
        tokio::time::sleep(Duration::from_millis(fixture.reasoner_ms)).await;
        let answer = json!({
            "description": "A corridor with a door.", "object_list": ["closed door", "wall"],
            "hazard_reasoning": "The closed door may swing open.", "hazardous_objects": ["closed door"]
        });
        axum::Json(completion(&model, &answer)).into_response()
    }
}

fn test_jpeg(width: u32) -> anyhow::Result<Vec<u8>> {
    let height = (width * 3 / 4).max(1);
    let img = image::RgbImage::from_fn(width, height, |x, y| {
        image::Rgb([(x * 255 / width) as u8, (y * 255 / height) as u8, ((x ^ y) & 0xff) as u8])
    });
    let mut out = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, 80).encode_image(&img)?;
    Ok(out)
}

#[derive(Default)]
struct Tally {
    overheads_ms: Vec<f64>,
    ok: u64,
    dropped: u64,
    failed: u64,
    no_reply: u64,
    errors: Vec<String>,
}

async fn robot(
    index: usize,
    session: zenoh::Session,
    args: Arc<Args>,
    jpeg: Arc<Vec<u8>>,
    stop_at: Instant,
) -> Tally {
    let mut tally = Tally::default();
    let id = format!("load-{index:04}");
    let Ok(robot_id) = RobotId::new(id.clone()) else {
        tally.failed += 1;
        return tally;
    };
    let key = KeySpace::default().reason(&robot_id);
    let interval = Duration::from_millis(args.keyframe_interval_ms);
    let vlm = Duration::from_millis(args.vlm_latency_ms);
    // Spread the robots' phases over one interval.
    let offset = interval.mul_f64(index as f64 / args.robots.max(1) as f64);
    tokio::time::sleep(offset).await;
    let mut next_send = Instant::now();
    let mut seq = 0u64;
    let mut previous: Vec<String> = Vec::new();
    while next_send < stop_at {
        tokio::time::sleep_until(next_send.into()).await;
        let sent_at = Instant::now();
        next_send = sent_at + interval;
        seq += 1;
        let keyframe = KeyframeRequest {
            robot_id: id.clone(),
            seq,
            stamp: seq as f64 * interval.as_secs_f64(),
            jpeg: jpeg.as_ref().clone(),
            previous_labels: previous.clone(),
            annotations: Vec::new(),
            sign_texts: Vec::new(),
        };
        let Ok(payload) = keyframe.encode() else {
            tally.failed += 1;
            continue;
        };
        let replies =
            match session.get(&key).payload(payload).timeout(vlm + Duration::from_secs(20)).await {
                Ok(replies) => replies,
                Err(e) => {
                    tally.failed += 1;
                    tally.errors.push(e.to_string());
                    continue;
                }
            };
        match replies.recv_async().await {
            Err(_) => tally.no_reply += 1,
            Ok(reply) => match reply.result() {
                Ok(sample) => match HazardReport::from_json(&sample.payload().to_bytes()) {
                    Ok(report) if report.keyframe_seq == seq => {
                        tally.ok += 1;
                        let round_trip = sent_at.elapsed();
                        tally
                            .overheads_ms
                            .push((round_trip.as_secs_f64() - vlm.as_secs_f64()) * 1e3);
                        previous = report.labels();
                    }
                    Ok(_) => {
                        tally.failed += 1;
                        tally.errors.push("report for another keyframe".into());
                    }
                    Err(e) => {
                        tally.failed += 1;
                        tally.errors.push(e.to_string());
                    }
                },
                Err(error) => {
                    let text = String::from_utf8_lossy(&error.payload().to_bytes()).into_owned();
                    if text.contains("superseded") {
                        tally.dropped += 1;
                    } else {
                        tally.failed += 1;
                        tally.errors.push(text);
                    }
                }
            },
        }
    }
    tally
}

fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let rank = ((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[rank - 1]
}

fn main() -> anyhow::Result<()> {
    let args = Arc::new(Args::parse());
    if args.robots == 0 || args.sessions == 0 {
        bail!("--robots and --sessions must be at least 1");
    }
    if !(0.0..=1.0).contains(&args.reasoner_share) {
        bail!("--reasoner-share must be within 0..1");
    }
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| "warn,zenoh=error".into()),
        )
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .init();
    let cloud_runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(args.cloud_threads)
        .enable_all()
        .build()?;
    let load_runtime =
        tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build()?;

    // The fixture VLM, loopback only.
    let reasoner_ms = (args.vlm_latency_ms as f64 * args.reasoner_share).round() as u64;
    let fixture = Arc::new(Fixture {
        requests: AtomicU64::new(0),
        reasoner_ms,
        evaluator_ms: args.vlm_latency_ms.saturating_sub(reasoner_ms),
    });
    let vlm_addr = load_runtime.block_on(async {
        let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await?;
        let addr = listener.local_addr()?;
        let app =
            Router::new().route("/v1/chat/completions", post(chat)).with_state(fixture.clone());
        tokio::spawn(async move {
            if let Err(e) = axum::serve(listener, app).await {
                eprintln!("fixture VLM failed: {e}");
            }
        });
        anyhow::Ok(addr)
    })?;

    // The cloud, in its own runtime.
    let store_dir = tempfile::tempdir()?;
    let zenoh_port = std::net::TcpListener::bind("127.0.0.1:0")?.local_addr()?.port();
    let mut config = CloudConfig {
        zenoh: ZenohSettings::peer(&[&format!("tcp/127.0.0.1:{zenoh_port}")], &[]),
        ..Default::default()
    };
    config.http.enabled = false;
    config.store.dir = store_dir.path().join("reports");
    config.store.fsync = match args.fsync.as_str() {
        "batch" => lac_cloud::store::FsyncPolicy::Batch,
        "never" => lac_cloud::store::FsyncPolicy::Never,
        other => bail!("--fsync must be batch or never, not {other}"),
    };
    config.reasoning.backend = BackendKind::Openai;
    config.reasoning.openai.reasoner.model = "fixture-reasoner".into();
    config.reasoning.openai.evaluator.model = "fixture-evaluator".into();
    config.vlm.base_url = format!("http://{vlm_addr}/v1");
    config.vlm.max_concurrent_requests = args.robots * 2 + 16;
    config.vlm.request_timeout_s = args.vlm_latency_ms as f64 / 1e3 + 30.0;
    let cloud =
        cloud_runtime.block_on(RunningCloud::start(config)).context("cannot start the cloud")?;

    let started = Instant::now();
    let tallies: Vec<Tally> = load_runtime.block_on(async {
        let mut sessions = Vec::new();
        for _ in 0..args.sessions {
            let settings = ZenohSettings::peer(&[], &[&format!("tcp/127.0.0.1:{zenoh_port}")]);
            let config = settings.to_config().map_err(|e| anyhow::anyhow!("{e}"))?;
            sessions.push(zenoh::open(config).await.map_err(|e| anyhow::anyhow!("{e}"))?);
        }
        // Wait until the cloud is reachable from every session.
        for session in &sessions {
            let mut reachable = false;
            for _ in 0..100 {
                let replies = session
                    .liveliness()
                    .get(KeySpace::default().health_cloud_wildcard())
                    .await
                    .map_err(|e| anyhow::anyhow!("{e}"))?;
                if replies.recv_async().await.is_ok() {
                    reachable = true;
                    break;
                }
                tokio::time::sleep(Duration::from_millis(100)).await;
            }
            if !reachable {
                bail!("the cloud is not reachable over zenoh");
            }
        }
        let jpeg = Arc::new(test_jpeg(args.image_width)?);
        let stop_at = Instant::now() + Duration::from_secs(args.duration_s);
        let tasks: Vec<_> = (0..args.robots)
            .map(|i| {
                tokio::spawn(robot(
                    i,
                    sessions[i % sessions.len()].clone(),
                    args.clone(),
                    jpeg.clone(),
                    stop_at,
                ))
            })
            .collect();
        let mut tallies = Vec::new();
        for task in tasks {
            tallies.push(task.await?);
        }
        for session in sessions {
            let _ = session.close().await;
        }
        anyhow::Ok(tallies)
    })?;
    let elapsed = started.elapsed();
    let cloud_metrics = cloud.metrics.encode();
    cloud_runtime.block_on(cloud.shutdown());

    let mut overheads: Vec<f64> =
        tallies.iter().flat_map(|t| t.overheads_ms.iter().copied()).collect();
    overheads.sort_by(f64::total_cmp);
    let sum = |f: fn(&Tally) -> u64| tallies.iter().map(f).sum::<u64>();
    let (ok, dropped, failed, no_reply) =
        (sum(|t| t.ok), sum(|t| t.dropped), sum(|t| t.failed), sum(|t| t.no_reply));
    let first_errors: Vec<&String> = tallies.iter().flat_map(|t| t.errors.iter()).take(5).collect();
    let summary = json!({
        "robots": args.robots,
        "vlm_latency_ms": args.vlm_latency_ms,
        "fsync": args.fsync,
        "keyframe_interval_ms": args.keyframe_interval_ms,
        "duration_s": args.duration_s,
        "elapsed_s": elapsed.as_secs_f64(),
        "reports": ok,
        // Reports per second of the sending window.
        "throughput_per_s": ok as f64 / args.duration_s.max(1) as f64,
        "target_per_s": args.robots as f64 * 1000.0 / args.keyframe_interval_ms as f64,
        "overhead_ms": {
            "p50": percentile(&overheads, 0.50),
            "p90": percentile(&overheads, 0.90),
            "p99": percentile(&overheads, 0.99),
            "max": overheads.last().copied().unwrap_or(f64::NAN),
        },
        "dropped": dropped,
        "failed": failed + no_reply,
        "no_reply": no_reply,
        "vlm_requests": fixture.requests.load(Ordering::Relaxed),
        "first_errors": first_errors,
        "cloud_stored_records": cloud_metrics
            .lines()
            .find(|l| l.starts_with("lac_cloud_stored_records_total "))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|v| v.parse::<f64>().ok()),
    });
    if args.json {
        println!("{summary}");
    } else {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    }
    if failed + no_reply > 0 {
        std::process::exit(1);
    }
    Ok(())
}
