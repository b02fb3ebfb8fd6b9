//! The dashboard in a real headless browser (Debian's `chromium`): a test edge sends a
//! keyframe and publishes a cost map over zenoh; the page's script fetches the API and
//! the rendered DOM must show the robot, its hazards with anxiety, the reasoning, the
//! history and the cost map. Skips, saying so, when chromium is not installed.

mod common;

use common::{cloud_config, edge_session, jpeg, keyframe, query_reason, wait_for_cloud};
use lac_cloud::config::BackendKind;
use lac_cloud::service::RunningCloud;
use lac_shared::{Annotation, CostMapMsg, KeySpace, Pose2, RobotId};
use lac_tests::free_port;
use std::path::PathBuf;
use std::process::Command;
use std::time::Duration;

fn chromium() -> Option<PathBuf> {
    ["chromium", "chromium-browser", "google-chrome"].iter().find_map(|name| {
        std::env::var_os("PATH")?
            .to_str()?
            .split(':')
            .map(|dir| PathBuf::from(dir).join(name))
            .find(|path| path.is_file())
    })
}

/// The DOM after the page's scripts ran, as chromium serialises it.
fn dump_dom(browser: &PathBuf, url: &str, profile: &std::path::Path) -> String {
    let output = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-dev-shm-usage",
            "--no-first-run",
            "--virtual-time-budget=8000",
            &format!("--user-data-dir={}", profile.display()),
            "--dump-dom",
            url,
        ])
        .output()
        .expect("run chromium");
    assert!(
        output.status.success(),
        "chromium failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8_lossy(&output.stdout).into_owned()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn dashboard_shows_robot_hazards_and_costmap() {
    let Some(browser) = chromium() else {
        println!(
            "SKIPPED dashboard_shows_robot_hazards_and_costmap: chromium is not installed (apt-get install chromium)"
        );
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let mut config = cloud_config(port, dir.path());
    config.reasoning.backend = BackendKind::SceneOracle;
    let token_file = dir.path().join("token");
    std::fs::write(&token_file, "ui-token").unwrap();
    config.http.bearer_token_file = Some(token_file);
    let cloud = RunningCloud::start(config).await.unwrap();
    let edge = edge_session(port).await;
    wait_for_cloud(&edge).await;

    let mut kf = keyframe("go1-dash", 12, jpeg(64, 48, [180, 160, 120]), &[]);
    kf.annotations = vec![
        Annotation { instance_id: 1, label: "closed door".into(), attributes: Default::default() },
        Annotation {
            instance_id: 2,
            label: "wet floor sign".into(),
            attributes: Default::default(),
        },
    ];
    query_reason(&edge, &kf, Duration::from_secs(10)).await.unwrap().unwrap();

    let (width, height) = (40u32, 30u32);
    let mut data = vec![0i8; (width * height) as usize];
    data[0] = 100;
    data[5] = 60;
    let map = CostMapMsg {
        robot_id: "go1-dash".into(),
        stamp: 3.0,
        width,
        height,
        resolution: 0.05,
        origin_x: 0.0,
        origin_y: 0.0,
        robot_pose: Pose2 { x: 1.0, y: 0.75, yaw: 0.5 },
        data,
    };
    let key = KeySpace::default().costmap(&RobotId::new("go1-dash").unwrap());
    let publisher = edge.declare_publisher(key).await.unwrap();
    for _ in 0..50 {
        publisher.put(map.encode().unwrap()).await.unwrap();
        tokio::time::sleep(Duration::from_millis(50)).await;
        if cloud.fleet.costmap("go1-dash").is_some() {
            break;
        }
    }
    assert!(cloud.fleet.costmap("go1-dash").is_some(), "cost map never arrived");

    let url = format!("http://{}/?access_token=ui-token", cloud.http_addr().unwrap());
    let profile = dir.path().join("chromium-profile");
    let dom =
        tokio::task::spawn_blocking(move || dump_dom(&browser, &url, &profile)).await.unwrap();

    let expect = |needle: &str| assert!(dom.contains(needle), "page lacks {needle:?}:\n{dom}");
    expect(r#"<span id="robot-id">go1-dash</span>"#);
    expect(r#"<span class="anxiety a2">anxiety 2</span><span class="label">closed door</span>"#);
    expect(r#"<span class="anxiety a3">anxiety 3</span><span class="label">wet floor sign</span>"#);
    expect("may swing open abruptly");
    expect("keyframe #12 · scene-oracle");
    expect("closed door (2), wet floor sign (3)");
    expect("40×30 @ 0.05 m · robot (1.00, 0.75)");
    expect(r#"class="link-online">online"#);
    // Both images were fetched (with the token) and attached as blobs.
    assert_eq!(dom.matches(r#"src="blob:"#).count(), 2, "{dom}");
    expect(r#"<span id="keyframe-seq">#12</span>"#);

    cloud.shutdown().await;
    edge.close().await.unwrap();
}
