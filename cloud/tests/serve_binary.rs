//! `lac-cloud serve --config FILE` as a process: it comes up (health endpoint, zenoh
//! queries answered), and on SIGTERM it leaves cleanly with exit status 0 and its
//! report log intact.

mod common;

use common::{edge_session, jpeg, keyframe, query_reason, wait_for_cloud};
use lac_tests::free_port;
use std::io::{Read, Write};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn http_get(port: u16, path: &str) -> Option<String> {
    let mut stream = std::net::TcpStream::connect(("127.0.0.1", port)).ok()?;
    write!(stream, "GET {path} HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n").ok()?;
    let mut response = String::new();
    stream.read_to_string(&mut response).ok()?;
    Some(response)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn serve_answers_and_stops_on_sigterm() {
    let dir = tempfile::tempdir().unwrap();
    let (zenoh_port, http_port) = (free_port(), free_port());
    let config = format!(
        r#"
[service]
cloud_id = "proc-cloud"
[zenoh]
listen = ["tcp/127.0.0.1:{zenoh_port}"]
[http]
listen = "127.0.0.1:{http_port}"
[store]
dir = "log"
[reasoning]
backend = "scene-oracle"
"#
    );
    let path = dir.path().join("cloud.toml");
    std::fs::write(&path, config).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_lac-cloud"))
        .args(["serve", "--config", path.to_str().unwrap()])
        .env("RUST_LOG", "info")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();

    let deadline = Instant::now() + Duration::from_secs(30);
    let health = loop {
        if let Some(response) = http_get(http_port, "/healthz") {
            break response;
        }
        assert!(Instant::now() < deadline, "the service never answered /healthz");
        tokio::time::sleep(Duration::from_millis(100)).await;
    };
    assert!(
        health.starts_with("HTTP/1.1 200") && health.contains(r#""backend":"scene-oracle""#),
        "{health}"
    );

    let edge = edge_session(zenoh_port).await;
    wait_for_cloud(&edge).await;
    let mut kf = keyframe("proc-bot", 3, jpeg(16, 16, [9, 9, 9]), &[]);
    kf.annotations = vec![lac_shared::Annotation {
        instance_id: 4,
        label: "wet floor sign".into(),
        attributes: Default::default(),
    }];
    let report = query_reason(&edge, &kf, Duration::from_secs(10)).await.unwrap().unwrap();
    assert_eq!(report.hazards[0].anxiety, 3);

    let status = Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
    assert!(status.success());
    let deadline = Instant::now() + Duration::from_secs(20);
    let exit = loop {
        if let Some(exit) = child.try_wait().unwrap() {
            break exit;
        }
        assert!(Instant::now() < deadline, "the service ignored SIGTERM");
        tokio::time::sleep(Duration::from_millis(50)).await;
    };
    let mut stderr = String::new();
    child.stderr.take().unwrap().read_to_string(&mut stderr).unwrap();
    assert!(exit.success(), "exit {exit:?}: {stderr}");
    assert!(stderr.contains("SIGTERM received") && stderr.contains("cloud stopped"), "{stderr}");
    // The report is in the log, in the folder relative to the config file.
    let segment =
        std::fs::read_dir(dir.path().join("log")).unwrap().next().unwrap().unwrap().path();
    let text = std::fs::read_to_string(segment).unwrap();
    assert!(text.contains(r#""robot_id":"proc-bot""#) && text.contains("wet floor sign"), "{text}");
    edge.close().await.unwrap();
}
