//! Publishes bad input on a robot's keys, as a faulty or hostile process on the network
//! would: random bytes, truncated and shape-corrupted frames and keyframe queries, and
//! payloads over the receivers' size limits. Used by the compose fault tests; prints one
//! JSON line with what it sent.

use clap::Parser;
use lac_shared::{
    CameraIntrinsics, ColorImage, DepthImage, FrameHeader, KeySpace, KeyframeRequest, Pose3,
    RgbdFrame, RobotId, ZenohSettings,
};
use rand::{Rng, SeedableRng, rngs::SmallRng};
use serde_json::json;
use std::time::Duration;

#[derive(Parser, Debug)]
#[command(about = "Publish corrupted and oversized payloads on a robot's keys")]
struct Args {
    /// Zenoh endpoints to connect to (repeatable), e.g. tcp/127.0.0.1:7448.
    #[arg(long = "connect", required = true)]
    connect: Vec<String>,
    #[arg(long, default_value = "go1")]
    robot_id: String,
    #[arg(long, default_value = "lac")]
    key_prefix: String,
    /// Bad payloads of each kind.
    #[arg(long, default_value_t = 20)]
    count: usize,
    /// Size of the oversized payloads, bytes (above the receivers' `max_payload_bytes`).
    #[arg(long, default_value_t = 80 * 1024 * 1024)]
    oversized_bytes: usize,
    /// Oversized payloads of each kind (they are large; a few suffice).
    #[arg(long, default_value_t = 2)]
    oversized_count: usize,
    #[arg(long, default_value_t = 7)]
    seed: u64,
}

#[tokio::main(flavor = "multi_thread", worker_threads = 2)]
async fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let keys = KeySpace::new(args.key_prefix.clone())?;
    let robot = RobotId::new(args.robot_id.clone())?;
    let connect: Vec<&str> = args.connect.iter().map(String::as_str).collect();
    let session = lac_shared::process::open_session(&ZenohSettings::peer(&[], &connect)).await?;
    // Let the routes to the subscribers and queryables settle.
    tokio::time::sleep(Duration::from_secs(2)).await;
    let mut rng = SmallRng::seed_from_u64(args.seed);
    let valid_frame = sample_frame(&args.robot_id).encode()?;
    let valid_query = sample_query(&args.robot_id).encode()?;

    let mut sent = serde_json::Map::new();
    let rgbd = keys.rgbd(&robot);
    let mut frames = 0;
    for i in 0..args.count {
        let payload = match i % 3 {
            0 => random_bytes(&mut rng, 16..4096),
            1 => truncated(&mut rng, &valid_frame),
            _ => flipped(&mut rng, &valid_frame),
        };
        put(&session, &rgbd, payload).await?;
        frames += 1;
    }
    sent.insert("rgbd_corrupted".into(), json!(frames));
    for _ in 0..args.oversized_count {
        put(&session, &rgbd, vec![0xA5; args.oversized_bytes]).await?;
    }
    sent.insert("rgbd_oversized".into(), json!(args.oversized_count));

    let cmd_vel = keys.cmd_vel(&robot);
    for _ in 0..args.count {
        put(&session, &cmd_vel, random_bytes(&mut rng, 1..256)).await?;
    }
    sent.insert("cmd_vel_corrupted".into(), json!(args.count));
    let goal = keys.goal(&robot);
    for i in 0..args.count {
        let payload = if i % 2 == 0 {
            br#"{"x": "far", "y": 1.0}"#.to_vec()
        } else {
            random_bytes(&mut rng, 1..256)
        };
        put(&session, &goal, payload).await?;
    }
    sent.insert("goal_corrupted".into(), json!(args.count));

    let reason = keys.reason(&robot);
    let mut answered_with_error = 0;
    for i in 0..args.count {
        let payload = match i % 3 {
            0 => random_bytes(&mut rng, 16..4096),
            1 => truncated(&mut rng, &valid_query),
            _ => flipped(&mut rng, &valid_query),
        };
        answered_with_error += query(&session, &reason, payload).await?;
    }
    for _ in 0..args.oversized_count {
        answered_with_error += query(&session, &reason, vec![0x5A; args.oversized_bytes]).await?;
    }
    sent.insert("reason_corrupted".into(), json!(args.count));
    sent.insert("reason_oversized".into(), json!(args.oversized_count));
    sent.insert("reason_error_replies".into(), json!(answered_with_error));
    // Give the last puts time to leave before the session closes.
    tokio::time::sleep(Duration::from_secs(1)).await;
    session.close().await.map_err(|e| anyhow::anyhow!("zenoh close: {e}"))?;
    println!("{}", serde_json::Value::Object(sent));
    Ok(())
}

async fn put(session: &zenoh::Session, key: &str, payload: Vec<u8>) -> anyhow::Result<()> {
    // Blocking congestion control: large payloads are delivered, not dropped at the queue.
    session
        .put(key, payload)
        .congestion_control(zenoh::qos::CongestionControl::Block)
        .await
        .map_err(|e| anyhow::anyhow!("put on {key}: {e}"))?;
    // Spread the burst a little, as a misbehaving process would, not a flood.
    tokio::time::sleep(Duration::from_millis(20)).await;
    Ok(())
}

/// Sends a query and returns how many error replies came back.
async fn query(session: &zenoh::Session, key: &str, payload: Vec<u8>) -> anyhow::Result<usize> {
    let replies = session
        .get(key)
        .payload(payload)
        .timeout(Duration::from_secs(5))
        .await
        .map_err(|e| anyhow::anyhow!("get on {key}: {e}"))?;
    let mut errors = 0;
    while let Ok(reply) = replies.recv_async().await {
        if reply.result().is_err() {
            errors += 1;
        }
    }
    Ok(errors)
}

fn random_bytes(rng: &mut SmallRng, len: std::ops::Range<usize>) -> Vec<u8> {
    let n = rng.random_range(len);
    (0..n).map(|_| rng.random()).collect()
}

fn truncated(rng: &mut SmallRng, valid: &[u8]) -> Vec<u8> {
    valid[..rng.random_range(1..valid.len())].to_vec()
}

/// The valid payload with bytes of its first 64 (envelope and header) overwritten.
fn flipped(rng: &mut SmallRng, valid: &[u8]) -> Vec<u8> {
    let mut bytes = valid.to_vec();
    for _ in 0..4 {
        let i = rng.random_range(0..bytes.len().min(64));
        bytes[i] ^= rng.random_range(1..=255u8);
    }
    bytes
}

fn sample_frame(robot_id: &str) -> RgbdFrame {
    let (w, h) = (64u32, 48u32);
    let n = (w * h) as usize;
    RgbdFrame {
        header: FrameHeader {
            robot_id: robot_id.to_string(),
            seq: 1,
            stamp: 0.0,
            intrinsics: CameraIntrinsics::from_hfov(w, h, 1.2),
            camera_to_base: Pose3::identity(),
            base_in_world: Pose3::identity(),
        },
        color: ColorImage::rgb8(w, h, vec![90; n * 3]),
        // Depth one row short: every frame this tool sends is invalid, even one whose
        // corruption happened to miss the envelope.
        depth: DepthImage::millimetres(w, h, vec![1500; n - w as usize]),
        labels: None,
        annotations: Vec::new(),
    }
}

fn sample_query(robot_id: &str) -> KeyframeRequest {
    KeyframeRequest {
        robot_id: robot_id.to_string(),
        seq: 1,
        stamp: 0.0,
        jpeg: vec![0xFF, 0xD8, 0xFF, 0xD9],
        previous_labels: Vec::new(),
        annotations: Vec::new(),
        sign_texts: Vec::new(),
    }
}
