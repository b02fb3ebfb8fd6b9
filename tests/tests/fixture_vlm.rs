//! The fixture VLM binary against the cloud's real `openai` backend: the hazards the
//! cloud parses from the fixture's answers are the ones in the replies file, and the
//! fixture counts one reasoner and one evaluator request per keyframe.

use lac_cloud::metrics::Metrics;
use lac_cloud::reason::prompts::Prompts;
use lac_cloud::reason::{OpenAiReasoner, OpenAiSettings, Reasoner};
use lac_cloud::vlm::{VlmClient, VlmSettings};
use lac_shared::KeyframeRequest;
use serde_json::Value;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command};
use std::sync::Arc;
use std::time::{Duration, Instant};

const WAIT: Duration = Duration::from_secs(60);

fn replies_file() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../deploy/compose/vlm-replies.json")
}

struct FixtureProcess(Child);

impl Drop for FixtureProcess {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// A plain HTTP/1.1 GET; the body, or `None` while the server is not answering.
fn http_get(port: u16, path: &str) -> Option<String> {
    let mut stream = std::net::TcpStream::connect(("127.0.0.1", port)).ok()?;
    stream.set_read_timeout(Some(Duration::from_secs(10))).ok()?;
    write!(stream, "GET {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n").ok()?;
    let mut response = String::new();
    stream.read_to_string(&mut response).ok()?;
    let (head, body) = response.split_once("\r\n\r\n")?;
    head.starts_with("HTTP/1.1 200").then(|| body.to_string())
}

fn start_fixture() -> (FixtureProcess, u16) {
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let child = Command::new(env!("CARGO_BIN_EXE_fixture-vlm"))
        .args(["--listen", &format!("127.0.0.1:{port}"), "--latency-ms", "20", "--replies"])
        .arg(replies_file())
        .spawn()
        .expect("fixture-vlm starts");
    let process = FixtureProcess(child);
    let started = Instant::now();
    while http_get(port, "/healthz").is_none() {
        assert!(started.elapsed() < WAIT, "fixture-vlm never answered /healthz");
        std::thread::sleep(Duration::from_millis(50));
    }
    (process, port)
}

fn keyframe() -> KeyframeRequest {
    let img = image::RgbImage::from_pixel(64, 48, image::Rgb([139, 94, 58]));
    let mut jpeg = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, 90).encode_image(&img).unwrap();
    KeyframeRequest {
        robot_id: "go1".into(),
        seq: 7,
        stamp: 1.75,
        jpeg,
        previous_labels: Vec::new(),
        annotations: Vec::new(),
        sign_texts: Vec::new(),
    }
}

#[tokio::test(flavor = "multi_thread")]
async fn the_cloud_parses_the_fixtures_answers_into_the_files_hazards() {
    let (_fixture, port) = start_fixture();
    let replies: Value =
        serde_json::from_str(&std::fs::read_to_string(replies_file()).unwrap()).unwrap();

    let metrics = Arc::new(Metrics::new());
    let vlm = VlmSettings { base_url: format!("http://127.0.0.1:{port}/v1"), ..Default::default() };
    let client = VlmClient::new(vlm, None, metrics.clone()).unwrap();
    let reasoner = OpenAiReasoner::new(
        Arc::new(client),
        Prompts::default(),
        OpenAiSettings::default(),
        metrics,
    );
    let report = reasoner.reason(&keyframe()).await.expect("a hazard report");

    let expected: Vec<(String, u8)> = replies["evaluator"]["evaluations"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| {
            (e["label"].as_str().unwrap().to_string(), e["anxiety_score"].as_u64().unwrap() as u8)
        })
        .collect();
    let got: Vec<(String, u8)> =
        report.hazards.iter().map(|h| (h.label.clone(), h.anxiety)).collect();
    assert_eq!(got, expected);
    assert_eq!(got, vec![("closed door".to_string(), 3)], "the dynamic door scenario's label");
    assert_eq!(report.hazard_reasoning, replies["reasoner"]["hazard_reasoning"].as_str().unwrap());
    assert_eq!(report.source, "openai");

    let stats: Value = serde_json::from_str(&http_get(port, "/stats").unwrap()).unwrap();
    assert_eq!(stats["requests"]["reasoner"], 1);
    assert_eq!(stats["requests"]["evaluator"], 1);
    let models: Value = serde_json::from_str(&http_get(port, "/v1/models").unwrap()).unwrap();
    assert_eq!(models["object"], "list");
}
