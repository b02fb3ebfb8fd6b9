//! `lac-edge replay` with live hazards: `--cloud` asks a spawned `lac-cloud` (its `openai`
//! backend pointed at a fake OpenAI-compatible server in this test) over zenoh on
//! loopback, `--base-url` asks the fake server directly. On a recording of the dynamic
//! door scenario, the answers' hazard lands in the map, and the `reports.jsonl` each
//! replay writes, given back with `--reports`, rebuilds the same hazard cells offline.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

use lac_edge::replay::ReplayInput;
use lac_edge::replay::lac_mcap::LacRecording;
use serde_json::{Value, json};

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// One `lac-sim run --record` of the dynamic door scenario, shared by the tests.
struct Recording {
    _dir: tempfile::TempDir,
    mcap: PathBuf,
    /// The hazard label the run's reports name first.
    label: String,
}

fn recording() -> &'static Recording {
    static RUN: OnceLock<Recording> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = tempfile::tempdir().expect("temp dir");
        let mcap = dir.path().join("run.mcap");
        let out = Command::new(lac_tests::cargo_bin("lac-sim", "lac-sim"))
            .args(["run", "--scenario"])
            .arg(workspace().join("sim/scenarios/dynamic_door.toml"))
            .args(["--method", "lac", "--runs", "1", "--out"])
            .arg(dir.path().join("out"))
            .arg("--record")
            .arg(&mcap)
            .current_dir(workspace())
            .output()
            .expect("lac-sim runs");
        assert!(out.status.success(), "lac-sim: {}", String::from_utf8_lossy(&out.stderr));
        let (_, inputs) = LacRecording::read_all(&mcap).expect("recording reads");
        let label = inputs
            .iter()
            .find_map(|i| match i {
                ReplayInput::Report { report, .. } => {
                    report.hazards.first().map(|h| h.label.clone())
                }
                _ => None,
            })
            .expect("the run's reports name a hazard");
        Recording { _dir: dir, mcap, label }
    })
}

/// A tiny OpenAI-compatible chat-completions server: the reasoner stage names `label`
/// hazardous, the evaluator stage scores it 3. Counts requests and keeps the models asked.
struct FakeVlm {
    port: u16,
    requests: Arc<AtomicU64>,
    models: Arc<Mutex<Vec<String>>>,
}

fn completion(content: &Value) -> String {
    json!({
        "id": "chatcmpl-fake", "object": "chat.completion", "model": "fake-vlm",
        "choices": [{"index": 0, "finish_reason": "stop",
                     "message": {"role": "assistant", "content": content.to_string()}}]
    })
    .to_string()
}

fn serve_connection(
    stream: TcpStream,
    label: &str,
    requests: &AtomicU64,
    models: &Mutex<Vec<String>>,
) {
    let Ok(mut writer) = stream.try_clone() else { return };
    let mut reader = BufReader::new(stream);
    loop {
        let mut length = 0usize;
        let mut line = String::new();
        // Request line and headers.
        let mut first = true;
        loop {
            line.clear();
            match reader.read_line(&mut line) {
                Ok(0) | Err(_) => return,
                Ok(_) => {}
            }
            if first {
                first = false;
                continue;
            }
            let trimmed = line.trim_end();
            if trimmed.is_empty() {
                break;
            }
            if let Some((name, value)) = trimmed.split_once(':')
                && name.eq_ignore_ascii_case("content-length")
            {
                length = value.trim().parse().unwrap_or(0);
            }
        }
        let mut body = vec![0u8; length];
        if reader.read_exact(&mut body).is_err() {
            return;
        }
        requests.fetch_add(1, Ordering::SeqCst);
        let request: Value = serde_json::from_slice(&body).unwrap_or(Value::Null);
        models.lock().expect("models").push(request["model"].as_str().unwrap_or("").to_owned());
        let text = String::from_utf8_lossy(&body);
        let content = if text.contains("anxiety_scores") {
            json!({"evaluations": [{"label": label, "anxiety_reasoning": "It may hit me.",
                                    "anxiety_score": 3}]})
        } else {
            json!({"description": "A corridor.", "object_list": [label, "wall"],
                   "hazard_reasoning": format!("The {label} may move into my path."),
                   "hazardous_objects": [label]})
        };
        let answer = completion(&content);
        let response = format!(
            "HTTP/1.1 200 OK\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n{answer}",
            answer.len()
        );
        if writer.write_all(response.as_bytes()).is_err() {
            return;
        }
    }
}

impl FakeVlm {
    fn start(label: &str) -> Self {
        let listener = TcpListener::bind("127.0.0.1:0").expect("bind");
        let port = listener.local_addr().expect("addr").port();
        let requests = Arc::new(AtomicU64::new(0));
        let models = Arc::new(Mutex::new(Vec::new()));
        let (r, m, label) = (requests.clone(), models.clone(), label.to_owned());
        std::thread::spawn(move || {
            for stream in listener.incoming().flatten() {
                let (r, m, label) = (r.clone(), m.clone(), label.clone());
                std::thread::spawn(move || serve_connection(stream, &label, &r, &m));
            }
        });
        Self { port, requests, models }
    }

    fn base_url(&self) -> String {
        format!("http://127.0.0.1:{}/v1", self.port)
    }
}

fn replay(input: &Path, out: &Path, extra: &[&str]) -> Value {
    let result = Command::new(env!("CARGO_BIN_EXE_lac-edge"))
        .args(["replay", "--input"])
        .arg(input)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .expect("lac-edge runs");
    assert!(
        result.status.success(),
        "lac-edge replay {extra:?} failed:\n{}",
        String::from_utf8_lossy(&result.stderr)
    );
    serde_json::from_slice(&std::fs::read(out.join("summary.json")).expect("summary.json"))
        .expect("summary parses")
}

fn hazard_cells(out: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(out.join("hazard_cells.json")).expect("hazard cells"))
        .expect("hazard cells parse")
}

/// Checks a live replay's summary and log, then repeats it offline from the log.
fn check_live_replay_and_offline_repeat(summary: &Value, out: &Path, source: &str, label: &str) {
    let reports = &summary["reports"];
    assert_eq!(reports["source"], source, "{summary}");
    assert!(reports["applied"].as_u64().unwrap_or(0) >= 1, "{reports}");
    let hazards = summary["hazards"].as_array().expect("hazards");
    let found = hazards.iter().find(|h| h["label"] == label);
    let found = found.unwrap_or_else(|| panic!("no {label:?} cells: {hazards:?}"));
    assert!(found["cells"].as_u64().unwrap_or(0) > 0, "{found}");
    let outputs = summary["outputs"].as_array().expect("outputs");
    assert!(outputs.iter().any(|o| o == "reports.jsonl"), "{outputs:?}");

    let log = std::fs::read_to_string(out.join("reports.jsonl")).expect("reports.jsonl");
    let lines: Vec<Value> =
        log.lines().map(|l| serde_json::from_str(l).expect("log line parses")).collect();
    assert_eq!(lines.len() as u64, summary["keyframes_sent"].as_u64().unwrap_or(0));
    let answered = lines.iter().filter(|l| l["report"]["hazards"][0]["label"] == label).count();
    assert!(answered >= 1, "{log}");
    assert!(lines.iter().all(|l| l["round_trip_ms"].as_f64().is_some_and(|ms| ms >= 0.0)));

    // Offline, from the log: the same hazard cells.
    let again = out.with_extension("offline");
    let log_path = out.join("reports.jsonl");
    let offline =
        replay(&recording().mcap, &again, &["--reports", log_path.to_str().expect("utf-8 path")]);
    assert_eq!(offline["reports"]["source"], "reports");
    assert_eq!(offline["reports"]["applied"], reports["applied"]);
    assert_eq!(offline["hazards"], summary["hazards"]);
    assert_eq!(hazard_cells(&again), hazard_cells(out));
}

#[test]
fn cloud_replay_applies_the_clouds_reports_and_its_log_repeats_offline() {
    let rec = recording();
    let vlm = FakeVlm::start(&rec.label);
    let dir = tempfile::tempdir().expect("temp dir");
    let zenoh_port = lac_tests::free_port();
    let http_port = lac_tests::free_port();
    let config = format!(
        r#"
[service]
cloud_id = "replay-test-cloud"
[zenoh]
listen = ["tcp/127.0.0.1:{zenoh_port}"]
[http]
listen = "127.0.0.1:{http_port}"
[store]
dir = "log"
[reasoning]
backend = "openai"
[vlm]
base_url = "{}"
"#,
        vlm.base_url()
    );
    let config_path = dir.path().join("cloud.toml");
    std::fs::write(&config_path, config).expect("write config");
    let _cloud = lac_tests::Spawned::builder(
        lac_tests::cargo_bin("lac-cloud", "lac-cloud"),
        dir.path().join("cloud.log"),
    )
    .args(["serve", "--config"])
    .arg(&config_path)
    .spawn();

    let out = dir.path().join("cloud");
    let endpoint = format!("tcp/127.0.0.1:{zenoh_port}");
    let summary = replay(&rec.mcap, &out, &["--cloud", "--connect", &endpoint]);
    assert!(vlm.requests.load(Ordering::SeqCst) >= 2, "the cloud asked the fake VLM");
    check_live_replay_and_offline_repeat(&summary, &out, "cloud", &rec.label);
}

#[test]
fn base_url_replay_asks_the_vlm_directly_and_its_log_repeats_offline() {
    let rec = recording();
    let vlm = FakeVlm::start(&rec.label);
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("openai");
    let url = vlm.base_url();
    let summary = replay(
        &rec.mcap,
        &out,
        &["--base-url", &url, "--model", "fake-vlm-1", "--api-key-env", "LAC_TEST_NO_KEY"],
    );
    let models = vlm.models.lock().expect("models").clone();
    assert!(models.len() >= 2 && models.iter().all(|m| m == "fake-vlm-1"), "{models:?}");
    check_live_replay_and_offline_repeat(&summary, &out, "openai", &rec.label);
}
