//! Two zenoh sessions configured by `ZenohSettings` with explicit tcp endpoints on
//! 127.0.0.1 and multicast off exchange LaC messages by put/subscribe and get/queryable;
//! a third session without endpoints must not hear them.
#![cfg(feature = "zenoh")]

use lac_shared::{
    Hazard, HazardReport, KeySpace, KeyframeRequest, Limits, RobotId, VelocityCommand,
    ZenohSettings,
};
use lac_tests::free_port;
use std::time::{Duration, Instant};
use zenoh::Wait;

fn open(settings: &ZenohSettings) -> zenoh::Session {
    let config = settings.to_config().expect("valid settings");
    zenoh::open(config).wait().expect("session opens")
}

/// A minimal JPEG header (SOI + SOF0) of the given size; enough for wire validation.
fn jpeg_header(width: u16, height: u16) -> Vec<u8> {
    let mut data = vec![0xFF, 0xD8, 0xFF, 0xC0, 0x00, 0x08, 0x08];
    data.extend(height.to_be_bytes());
    data.extend(width.to_be_bytes());
    data.push(3);
    data
}

#[test]
fn two_sessions_put_and_get_over_explicit_tcp() {
    let port = free_port();
    let listen = format!("tcp/127.0.0.1:{port}");
    let keys = KeySpace::new(format!("lactest{}", std::process::id())).unwrap();
    let robot = RobotId::new("go1").unwrap();

    let listener_settings = ZenohSettings::peer(&[listen.as_str()], &[]);
    let dialer_settings = ZenohSettings::peer(&["tcp/127.0.0.1:0"], &[listen.as_str()]);
    assert!(!listener_settings.multicast_scouting && !dialer_settings.multicast_scouting);
    let listener = open(&listener_settings);
    let dialer = open(&dialer_settings);
    let bystander = open(&ZenohSettings::peer(&["tcp/127.0.0.1:0"], &[]));

    // put -> subscriber
    let subscriber = listener.declare_subscriber(keys.cmd_vel(&robot)).wait().unwrap();
    let stranger = bystander.declare_subscriber(keys.cmd_vel(&robot)).wait().unwrap();
    let command = VelocityCommand { stamp: 4.5, linear_x: 0.4, linear_y: 0.0, angular_z: -0.2 };
    let deadline = Instant::now() + Duration::from_secs(15);
    let received = loop {
        assert!(Instant::now() < deadline, "no sample within 15 s");
        dialer.put(keys.cmd_vel(&robot), command.encode().unwrap()).wait().unwrap();
        if let Some(sample) = subscriber.recv_timeout(Duration::from_millis(200)).unwrap() {
            break sample;
        }
    };
    assert_eq!(received.key_expr().as_str(), keys.cmd_vel(&robot));
    let bytes = received.payload().to_bytes();
    assert_eq!(VelocityCommand::decode(&bytes, &Limits::default()), Ok(command));

    // get -> queryable: the cloud's reasoning query in miniature.
    let report = HazardReport {
        robot_id: "go1".into(),
        keyframe_seq: 9,
        stamp: 4.5,
        hazards: vec![Hazard::new("closed door", 2, "")],
        ..Default::default()
    };
    let replied = report.clone();
    let reason_keys = keys.clone();
    let _queryable = listener
        .declare_queryable(keys.reason_wildcard())
        .callback(move |query| {
            let id = reason_keys.robot_id_of(query.key_expr().as_str());
            let request =
                query.payload().map(|p| KeyframeRequest::decode(&p.to_bytes(), &Limits::default()));
            let mut answer = replied.clone();
            if let (Ok(_), Some(Ok(request))) = (id, request) {
                answer.keyframe_seq = request.seq;
                let _ = query.reply(query.key_expr().clone(), answer.to_json()).wait();
            }
        })
        .wait()
        .unwrap();
    let request = KeyframeRequest {
        robot_id: "go1".into(),
        seq: 9,
        stamp: 4.5,
        jpeg: jpeg_header(64, 48),
        previous_labels: vec!["chair".into()],
        annotations: vec![],
        sign_texts: vec![],
    };
    let answer = loop {
        assert!(Instant::now() < deadline, "no reply within 15 s");
        let replies = dialer
            .get(keys.reason(&robot))
            .payload(request.encode().unwrap())
            .timeout(Duration::from_millis(500))
            .wait()
            .unwrap();
        if let Ok(reply) = replies.recv() {
            let sample = reply.into_result().expect("a reply sample, not an error");
            break HazardReport::from_json(&sample.payload().to_bytes()).unwrap();
        }
    };
    assert_eq!(answer, report);

    // The bystander has no endpoints in common and multicast is off: it heard nothing.
    assert!(stranger.try_recv().unwrap().is_none());
    dialer.put(keys.cmd_vel(&robot), command.encode().unwrap()).wait().unwrap();
    assert!(stranger.recv_timeout(Duration::from_millis(500)).unwrap().is_none());

    for session in [dialer, listener, bystander] {
        session.close().wait().unwrap();
    }
}
