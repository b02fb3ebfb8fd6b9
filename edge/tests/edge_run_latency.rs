//! Measurement, not a check (ignored by default): frame-to-command latency of the
//! `lac-edge run` process across zenoh on loopback, from the driver's `put` of a frame
//! to the arrival of the velocity command stamped with it, at 64x48 and 640x480 with a
//! goal (so planning and MPPI at the configured size run on every frame).
//!
//! `cargo test -p lac-edge --release --test edge_run_latency -- --ignored --nocapture`

mod edge_run_support;

use std::time::{Duration, Instant};

use edge_run_support::*;

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let i = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[i]
}

async fn measure(width: u32, height: u32, samples: usize, frames: u64, with_cloud: bool) {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let session = test_session(port).await;
    let k = keys();
    let id = robot();
    let mut cmds = collect(&session, k.cmd_vel(&id)).await;
    let mut statuses = collect(&session, k.status(&id)).await;
    let cloud = if with_cloud { Some(TestCloud::start(&session).await) } else { None };
    let listen = free_port();
    let config = format!(
        r#"robot_id = "{ROBOT}"
goal = {{ x = 1.5, y = 0.3 }}
[edge.controller]
samples = {samples}
[edge.keyframe]
min_interval_s = {interval}
[zenoh]
listen = ["tcp/127.0.0.1:{listen}"]
connect = ["tcp/127.0.0.1:{port}"]
[publish]
status_interval_s = 0.2
summary_interval_s = 0
"#,
        interval = if with_cloud { 1.0 } else { 1000.0 }
    );
    let mut edge = start_edge(dir.path(), "edge", &config, &[]);
    wait_for_edge(&session, &mut edge).await;
    let payloads: Vec<(f64, Vec<u8>)> = (0..frames)
        .map(|seq| {
            let stamp = 100.0 + 0.1 * seq as f64;
            (stamp, scene_frame(ROBOT, seq, stamp, width, height).encode().unwrap())
        })
        .collect();
    let key = k.rgbd(&id);
    let mut latencies = Vec::new();
    for (i, (stamp, bytes)) in payloads.into_iter().enumerate() {
        drain(&mut cmds);
        let sent = Instant::now();
        session.put(&key, bytes).await.unwrap();
        let got = wait_for(&mut cmds, Duration::from_secs(5), decode_cmd, |c| c.stamp == stamp)
            .await
            .unwrap_or_else(|| panic!("no command for frame {i}:\n{}", edge.log()));
        // The first frames build the map and the first plan.
        if i >= 5 {
            latencies.push(sent.elapsed().as_secs_f64() * 1e3);
        }
        assert!(got.linear_x.is_finite());
        tokio::time::sleep(Duration::from_millis(30)).await;
    }
    latencies.sort_by(f64::total_cmp);
    if let Some(cloud) = cloud {
        cloud.stop().await;
    }
    drain(&mut statuses);
    let status =
        wait_for(&mut statuses, Duration::from_secs(2), decode_status, |_| true).await.unwrap();
    println!(
        "{width}x{height}, MPPI {samples} samples, hazards {}: frame put -> cmd_vel received over loopback zenoh: \
         median {:.2} ms, p90 {:.2} ms, max {:.2} ms ({} frames); edge stages (last frame) {:?}",
        if status.report_keyframe_seq.is_some() { "segmented" } else { "none" },
        percentile(&latencies, 0.5),
        percentile(&latencies, 0.9),
        latencies.last().unwrap(),
        latencies.len(),
        status.stage_ms.iter().map(|(k, v)| format!("{k} {v:.2}")).collect::<Vec<_>>()
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "measurement; run with --ignored --nocapture"]
async fn frame_to_cmd_latency() {
    measure(64, 48, 2000, 40, false).await;
    measure(640, 480, 2000, 40, false).await;
    measure(640, 480, 2000, 40, true).await;
}
