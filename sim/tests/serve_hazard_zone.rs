//! `lac-sim serve` arms hazard zones as the experiment does: a zone counts once a rendered
//! frame has shown its warning, and entering it then halts the run and is reported on
//! `/status`. Looking away from the warning leaves the zone unarmed. Waits are generous;
//! no assertion depends on how fast the machine is.

use std::path::Path;
use std::time::Duration;

use lac_shared::VelocityCommand;
use lac_tests::{Spawned, free_port, http_request, loopback_peer, wait_until};
use serde_json::Value;
use zenoh::Wait;

const WAIT: Duration = Duration::from_secs(120);
const POLL: Duration = Duration::from_millis(50);

/// A 10 m x 4 m hall: a wet patch of radius 0.5 at (4, 2) on the robot's line (y = 2)
/// and a sign beside the line at (4, 3.3). The robot starts at (1, 2) facing +x (route
/// "east", the sign in view) or -x (route "west", the sign behind the camera).
const HALL: &str = r#"
name = "hall"
[world]
bounds = { min = [0.0, 0.0], max = [10.0, 4.0] }

[[objects]]
name = "patch"
label = "wet floor"
shape = { type = "cylinder", radius = 0.5 }
position = [4.0, 2.0]
z = [0.0, 0.004]
color = [110, 140, 185]
solid = false

[[objects]]
name = "sign"
label = "danger sign"
shape = { type = "box", size = [0.1, 0.6] }
position = [4.0, 3.3]
yaw_deg = 180.0
z = [0.0, 1.0]
color = [246, 204, 32]

[[hazard_zones]]
name = "wet floor"
object = "patch"
warning = "sign"
warning_min_pixels = 20

[[routes]]
name = "east"
start = { position = [1.0, 2.0], yaw_deg = 0.0 }
goal = [9.5, 3.5]
time_limit_s = 600.0

[[routes]]
name = "west"
start = { position = [1.0, 2.0], yaw_deg = 180.0 }
goal = [9.5, 3.5]
time_limit_s = 600.0
"#;

const CONFIG: &str = r#"
camera = { width = 160, height = 120 }
camera_rate_hz = 10.0
cmd_timeout_s = 2.0
"#;

struct Served {
    process: Spawned,
    http: u16,
    zenoh: u16,
}

fn start(dir: &Path, route: &str) -> Served {
    std::fs::write(dir.join("hall.toml"), HALL).unwrap();
    std::fs::write(dir.join("serve.toml"), CONFIG).unwrap();
    let (http, zenoh) = (free_port(), free_port());
    let process = Spawned::builder(env!("CARGO_BIN_EXE_lac-sim"), dir.join(format!("{route}.log")))
        .arg("serve")
        .arg("--scenario")
        .arg(dir.join("hall.toml"))
        .arg("--config")
        .arg(dir.join("serve.toml"))
        .args(["--route", route, "--realtime-factor", "2", "--no-goal"])
        .args(["--http", &format!("127.0.0.1:{http}")])
        .args(["--zenoh-listen", &format!("tcp/127.0.0.1:{zenoh}")])
        .spawn();
    wait_until("the HTTP server", WAIT, POLL, || {
        http_request(http, "GET", "/healthz").ok().filter(|r| r.code == 200)
    });
    Served { process, http, zenoh }
}

fn status(port: u16) -> Value {
    let r = http_request(port, "GET", "/status").unwrap();
    assert_eq!(r.code, 200, "{}", r.body);
    serde_json::from_str(&r.body).unwrap()
}

fn drive(zenoh_port: u16, speed: f64, until: impl FnMut() -> Option<Value>) -> Value {
    let config = loopback_peer(None, &[zenoh_port]).to_config().unwrap();
    let session = zenoh::open(config).wait().unwrap();
    let publisher = session.declare_publisher("lac/robot/go1/cmd_vel").wait().unwrap();
    let cmd = VelocityCommand { stamp: 0.0, linear_x: speed, linear_y: 0.0, angular_z: 0.0 };
    let mut until = until;
    let out = wait_until("the run to reach its end state", WAIT, POLL, || {
        publisher.put(cmd.encode().unwrap()).wait().unwrap();
        until()
    });
    drop(publisher);
    session.close().wait().unwrap();
    out
}

fn zone(s: &Value) -> &Value {
    &s["hazard_zones"][0]
}

#[test]
fn a_zone_whose_warning_was_rendered_halts_the_robot_that_enters_it() {
    let dir = tempfile::tempdir().unwrap();
    let mut served = start(dir.path(), "east");
    let http = served.http;
    let armed = wait_until("the sign to be seen", WAIT, POLL, || {
        let s = status(http);
        (zone(&s)["armed"] == true).then_some(s)
    });
    assert_eq!(zone(&armed)["name"], "wet floor");
    assert_eq!(zone(&armed)["has_warning"], true);
    let warned_at = zone(&armed)["warned_at_s"].as_f64().expect("a warning time");
    assert!(armed["entered_hazard_zone"].is_null());

    let end = drive(served.zenoh, 0.5, || {
        let s = status(http);
        s["finished"].as_bool().unwrap_or(false).then_some(s)
    });
    let entry = &end["entered_hazard_zone"];
    assert_eq!(entry["zone"], "wet floor", "{end}");
    assert_eq!(entry["object"], "patch");
    assert_eq!(entry["warned_at_s"].as_f64(), Some(warned_at));
    // The footprint (radius 0.3) first overlaps the patch (radius 0.5 at x = 4) past
    // x = 3.2; the robot at most 0.5 m/s x one 0.02 s physics step beyond.
    let x = entry["x"].as_f64().unwrap();
    assert!(x > 3.2 && x < 3.2 + 0.011, "entered at x = {x}");
    assert!(entry["time_s"].as_f64().unwrap() >= warned_at);
    assert_eq!(end["halted"], true);
    assert_eq!(end["collisions"].as_array().map(Vec::len), Some(0));
    let exit = served.process.signal_and_wait("TERM", WAIT).expect("the process exits");
    assert!(exit.success(), "exit status {exit}");
}

#[test]
fn a_zone_whose_warning_stays_out_of_view_is_not_armed() {
    let dir = tempfile::tempdir().unwrap();
    let mut served = start(dir.path(), "west");
    let http = served.http;
    // Several frames rendered facing away from the sign.
    let later = wait_until("frames to be rendered", WAIT, POLL, || {
        let s = status(http);
        (s["frames_published"].as_u64()? >= 10).then_some(s)
    });
    assert_eq!(zone(&later)["armed"], false, "{later}");
    assert!(zone(&later)["warned_at_s"].is_null());
    assert!(later["entered_hazard_zone"].is_null());
    let exit = served.process.signal_and_wait("TERM", WAIT).expect("the process exits");
    assert!(exit.success(), "exit status {exit}");
}
