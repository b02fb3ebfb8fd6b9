//! The HTTP API of a running cloud (openai backend against the fixture server):
//! `POST /api/v1/reason`, robots, history with `since`, latest report and keyframe,
//! metrics, health, the bearer token, and clear 4xx errors.

mod common;

use common::{EVALUATOR_OK, Fixture, REASONER_OK, Scripted, cloud_config, jpeg};
use lac_cloud::service::RunningCloud;
use lac_cloud::vlm::RetryPolicy;
use lac_shared::HazardReport;
use lac_tests::free_port;
use serde_json::Value;

const TOKEN: &str = "dashboard-secret";

async fn start(fixture: &Fixture, dir: &std::path::Path) -> (RunningCloud, String) {
    let mut config = cloud_config(free_port(), dir);
    config.vlm.base_url = fixture.base_url();
    config.vlm.retry = RetryPolicy { max_attempts: 1, ..Default::default() };
    config.http.max_body_bytes = 256 * 1024;
    let token_file = dir.join("token");
    std::fs::write(&token_file, format!("{TOKEN}\n")).unwrap();
    config.http.bearer_token_file = Some(token_file);
    let cloud = RunningCloud::start(config).await.unwrap();
    let base = format!("http://{}", cloud.http_addr().unwrap());
    (cloud, base)
}

#[tokio::test(flavor = "multi_thread")]
async fn api_end_to_end() {
    let script = vec![
        Scripted::Content(REASONER_OK.into()),
        Scripted::Content(EVALUATOR_OK.into()),
        Scripted::Status { code: 500, retry_after: None },
    ];
    let fixture = Fixture::start(script).await;
    let dir = tempfile::tempdir().unwrap();
    let (cloud, base) = start(&fixture, dir.path()).await;
    let http = reqwest::Client::new();
    let get = |path: &str| http.get(format!("{base}{path}")).bearer_auth(TOKEN).send();

    // Health needs no token; everything else does.
    let health: Value =
        http.get(format!("{base}/healthz")).send().await.unwrap().json().await.unwrap();
    assert_eq!(health["status"], "ok");
    assert_eq!(health["backend"], "openai");
    let denied = http.get(format!("{base}/api/v1/robots")).send().await.unwrap();
    assert_eq!(denied.status(), 401);
    let wrong = http.get(format!("{base}/metrics")).bearer_auth("nope").send().await.unwrap();
    assert_eq!(wrong.status(), 401);
    assert_eq!(
        http.get(format!("{base}/?access_token={TOKEN}")).send().await.unwrap().status(),
        200
    );

    // One reasoning cycle over HTTP.
    let before = lac_cloud::store::now_unix_ms();
    let image = jpeg(48, 32, [40, 40, 200]);
    let response = http
        .post(format!("{base}/api/v1/reason?robot_id=cart7&seq=5&stamp=2.5&prev=closed%20door"))
        .bearer_auth(TOKEN)
        .header("content-type", "image/jpeg")
        .body(image.clone())
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), 200);
    let report: HazardReport = HazardReport::from_json(&response.bytes().await.unwrap()).unwrap();
    assert_eq!((report.robot_id.as_str(), report.keyframe_seq, report.stamp), ("cart7", 5, 2.5));
    assert_eq!(report.hazards.iter().map(|h| h.anxiety).collect::<Vec<_>>(), [2, 3]);
    assert!(fixture.received()[0].user_text().contains(r#"["closed door"]"#));

    // A failing cycle is a 502 naming the VLM error, and is logged too.
    let failed = http
        .post(format!("{base}/api/v1/reason?robot_id=cart7&seq=6"))
        .bearer_auth(TOKEN)
        .body(image.clone())
        .send()
        .await
        .unwrap();
    assert_eq!(failed.status(), 502);
    let body: Value = failed.json().await.unwrap();
    assert!(body["error"].as_str().unwrap().contains("HTTP 500"), "{body}");

    let robots: Value = get("/api/v1/robots").await.unwrap().json().await.unwrap();
    let robot = &robots["robots"][0];
    assert_eq!(robot["robot_id"], "cart7");
    assert_eq!(robot["records"], 2);
    assert_eq!(robot["failures"], 1);
    assert_eq!(robot["latest_report_seq"], 5);
    assert_eq!(robot["latest_hazards"][1]["label"], "wet floor sign");
    assert_eq!(robot["link"], "online");

    let history: Value = get("/api/v1/robots/cart7/reports").await.unwrap().json().await.unwrap();
    let records = history["records"].as_array().unwrap();
    assert_eq!(records.len(), 2);
    assert_eq!(records[0]["report"]["keyframe_seq"], 5);
    assert!(records[1]["error"].as_str().unwrap().contains("500"));
    let since = (before as f64 / 1000.0) - 60.0;
    let recent: Value = get(&format!("/api/v1/robots/cart7/reports?since={since}&limit=1"))
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(recent["records"].as_array().unwrap().len(), 1);
    assert_eq!(recent["records"][0]["keyframe_seq"], 6);
    let future = lac_cloud::store::now_unix_ms() as f64 / 1000.0 + 60.0;
    let none: Value = get(&format!("/api/v1/robots/cart7/reports?since={future}"))
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert!(none["records"].as_array().unwrap().is_empty());

    let latest: Value =
        get("/api/v1/robots/cart7/reports/latest").await.unwrap().json().await.unwrap();
    assert_eq!(latest["report"]["keyframe_seq"], 5);
    let keyframe = get("/api/v1/robots/cart7/keyframe/latest.jpg").await.unwrap();
    assert_eq!(keyframe.headers()["content-type"], "image/jpeg");
    assert_eq!(keyframe.headers()["x-keyframe-seq"], "6");
    assert_eq!(keyframe.bytes().await.unwrap().as_ref(), image.as_slice());

    let metrics = get("/metrics").await.unwrap().text().await.unwrap();
    assert!(
        metrics.contains(r#"lac_cloud_cycles_total{source="openai",outcome="ok"} 1"#),
        "{metrics}"
    );
    assert!(
        metrics.contains(r#"lac_cloud_cycles_total{source="openai",outcome="error"} 1"#),
        "{metrics}"
    );
    assert!(metrics.contains(r#"lac_cloud_vlm_attempts_total{reason="http_500"} 1"#), "{metrics}");
    assert!(
        metrics.contains("lac_cloud_stage_latency_seconds_count{stage=\"reasoner\"} 1"),
        "{metrics}"
    );
    assert!(!metrics.contains(TOKEN));

    // Clear 4xx errors.
    let status = |r: reqwest::Response| r.status().as_u16();
    assert_eq!(status(get("/api/v1/robots/nobody/reports/latest").await.unwrap()), 404);
    assert_eq!(status(get("/api/v1/robots/nobody/keyframe/latest.jpg").await.unwrap()), 404);
    assert_eq!(status(get("/api/v1/robots/nobody/costmap.png").await.unwrap()), 404);
    assert_eq!(status(get("/api/v1/robots/cart7/reports?since=yesterday").await.unwrap()), 400);
    assert_eq!(status(get("/no/such/route").await.unwrap()), 404);
    let post = |body: Vec<u8>, content_type: &str| {
        http.post(format!("{base}/api/v1/reason"))
            .bearer_auth(TOKEN)
            .header("content-type", content_type)
            .body(body)
            .send()
    };
    let not_jpeg = post(b"GIF89a".to_vec(), "image/jpeg").await.unwrap();
    assert_eq!(not_jpeg.status(), 400);
    let message: Value = not_jpeg.json().await.unwrap();
    assert!(message["error"].as_str().unwrap().contains("jpeg"), "{message}");
    assert_eq!(post(image.clone(), "text/plain").await.unwrap().status(), 415);
    assert_eq!(post(Vec::new(), "image/jpeg").await.unwrap().status(), 400);
    assert_eq!(post(vec![0xff; 300 * 1024], "image/jpeg").await.unwrap().status(), 413);
    let bad_id = http
        .post(format!("{base}/api/v1/reason?robot_id=a%2Fb"))
        .bearer_auth(TOKEN)
        .body(image.clone())
        .send()
        .await
        .unwrap();
    assert_eq!(bad_id.status(), 400);
    // Nothing of the above reached the VLM.
    assert_eq!(fixture.received().len(), 3);
    cloud.shutdown().await;
}
