//! `lac-sim serve` as a process on 127.0.0.1: a test zenoh peer receives its RGB-D frames,
//! drives it with velocity commands, sends garbage, pretends to be an edge (liveliness
//! token, cost maps, status) and reads the HTTP state. Waits are generous; no assertion
//! depends on how fast the machine is.

use std::path::Path;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use lac_shared::{EdgeStatus, Goal, Limits, RgbdFrame, VelocityCommand};
use lac_tests::{HttpResponse, Spawned, free_port, http_request, loopback_peer, wait_until};
use serde_json::Value;
use zenoh::Wait;

const WAIT: Duration = Duration::from_secs(60);
const POLL: Duration = Duration::from_millis(50);
const FACTOR: f64 = 4.0;

/// An open 30 m x 4 m room; the robot starts at (2, 2) facing +x.
const ROOM: &str = r#"
name = "serve_room"
[world]
bounds = { min = [0.0, 0.0], max = [30.0, 4.0] }

[[objects]]
name = "marker"
label = "box"
shape = { type = "box", size = [0.4, 0.4] }
position = [8.0, 3.5]
z = [0.0, 0.5]
color = [200, 40, 40]

[[routes]]
name = "long"
start = { position = [2.0, 2.0], yaw_deg = 0.0 }
goal = [28.0, 2.0]
goal_tolerance = 0.3
time_limit_s = 600.0

[[routes]]
name = "hurry"
start = { position = [2.0, 2.0], yaw_deg = 0.0 }
goal = [28.0, 2.0]
time_limit_s = 1.0
"#;

const CONFIG: &str = r#"
camera = { width = 64, height = 48 }
camera_rate_hz = 10.0
cmd_timeout_s = 2.0
"#;

/// The serve process (killed if the test ends early) and its ports.
struct Served {
    process: Spawned,
    http: u16,
    zenoh: u16,
}

fn start(dir: &Path, route: &str, extra: &[&str]) -> Served {
    std::fs::write(dir.join("room.toml"), ROOM).unwrap();
    std::fs::write(dir.join("serve.toml"), CONFIG).unwrap();
    let (http, zenoh) = (free_port(), free_port());
    let log = dir.join(format!("serve-{route}.log"));
    let process = Spawned::builder(env!("CARGO_BIN_EXE_lac-sim"), log)
        .arg("serve")
        .arg("--scenario")
        .arg(dir.join("room.toml"))
        .arg("--config")
        .arg(dir.join("serve.toml"))
        .args(["--route", route, "--realtime-factor", &FACTOR.to_string()])
        .args(["--http", &format!("127.0.0.1:{http}")])
        .args(["--zenoh-listen", &format!("tcp/127.0.0.1:{zenoh}")])
        .args(extra)
        .spawn();
    Served { process, http, zenoh }
}

fn wait_ready(served: &Served) {
    let http = served.http;
    wait_for("the HTTP server", || {
        http_request(http, "GET", "/healthz").ok().filter(|r| r.code == 200)
    });
}

fn peer(zenoh_port: u16) -> zenoh::Session {
    let config = loopback_peer(None, &[zenoh_port]).to_config().unwrap();
    zenoh::open(config).wait().unwrap()
}

/// (status code, body) of one request.
fn request(port: u16, method: &str, path: &str) -> (u16, String) {
    let HttpResponse { code, body } = http_request(port, method, path).unwrap();
    (code, body)
}

fn get_json(port: u16, path: &str) -> Value {
    let (code, body) = request(port, "GET", path);
    assert_eq!(code, 200, "GET {path}: {body}");
    serde_json::from_str(&body).unwrap()
}

fn status(port: u16) -> Value {
    get_json(port, "/status")
}

fn wait_for<T>(what: &str, f: impl FnMut() -> Option<T>) -> T {
    wait_until(what, WAIT, POLL, f)
}

fn f(v: &Value, path: &[&str]) -> f64 {
    let mut v = v;
    for p in path {
        v = &v[*p];
    }
    v.as_f64().unwrap_or_else(|| panic!("{path:?} is not a number: {v}"))
}

fn u(v: &Value, key: &str) -> u64 {
    v[key].as_u64().unwrap_or_else(|| panic!("{key} is not a count: {v}"))
}

fn forward(speed: f64) -> Vec<u8> {
    VelocityCommand { stamp: 0.0, linear_x: speed, linear_y: 0.0, angular_z: 0.0 }.encode().unwrap()
}

#[test]
fn serves_frames_obeys_commands_and_reports_state() {
    let dir = tempfile::tempdir().unwrap();
    let served = start(dir.path(), "long", &[]);
    wait_ready(&served);
    let http = served.http;
    let session = peer(served.zenoh);

    // Frames: decodable, 64x48 with a label image, stamps increasing.
    let (frame_tx, frame_rx) = mpsc::channel::<Vec<u8>>();
    let frames = session
        .declare_subscriber("lac/robot/go1/rgbd")
        .callback(move |s| {
            let _ = frame_tx.send(s.payload().to_bytes().into_owned());
        })
        .wait()
        .unwrap();
    let mut stamps = Vec::new();
    while stamps.len() < 4 {
        let bytes = frame_rx.recv_timeout(WAIT).expect("no frame arrived");
        let frame = RgbdFrame::decode(&bytes, &Limits::default()).unwrap();
        assert_eq!((frame.color.width, frame.color.height), (64, 48));
        assert_eq!(frame.header.robot_id, "go1");
        let labels = frame.labels.as_ref().expect("frames carry the label image");
        assert_eq!(labels.ids.len(), 64 * 48);
        stamps.push(frame.header.stamp);
    }
    assert!(stamps.windows(2).all(|w| w[1] > w[0]), "stamps {stamps:?}");
    frames.undeclare().wait().unwrap();

    // The run state is also published on zenoh.
    let (state_tx, state_rx) = mpsc::channel::<Vec<u8>>();
    let state_sub = session
        .declare_subscriber("lac/sim/go1/status")
        .callback(move |s| {
            let _ = state_tx.send(s.payload().to_bytes().into_owned());
        })
        .wait()
        .unwrap();
    let published: Value = serde_json::from_slice(&state_rx.recv_timeout(WAIT).unwrap()).unwrap();
    assert_eq!(published["scenario"], "serve_room");
    assert_eq!(published["route"], "long");
    state_sub.undeclare().wait().unwrap();

    // Goal: a fake edge's token gets the route goal, again after a restart.
    let (goal_tx, goal_rx) = mpsc::channel::<Vec<u8>>();
    let goals = session
        .declare_subscriber("lac/robot/go1/goal")
        .callback(move |s| {
            let _ = goal_tx.send(s.payload().to_bytes().into_owned());
        })
        .wait()
        .unwrap();
    for _ in 0..2 {
        let token = session.liveliness().declare_token("lac/health/edge/go1").wait().unwrap();
        let goal =
            Goal::from_json(&goal_rx.recv_timeout(WAIT).unwrap(), &Limits::default()).unwrap();
        assert_eq!(goal, Goal { x: 28.0, y: 2.0, yaw: None });
        token.undeclare().wait().unwrap();
        wait_for("the token to go", || (!status(http)["edge_alive"].as_bool()?).then_some(()));
    }
    goals.undeclare().wait().unwrap();
    assert!(u(&status(http), "goals_published") >= 2);

    // Driving: forward at 0.4 m/s, commands every 50 ms of wall time.
    let speed = 0.4;
    let before = status(http);
    assert_eq!(f(&before, &["velocity", "linear_x"]), 0.0);
    let cmd_publisher = session.declare_publisher("lac/robot/go1/cmd_vel").wait().unwrap();
    let drive_until = Instant::now() + Duration::from_millis(1500);
    while Instant::now() < drive_until {
        cmd_publisher.put(forward(speed)).wait().unwrap();
        std::thread::sleep(Duration::from_millis(50));
    }
    let driving = status(http);
    let dt = f(&driving, &["sim_time_s"]) - f(&before, &["sim_time_s"]);
    let dx = f(&driving, &["pose", "x"]) - f(&before, &["pose", "x"]);
    let dy = f(&driving, &["pose", "y"]) - f(&before, &["pose", "y"]);
    // From rest: v*dt less the 0.4 s ramp at 1 m/s^2 (0.08 m); loose below for late commands.
    let closed_form = speed * dt - 0.08;
    assert!(dx <= speed * dt + 0.02, "moved {dx} m in {dt} s");
    assert!(
        dx >= 0.5 * closed_form && dx > 0.05,
        "moved {dx} m in {dt} s (closed form {closed_form})"
    );
    assert!(dy.abs() < 0.01, "sideways {dy}");
    assert!(u(&driving, "cmd_received") > 0);

    // Silence: the watchdog (2 s simulated) stops the robot, and it stays put.
    let stopped = wait_for("the watchdog stop", || {
        let s = status(http);
        (s["watchdog_stopped"].as_bool()? && f(&s, &["velocity", "linear_x"]) == 0.0).then_some(s)
    });
    assert!(f(&stopped, &["last_cmd_age_s"]) >= 2.0 - 1e-6);
    let t0 = f(&stopped, &["sim_time_s"]);
    let later = wait_for("simulated time to pass", || {
        let s = status(http);
        (f(&s, &["sim_time_s"]) > t0 + 2.0).then_some(s)
    });
    assert_eq!(f(&later, &["pose", "x"]), f(&stopped, &["pose", "x"]));

    // Garbage on cmd_vel is counted and the process keeps serving.
    let rejected_before = u(&later, "cmd_rejected");
    for junk in [&b"not a command"[..], b"", b"LAC\0\x01\x00\x04\xff"] {
        cmd_publisher.put(junk.to_vec()).wait().unwrap();
    }
    let frames_before = u(&later, "frames_published");
    wait_for("rejected commands to be counted", || {
        let s = status(http);
        (u(&s, "cmd_rejected") >= rejected_before + 3 && u(&s, "frames_published") > frames_before)
            .then_some(())
    });
    assert_eq!(request(http, "GET", "/healthz"), (200, "ok".to_string()));

    // What the edge sends back: cost maps counted, status kept, bad hazards rejected.
    assert_eq!(request(http, "GET", "/edge/status").0, 404);
    let costmaps_before = u(&status(http), "costmaps_received");
    for i in 0..5u8 {
        session.put("lac/robot/go1/costmap", vec![i; 16]).wait().unwrap();
    }
    let edge_status = EdgeStatus { robot_id: "go1".into(), stamp: 3.0, ..Default::default() };
    session.put("lac/robot/go1/status", edge_status.to_json().unwrap()).wait().unwrap();
    session.put("lac/robot/go1/hazards", b"{\"robot_id\": 7}".to_vec()).wait().unwrap();
    let s = wait_for("cost maps and edge messages", || {
        let s = status(http);
        (u(&s, "costmaps_received") >= costmaps_before + 5
            && u(&s, "edge_status_received") >= 1
            && u(&s, "hazards_rejected") >= 1)
            .then_some(s)
    });
    assert_eq!(u(&s, "costmaps_received"), costmaps_before + 5);
    let window = get_json(http, "/costmaps?since_s=0");
    assert_eq!(window["count"].as_u64(), Some(costmaps_before + 5));
    let now = f(&s, &["wall_time_s"]) + 3600.0;
    assert_eq!(get_json(http, &format!("/costmaps?since_s={now}"))["count"].as_u64(), Some(0));
    assert_eq!(get_json(http, "/edge/status")["robot_id"], "go1");
    assert_eq!(request(http, "GET", "/edge/hazards").0, 404);

    // Pause freezes simulated time and frames; resume lets them run. The world step and the
    // frame under way when the pause lands still finish (the status lags them by one loop
    // iteration), but never past the simulated time the pause reply names.
    let (code, body) = request(http, "POST", "/pause");
    assert_eq!(code, 200, "{body}");
    let reply: Value = serde_json::from_str(&body).expect("pause reply is JSON");
    std::thread::sleep(Duration::from_millis(300));
    let paused = status(http);
    assert_eq!(paused["paused"], true);
    assert!(f(&paused, &["sim_time_s"]) <= f(&reply, &["sim_time_s"]) + 1e-6, "{paused} {reply}");
    std::thread::sleep(Duration::from_millis(800));
    let still = status(http);
    assert_eq!(f(&still, &["sim_time_s"]), f(&paused, &["sim_time_s"]));
    assert_eq!(u(&still, "frames_published"), u(&paused, "frames_published"));
    assert_eq!(request(http, "POST", "/resume").0, 200);
    wait_for("time to run again", || {
        (f(&status(http), &["sim_time_s"]) > f(&still, &["sim_time_s"])).then_some(())
    });

    // SIGTERM: a clean stop.
    drop(cmd_publisher);
    session.close().wait().unwrap();
    let mut served = served;
    let exit = served.process.signal_and_wait("TERM", WAIT).expect("the process exits");
    assert!(exit.success(), "exit status {exit}");
}

#[test]
fn exit_on_finish_ends_a_timed_out_run() {
    let dir = tempfile::tempdir().unwrap();
    let mut served = start(dir.path(), "hurry", &["--exit-on-finish", "--no-goal"]);
    let exit = served.process.wait(WAIT).expect("the process exits");
    assert!(exit.success(), "exit status {exit}");
    let log = served.process.log();
    assert!(log.contains("run finished") && log.contains("timed_out"), "{log}");
}

#[test]
fn the_old_http_key_is_refused_naming_the_new_one() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("room.toml"), ROOM).unwrap();
    std::fs::write(dir.path().join("old.toml"), "http = \"127.0.0.1:8090\"\n").unwrap();
    let mut process = Spawned::builder(env!("CARGO_BIN_EXE_lac-sim"), dir.path().join("old.log"))
        .arg("serve")
        .arg("--scenario")
        .arg(dir.path().join("room.toml"))
        .arg("--config")
        .arg(dir.path().join("old.toml"))
        .spawn();
    let exit = process.wait(WAIT).expect("the process exits");
    assert!(!exit.success(), "exit status {exit}");
    let log = process.log();
    assert!(log.contains("key `http` was renamed to `http.listen`"), "{log}");
}
