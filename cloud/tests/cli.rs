//! `lac-cloud reason` end to end: the binary against the fixture server prints the
//! report JSON and exits 0, or prints one error line and exits 2.

mod common;

use common::{EVALUATOR_OK, Fixture, REASONER_OK, Scripted, jpeg};
use lac_shared::HazardReport;
use std::process::Command;

fn run(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_lac-cloud"))
        .args(args)
        .env_remove("OPENAI_BASE_URL")
        .env_remove("RUST_LOG")
        .env("OPENAI_API_KEY", "sk-cli-test")
        .output()
        .unwrap()
}

#[tokio::test(flavor = "multi_thread")]
async fn reason_prints_the_report() {
    let fixture = Fixture::start(vec![
        Scripted::Content(REASONER_OK.into()),
        Scripted::Content(EVALUATOR_OK.into()),
    ])
    .await;
    let dir = tempfile::tempdir().unwrap();
    let image = dir.path().join("frame.jpg");
    std::fs::write(&image, jpeg(32, 24, [90, 90, 90])).unwrap();
    let base_url = fixture.base_url();
    let output = tokio::task::spawn_blocking(move || {
        run(&[
            "reason",
            "--image",
            image.to_str().unwrap(),
            "--prev",
            "closed door, cart",
            "--base-url",
            &base_url,
            "--reasoner-model",
            "qwen2.5-vl",
            "--evaluator-model",
            "qwen2.5-vl-mini",
            "--json",
        ])
    })
    .await
    .unwrap();
    assert!(output.status.success(), "stderr: {}", String::from_utf8_lossy(&output.stderr));
    let report = HazardReport::from_json(output.stdout.trim_ascii()).unwrap();
    assert_eq!(report.hazards.iter().map(|h| h.anxiety).collect::<Vec<_>>(), [2, 3]);
    assert_eq!(report.models["reasoner"], "qwen2.5-vl");
    let sent = fixture.received();
    assert_eq!(sent[1].model(), "qwen2.5-vl-mini");
    assert!(sent[0].user_text().contains(r#"["closed door","cart"]"#));
    assert_eq!(sent[0].headers["authorization"], "Bearer sk-cli-test");
    // The key is never printed.
    assert!(!String::from_utf8_lossy(&output.stdout).contains("sk-cli-test"));
}

#[tokio::test(flavor = "multi_thread")]
async fn reason_errors_are_one_line_and_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let image = dir.path().join("frame.jpg");
    std::fs::write(&image, b"this is not a jpeg").unwrap();
    let bad = image.to_str().unwrap().to_string();
    let output = tokio::task::spawn_blocking(move || {
        run(&["reason", "--image", &bad, "--base-url", "http://127.0.0.1:9/v1"])
    })
    .await
    .unwrap();
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("not a usable keyframe"), "{stderr}");

    // A server that always fails: the error names the HTTP status.
    let fixture = Fixture::start(
        (0..8).map(|_| Scripted::Status { code: 503, retry_after: Some("0".into()) }).collect(),
    )
    .await;
    let good = dir.path().join("good.jpg");
    std::fs::write(&good, jpeg(8, 8, [1, 2, 3])).unwrap();
    let (good, base_url) = (good.to_str().unwrap().to_string(), fixture.base_url());
    let output = tokio::task::spawn_blocking(move || {
        run(&["reason", "--image", &good, "--base-url", &base_url])
    })
    .await
    .unwrap();
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("503"), "{stderr}");
    assert!(!stderr.contains("sk-cli-test"));
}
