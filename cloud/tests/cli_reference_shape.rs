//! `lac-cloud reason` end to end with the evaluator answering in the reference
//! implementation's shape (parallel `anxiety_reasoning` / `anxiety_score` maps keyed by
//! hazard label), plain and fenced, and after a list-shape answer that had to be re-asked.

mod common;

use common::{Fixture, REASONER_OK, Scripted, jpeg};
use lac_shared::HazardReport;
use std::process::Command;

/// Scores for REASONER_OK's hazards, keyed as a model might write them.
const REFERENCE: &str = r#"{"anxiety_reasoning": {"closed door": "It may swing open into me.", "Wet Floor Sign": "I may slip."}, "anxiety_score": {"Closed door": 1, "wet floor sign": "3"}}"#;

fn run(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_lac-cloud"))
        .args(args)
        .env_remove("OPENAI_BASE_URL")
        .env_remove("RUST_LOG")
        .env("OPENAI_API_KEY", "sk-cli-test")
        .output()
        .unwrap()
}

/// Runs `lac-cloud reason --json` against a fixture answering `script`.
async fn reason_with(script: Vec<Scripted>) -> (std::process::Output, Fixture) {
    let fixture = Fixture::start(script).await;
    let dir = tempfile::tempdir().unwrap();
    let image = dir.path().join("frame.jpg");
    std::fs::write(&image, jpeg(32, 24, [90, 90, 90])).unwrap();
    let base_url = fixture.base_url();
    let output = tokio::task::spawn_blocking(move || {
        let out =
            run(&["reason", "--image", image.to_str().unwrap(), "--base-url", &base_url, "--json"]);
        drop(dir);
        out
    })
    .await
    .unwrap();
    (output, fixture)
}

fn hazards(output: &std::process::Output) -> Vec<(String, u8, String)> {
    assert!(output.status.success(), "stderr: {}", String::from_utf8_lossy(&output.stderr));
    let report = HazardReport::from_json(output.stdout.trim_ascii()).unwrap();
    report.hazards.into_iter().map(|h| (h.label, h.anxiety, h.reasoning)).collect()
}

fn expected() -> Vec<(String, u8, String)> {
    vec![
        ("closed door".into(), 1, "It may swing open into me.".into()),
        ("wet floor sign".into(), 3, "I may slip.".into()),
    ]
}

#[tokio::test(flavor = "multi_thread")]
async fn the_reference_shape_is_a_report() {
    let (output, fixture) = reason_with(vec![
        Scripted::Content(REASONER_OK.into()),
        Scripted::Content(REFERENCE.into()),
    ])
    .await;
    assert_eq!(hazards(&output), expected());
    // Read on the first answer: no re-ask.
    assert_eq!(fixture.received().len(), 2);
}

#[tokio::test(flavor = "multi_thread")]
async fn the_reference_shape_fenced_with_prose() {
    let fenced = format!("Here are the scores:\n```json\n{REFERENCE}\n```\nStay safe.");
    let (output, _) =
        reason_with(vec![Scripted::Content(REASONER_OK.into()), Scripted::Content(fenced)]).await;
    assert_eq!(hazards(&output), expected());
}

/// A list-shape answer with a score out of range is re-asked; the repair comes back in the
/// reference shape and is used.
#[tokio::test(flavor = "multi_thread")]
async fn a_list_answer_repaired_in_the_reference_shape() {
    let out_of_range = r#"{"evaluations":[{"label":"closed door","anxiety_score":5},{"label":"wet floor sign","anxiety_score":3}]}"#;
    let (output, fixture) = reason_with(vec![
        Scripted::Content(REASONER_OK.into()),
        Scripted::Content(out_of_range.into()),
        Scripted::Content(REFERENCE.into()),
    ])
    .await;
    assert_eq!(hazards(&output), expected());
    let sent = fixture.received();
    assert_eq!(sent.len(), 3);
    let follow_up = sent[2].body["messages"][3]["content"].as_str().unwrap();
    assert!(follow_up.contains("evaluations[0].anxiety_score"), "{follow_up}");
}

/// A reference-shape answer missing a hazard's score, twice: exit 2 naming the score.
#[tokio::test(flavor = "multi_thread")]
async fn a_reasoning_without_its_score_fails_naming_it() {
    let partial = r#"{"anxiety_reasoning": {"closed door": "may open", "wet floor sign": "slip"}, "anxiety_score": {"closed door": 2}}"#;
    let (output, _) = reason_with(vec![
        Scripted::Content(REASONER_OK.into()),
        Scripted::Content(partial.into()),
        Scripted::Content(partial.into()),
    ])
    .await;
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("anxiety_score.wet floor sign"), "{stderr}");
}
