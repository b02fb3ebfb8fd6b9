//! The `openai` backend against a scripted OpenAI-compatible server: what real servers
//! return (fences, prose, "None", malformed then repaired), rate limits, server errors,
//! slow and oversized responses, and what the client actually sent.

mod common;

use base64::Engine;
use common::{EVALUATOR_OK, Fixture, REASONER_OK, Scripted, jpeg, keyframe};
use lac_cloud::metrics::Metrics;
use lac_cloud::reason::parse::ParseError;
use lac_cloud::reason::prompts::Prompts;
use lac_cloud::reason::{EvaluatorInput, OpenAiReasoner, OpenAiSettings, ReasonError, Reasoner};
use lac_cloud::vlm::{ApiKey, ResponseFormatMode, RetryPolicy, VlmClient, VlmError, VlmSettings};
use std::sync::Arc;
use std::time::{Duration, Instant};

fn settings(fixture: &Fixture) -> VlmSettings {
    VlmSettings {
        base_url: fixture.base_url(),
        request_timeout_s: 5.0,
        retry: RetryPolicy {
            max_attempts: 3,
            initial_backoff_s: 0.01,
            max_backoff_s: 0.05,
            max_retry_after_s: 5.0,
        },
        ..Default::default()
    }
}

fn reasoner(vlm: VlmSettings, openai: OpenAiSettings) -> OpenAiReasoner {
    let metrics = Arc::new(Metrics::new());
    let client = VlmClient::new(vlm, ApiKey::new("sk-test-key"), metrics.clone()).unwrap();
    OpenAiReasoner::new(Arc::new(client), Prompts::default(), openai, metrics)
}

/// The stage and the VLM client's own error inside a [`ReasonError::Vlm`].
fn vlm_error(err: &ReasonError) -> Option<(&'static str, &VlmError)> {
    match err {
        ReasonError::Vlm { stage, error } => Some((*stage, error.downcast_ref::<VlmError>()?)),
        _ => None,
    }
}

fn content(s: &str) -> Scripted {
    Scripted::Content(s.to_string())
}

#[tokio::test(flavor = "multi_thread")]
async fn success_and_what_the_client_sent() {
    let fixture = Fixture::start(vec![content(REASONER_OK), content(EVALUATOR_OK)]).await;
    let image = jpeg(64, 48, [200, 30, 30]);
    let backend = reasoner(settings(&fixture), OpenAiSettings::default());
    let report = backend
        .reason(&keyframe("go1", 42, image.clone(), &["closed door", "cart"]))
        .await
        .unwrap();

    let got: Vec<(&str, u8)> =
        report.hazards.iter().map(|h| (h.label.as_str(), h.anxiety)).collect();
    assert_eq!(got, [("closed door", 2), ("wet floor sign", 3)]);
    assert_eq!(report.hazards[1].reasoning, "I may slip.");
    assert_eq!((report.robot_id.as_str(), report.keyframe_seq, report.stamp), ("go1", 42, 10.5));
    assert_eq!(report.hazard_reasoning, "The closed door may swing open into the corridor.");
    assert_eq!(report.object_list, ["closed door", "wall"]);
    assert_eq!(report.source, "openai");
    assert_eq!(report.models["reasoner"], "gpt-4o-2024-11-20");
    assert_eq!(report.models["evaluator"], "gpt-4o-mini");
    assert!(report.latency_ms["reasoner"] > 0.0 && report.latency_ms["evaluator"] > 0.0);

    let sent = fixture.received();
    assert_eq!(sent.len(), 2);
    let expected_url = format!(
        "data:image/jpeg;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&image)
    );
    for request in &sent {
        assert_eq!(request.image_url(), expected_url);
        assert_eq!(request.headers["authorization"], "Bearer sk-test-key");
        assert_eq!(request.body["temperature"], 0.1);
        assert_eq!(request.body["response_format"]["type"], "json_schema");
        assert_eq!(request.body["response_format"]["json_schema"]["strict"], true);
    }
    assert_eq!(sent[0].model(), "gpt-4o-2024-11-20");
    assert_eq!(sent[1].model(), "gpt-4o-mini");
    assert_eq!(sent[0].body["response_format"]["json_schema"]["name"], "hazard_reasoning");
    let reasoner_schema = &sent[0].body["response_format"]["json_schema"]["schema"];
    assert!(
        reasoner_schema["required"].as_array().unwrap().iter().any(|f| f == "hazardous_objects")
    );
    let evaluator_schema = &sent[1].body["response_format"]["json_schema"]["schema"];
    assert_eq!(
        evaluator_schema["properties"]["evaluations"]["items"]["properties"]["anxiety_score"]["enum"],
        serde_json::json!([1, 2, 3])
    );
    // The previous keyframe's hazards are in the reasoner's prompt.
    assert!(sent[0].user_text().contains(r#"["closed door","cart"]"#), "{}", sent[0].user_text());
    assert!(sent[0].system().contains("hazardous_objects"));
    // The evaluator sees the reasoning and the objects to score.
    assert!(sent[1].user_text().contains("The closed door may swing open"));
    assert!(
        sent[1].user_text().contains(r#"["closed door","wet floor sign"]"#),
        "{}",
        sent[1].user_text()
    );
    assert!(sent[1].system().contains("anxiety_score"));
}

#[tokio::test(flavor = "multi_thread")]
async fn fenced_and_prose_wrapped_answers() {
    let fenced = format!("```json\n{REASONER_OK}\n```");
    let prose = format!("Here are the scores you asked for:\n{EVALUATOR_OK}\nStay safe!");
    let fixture = Fixture::start(vec![content(&fenced), content(&prose)]).await;
    let report = reasoner(settings(&fixture), OpenAiSettings::default())
        .reason(&keyframe("go1", 1, jpeg(16, 16, [0, 0, 0]), &[]))
        .await
        .unwrap();
    assert_eq!(report.hazards.iter().map(|h| h.anxiety).collect::<Vec<_>>(), [2, 3]);
    assert!(fixture.received()[0].user_text().contains("previous keyframe: None"));
}

#[tokio::test(flavor = "multi_thread")]
async fn none_means_no_hazards_and_no_evaluator_call() {
    let none = r#"{"description":"An empty hall.","object_list":["wall"],"hazard_reasoning":"Nothing can move.","hazardous_objects":"None"}"#;
    let fixture = Fixture::start(vec![content(none)]).await;
    let report = reasoner(settings(&fixture), OpenAiSettings::default())
        .reason(&keyframe("go1", 1, jpeg(16, 16, [0, 0, 0]), &[]))
        .await
        .unwrap();
    assert!(report.hazards.is_empty());
    assert_eq!(report.hazard_reasoning, "Nothing can move.");
    assert_eq!(fixture.received().len(), 1);
    assert!(!report.latency_ms.contains_key("evaluator"));
}

#[tokio::test(flavor = "multi_thread")]
async fn malformed_json_is_repaired_by_asking_again() {
    let broken = r#"{"description": "A door", "hazard_reasoning": "may open", "hazardous_objects": ["closed door"#;
    let fixture =
        Fixture::start(vec![content(broken), content(REASONER_OK), content(EVALUATOR_OK)]).await;
    let report = reasoner(settings(&fixture), OpenAiSettings::default())
        .reason(&keyframe("go1", 1, jpeg(16, 16, [0, 0, 0]), &[]))
        .await
        .unwrap();
    assert_eq!(report.hazards.len(), 2);
    let sent = fixture.received();
    assert_eq!(sent.len(), 3);
    let messages = sent[1].body["messages"].as_array().unwrap();
    assert_eq!(messages.len(), 4);
    assert_eq!(messages[2]["role"], "assistant");
    assert_eq!(messages[2]["content"], broken);
    assert_eq!(messages[3]["role"], "user");
    let follow_up = messages[3]["content"].as_str().unwrap();
    assert!(
        follow_up.contains("could not be used") && follow_up.contains("invalid"),
        "{follow_up}"
    );
}

#[tokio::test(flavor = "multi_thread")]
async fn a_second_bad_answer_is_a_parse_error() {
    let out_of_range = r#"{"evaluations":[{"label":"closed door","anxiety_reasoning":"x","anxiety_score":5},{"label":"wet floor sign","anxiety_reasoning":"y","anxiety_score":1}]}"#;
    let fixture =
        Fixture::start(vec![content(REASONER_OK), content(out_of_range), content(out_of_range)])
            .await;
    let err = reasoner(settings(&fixture), OpenAiSettings::default())
        .reason(&keyframe("go1", 1, jpeg(16, 16, [0, 0, 0]), &[]))
        .await
        .unwrap_err();
    match err {
        ReasonError::Parse {
            stage: "evaluator",
            attempts: 2,
            error: ParseError::ScoreOutOfRange { field, .. },
        } => {
            assert_eq!(field, "evaluations[0].anxiety_score")
        }
        other => panic!("unexpected {other:?}"),
    }
    // Missing scores for a hazardous object are also an error that names it.
    let partial =
        r#"{"evaluations":[{"label":"closed door","anxiety_reasoning":"x","anxiety_score":2}]}"#;
    let fixture =
        Fixture::start(vec![content(REASONER_OK), content(partial), content(partial)]).await;
    let err = reasoner(settings(&fixture), OpenAiSettings::default())
        .reason(&keyframe("go1", 1, jpeg(16, 16, [0, 0, 0]), &[]))
        .await
        .unwrap_err();
    assert!(err.to_string().contains("wet floor sign"), "{err}");
}

#[tokio::test(flavor = "multi_thread")]
async fn rate_limit_with_retry_after_then_success() {
    let fixture = Fixture::start(vec![
        Scripted::Status { code: 429, retry_after: Some("1".into()) },
        content(REASONER_OK),
        content(EVALUATOR_OK),
    ])
    .await;
    let report = reasoner(settings(&fixture), OpenAiSettings::default())
        .reason(&keyframe("go1", 1, jpeg(16, 16, [0, 0, 0]), &[]))
        .await
        .unwrap();
    assert_eq!(report.hazards.len(), 2);
    let sent = fixture.received();
    assert_eq!(sent.len(), 3);
    // The retry waited at least what the server asked for (our backoff cap is 50 ms).
    let waited = sent[1].at - sent[0].at;
    assert!(waited >= Duration::from_secs(1), "retried after {waited:?}");
}

#[tokio::test(flavor = "multi_thread")]
async fn server_errors_until_the_attempt_cap() {
    let errors = (0..5).map(|_| Scripted::Status { code: 500, retry_after: None }).collect();
    let fixture = Fixture::start(errors).await;
    let err = reasoner(settings(&fixture), OpenAiSettings::default())
        .reason(&keyframe("go1", 1, jpeg(16, 16, [0, 0, 0]), &[]))
        .await
        .unwrap_err();
    match vlm_error(&err) {
        Some(("reasoner", VlmError::GaveUp { attempts: 3, last })) => {
            assert!(matches!(**last, VlmError::Status { status: 500, .. }))
        }
        other => panic!("unexpected {other:?}"),
    }
    assert_eq!(fixture.received().len(), 3);
}

#[tokio::test(flavor = "multi_thread")]
async fn client_errors_are_not_retried() {
    let fixture = Fixture::start(vec![Scripted::Status { code: 400, retry_after: None }]).await;
    let err = reasoner(settings(&fixture), OpenAiSettings::default())
        .reason(&keyframe("go1", 1, jpeg(16, 16, [0, 0, 0]), &[]))
        .await
        .unwrap_err();
    assert!(matches!(vlm_error(&err), Some((_, VlmError::Status { status: 400, .. }))), "{err:?}");
    assert_eq!(fixture.received().len(), 1);
}

#[tokio::test(flavor = "multi_thread")]
async fn a_response_slower_than_the_timeout() {
    let slow = |s: &str| Scripted::Slow(Duration::from_secs(3), s.to_string());
    let fixture = Fixture::start(vec![slow(REASONER_OK), slow(REASONER_OK)]).await;
    let vlm = VlmSettings {
        request_timeout_s: 0.3,
        retry: RetryPolicy {
            max_attempts: 2,
            initial_backoff_s: 0.01,
            max_backoff_s: 0.02,
            ..Default::default()
        },
        ..settings(&fixture)
    };
    let started = Instant::now();
    let err = reasoner(vlm, OpenAiSettings::default())
        .reason(&keyframe("go1", 1, jpeg(16, 16, [0, 0, 0]), &[]))
        .await
        .unwrap_err();
    match vlm_error(&err) {
        Some((_, VlmError::GaveUp { attempts: 2, last })) => {
            assert_eq!(**last, VlmError::Timeout { after_ms: 300 })
        }
        other => panic!("unexpected {other:?}"),
    }
    assert_eq!(fixture.received().len(), 2);
    assert!(started.elapsed() < Duration::from_secs(3), "did not give up at the timeout");
}

#[tokio::test(flavor = "multi_thread")]
async fn an_oversized_response_is_refused() {
    let fixture = Fixture::start(vec![Scripted::Oversized(3 << 20)]).await;
    let vlm = VlmSettings { max_response_bytes: 1 << 20, ..settings(&fixture) };
    let err = reasoner(vlm, OpenAiSettings::default())
        .reason(&keyframe("go1", 1, jpeg(16, 16, [0, 0, 0]), &[]))
        .await
        .unwrap_err();
    assert!(matches!(vlm_error(&err), Some((_, VlmError::TooLarge { limit: 1048576 }))), "{err:?}");
    assert_eq!(fixture.received().len(), 1);
}

#[tokio::test(flavor = "multi_thread")]
async fn json_mode_and_side_by_side_evaluator_input() {
    let fixture = Fixture::start(vec![content(REASONER_OK), content(EVALUATOR_OK)]).await;
    let mut openai =
        OpenAiSettings { evaluator_input: EvaluatorInput::SideBySide, ..Default::default() };
    openai.reasoner.response_format = ResponseFormatMode::JsonObject;
    openai.evaluator.response_format = ResponseFormatMode::None;
    openai.reasoner.model = "llava:13b".into();
    reasoner(settings(&fixture), openai)
        .reason(&keyframe("go1", 1, jpeg(40, 30, [10, 200, 10]), &[]))
        .await
        .unwrap();
    let sent = fixture.received();
    assert_eq!(sent[0].model(), "llava:13b");
    assert_eq!(sent[0].body["response_format"], serde_json::json!({"type": "json_object"}));
    assert!(sent[1].body.get("response_format").is_none());
    let url = sent[1].image_url();
    let bytes = base64::engine::general_purpose::STANDARD
        .decode(url.strip_prefix("data:image/jpeg;base64,").unwrap())
        .unwrap();
    let joined = image::load_from_memory(&bytes).unwrap();
    assert_eq!((joined.width(), joined.height()), (80, 30));
    assert!(sent[1].user_text().contains("side by side"));
}

#[tokio::test(flavor = "multi_thread")]
async fn unreachable_endpoint_is_a_connect_error() {
    let port = lac_tests::free_port();
    let vlm = VlmSettings {
        base_url: format!("http://127.0.0.1:{port}/v1"),
        retry: RetryPolicy {
            max_attempts: 2,
            initial_backoff_s: 0.001,
            max_backoff_s: 0.002,
            ..Default::default()
        },
        ..Default::default()
    };
    let err = reasoner(vlm, OpenAiSettings::default())
        .reason(&keyframe("go1", 1, jpeg(16, 16, [0, 0, 0]), &[]))
        .await
        .unwrap_err();
    assert!(
        matches!(vlm_error(&err), Some((_, VlmError::GaveUp { attempts: 2, last })) if matches!(**last, VlmError::Connect(_))),
        "{err:?}"
    );
}
