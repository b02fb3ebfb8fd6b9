//! The zenoh/tokio shell around the edge core: opens the session, declares the
//! liveliness token, publishers and subscribers, starts the optional HTTP endpoint and
//! the core loop on its own thread, and on SIGINT/SIGTERM stops the inputs, lets the loop
//! write its final snapshot and finish the recording, then undeclares everything and
//! closes the session.

use std::sync::Arc;
use std::sync::mpsc;
use std::time::Duration;

use anyhow::{Context, anyhow};
use lac_edge::core::{Clock, EdgeCore};
use lac_edge::monotonic::MonotonicClock;
use lac_edge::node::{
    EdgeNode, LatestSlot, NodeConfig, PayloadGate, Periods, RestoreOutcome, restore_stored,
};
use lac_edge::record::RecordHook;
use lac_shared::process::{ShutdownSignals, open_session};
use tracing::{error, info, warn};
use zenoh::qos::{CongestionControl, Priority};
use zenoh::sample::SampleKind;

use super::cloud_query::QueryLauncher;
use super::config::RunConfig;
use super::events::{Arrived, Event};
use super::http::HttpServer;
use super::node_loop::{NodeLoop, NodeLoopParts, Outputs};
use super::ros2;
use super::segmenter;
use super::snapshots::{self, SnapshotWriter};
use super::status_feed::StatusFeed;

/// How long shutdown waits for the core loop (final snapshot included).
const SHUTDOWN_WAIT: Duration = Duration::from_secs(30);

fn zerr(what: &'static str) -> impl Fn(zenoh::Error) -> anyhow::Error {
    move |e| anyhow!("{what}: {e}")
}

/// Builds the core on `clock`, restoring the map snapshot when configured and present
/// (the configured goal is set on the node, so that a recording holds it).
fn build_core(config: &RunConfig, clock: MonotonicClock) -> anyhow::Result<EdgeCore> {
    let segmenter = segmenter::build(&config.segmenter, &config.onnx_grounded, &config.text_signs)?;
    let mut core = EdgeCore::with_clock(config.core_config(), segmenter, Arc::new(clock))?;
    if let (Some(path), true) = (&config.snapshot.path, config.snapshot.restore) {
        restore_map(&mut core, path);
    }
    Ok(core)
}

/// Restores the map from `path`; an unusable file is moved aside and the edge starts
/// with an empty map.
fn restore_map(core: &mut EdgeCore, path: &std::path::Path) {
    let (stored, moved_to) = snapshots::read_existing(path);
    match restore_stored(core, stored) {
        RestoreOutcome::Absent => info!(path = %path.display(), "no map snapshot yet"),
        RestoreOutcome::Restored { hazard_cells } => {
            info!(path = %path.display(), hazard_cells, "map restored");
        }
        RestoreOutcome::Rejected { reason, set_aside } => {
            let moved_to = if set_aside { snapshots::set_aside(path) } else { moved_to };
            error!(
                path = %path.display(),
                %reason,
                moved_to = ?moved_to,
                "map snapshot not restored; starting with an empty map"
            );
        }
    }
}

/// Runs the edge until SIGINT or SIGTERM.
pub async fn run(config: RunConfig) -> anyhow::Result<()> {
    let clock = MonotonicClock::new();
    let started = clock.now();
    // Watch the signals before anything slow, so an early SIGTERM is a clean stop too.
    let mut signals = ShutdownSignals::new().context("cannot watch SIGTERM and SIGINT")?;
    let keys = config.keys()?;
    let id = config.robot_id()?;
    let core = build_core(&config, clock)?;
    // The recording starts from the core as built (its config and any restored map).
    let record_path = config.record.path.as_deref();
    let recording = RecordHook::start(record_path, &core, config.record.recorder_config())
        .context("cannot start the recording")?;
    if let Some(path) = record_path {
        info!(path = %path.display(), "recording");
    }

    let session = open_session(&config.ros2.session_settings(&config.zenoh)?).await?;

    let publisher = |key: String, priority: Priority, express: bool| {
        let session = session.clone();
        async move {
            session
                .declare_publisher(key)
                .congestion_control(CongestionControl::Drop)
                .priority(priority)
                .express(express)
                .await
                .map_err(zerr("cannot declare a publisher"))
        }
    };
    let outputs = Outputs {
        cmd_vel: publisher(keys.cmd_vel(&id), Priority::InteractiveHigh, true).await?,
        costmap: publisher(keys.costmap(&id), Priority::DataLow, false).await?,
        hazards: publisher(keys.hazards(&id), Priority::Data, false).await?,
        status: publisher(keys.status(&id), Priority::Data, false).await?,
    };

    let (events_tx, events_rx) = mpsc::channel::<Event>();
    let frames = Arc::new(LatestSlot::<Arrived>::new());

    let snapshot_writer = match &config.snapshot.path {
        Some(path) => {
            let tx = events_tx.clone();
            let writer = SnapshotWriter::start(path.clone(), move |result| {
                let _ = tx.send(Event::SnapshotWritten(result));
            })
            .context("cannot start the snapshot writer")?;
            Some(writer)
        }
        None => None,
    };

    let queries = QueryLauncher {
        session: session.clone(),
        runtime: tokio::runtime::Handle::current(),
        key: keys.reason(&id),
        timeout: Duration::from_secs_f64(config.edge.cloud.query_timeout_s),
        events: events_tx.clone(),
    };
    let feed = StatusFeed::new();
    let http = if config.http.enabled {
        let after = Duration::from_secs_f64(config.http.unhealthy_after_s);
        Some(HttpServer::start(config.http.listen, feed.reader(), after).await?)
    } else {
        None
    };
    let summary = config.publish.summary_interval_s;
    let periods = Periods {
        status: Duration::from_secs_f64(config.publish.status_interval_s),
        snapshot: snapshot_writer
            .as_ref()
            .map(|_| Duration::from_secs_f64(config.snapshot.interval_s)),
        summary: (summary > 0.0).then(|| Duration::from_secs_f64(summary)),
    };
    // ROS 2: the node and its outputs now, its inputs once the loop runs.
    let mut ros2_node = None;
    let ros2_frames = Arc::new(LatestSlot::new());
    let ros2_loop = if config.ros2.enabled {
        let r = &config.ros2;
        let mut node = ros2::Ros2Node::declare(session.clone(), r.naming(), &r.node_name).await?;
        let outputs = ros2::Ros2Outputs::declare(&mut node, r, config.limits.clone()).await?;
        let counters = Default::default();
        ros2_node = Some(node);
        Some((ros2_frames.clone(), ros2::Ros2Loop { outputs, counters }))
    } else {
        None
    };
    let ros2_counters = ros2_loop.as_ref().map(|(_, l)| l.counters.clone());
    let mut node = EdgeNode::new(core, NodeConfig::new(config.limits.clone(), periods), started);
    node.set_recording(recording);
    if let Some(goal) = config.goal {
        node.set_goal(goal.into());
    }
    let node_loop = NodeLoop::new(NodeLoopParts {
        node,
        clock,
        frames: frames.clone(),
        events: events_rx,
        outputs,
        queries,
        snapshots: snapshot_writer,
        feed,
        ros2: ros2_loop,
    });
    let (done_tx, mut done_rx) = tokio::sync::oneshot::channel::<()>();
    let core_thread = std::thread::Builder::new()
        .name("lac-edge-core".into())
        .spawn(move || {
            node_loop.run();
            let _ = done_tx.send(());
        })
        .context("cannot start the core thread")?;

    // Inputs, declared once the loop is ready for them.
    let rgbd = {
        let (frames, tx) = (frames.clone(), events_tx.clone());
        let gate = PayloadGate::new(&config.limits);
        session
            .declare_subscriber(keys.rgbd(&id))
            .callback(move |sample| {
                let bytes = sample.payload().len();
                if !gate.admits(bytes) {
                    let _ = tx.send(Event::PayloadOversized { bytes });
                    return;
                }
                let arrived = Arrived { payload: sample.payload().clone(), at: clock.now() };
                if frames.offer(arrived) {
                    let _ = tx.send(Event::FrameReady);
                }
            })
            .await
            .map_err(zerr("cannot subscribe to frames"))?
    };
    let goal = {
        let tx = events_tx.clone();
        session
            .declare_subscriber(keys.goal(&id))
            .callback(move |sample| {
                let _ = tx.send(Event::Goal(sample.payload().to_bytes().into_owned()));
            })
            .await
            .map_err(zerr("cannot subscribe to goals"))?
    };
    let cloud_health = {
        let tx = events_tx.clone();
        session
            .liveliness()
            .declare_subscriber(keys.health_cloud_wildcard())
            .history(true)
            .callback(move |sample| {
                let alive = sample.kind() == SampleKind::Put;
                let key = sample.key_expr().to_string();
                let _ = tx.send(Event::CloudToken { key, alive });
            })
            .await
            .map_err(zerr("cannot watch cloud liveliness"))?
    };
    if let (Some(node), Some(counters)) = (&mut ros2_node, ros2_counters) {
        ros2::inbound::subscribe(
            node,
            &config.ros2,
            id.as_str(),
            counters,
            ros2_frames,
            events_tx.clone(),
            clock,
        )
        .await?;
        info!(
            convention = ?config.ros2.convention,
            domain_id = config.ros2.domain_id,
            namespace = %config.ros2.namespace,
            costmap_only = config.ros2.costmap_only,
            "ROS 2 front end running"
        );
    }
    let token = session
        .liveliness()
        .declare_token(keys.health_edge(&id))
        .await
        .map_err(zerr("cannot declare the liveliness token"))?;
    info!(
        robot = %id,
        rgbd = %keys.rgbd(&id),
        reason = %keys.reason(&id),
        segmenter = %config.segmenter,
        zid = %session.zid(),
        "edge running"
    );

    let ended_by_itself = tokio::select! {
        signal = signals.next() => {
            info!(signal, "shutting down");
            false
        }
        _ = &mut done_rx => true,
    };

    // Stop the inputs, then let the loop finish (final snapshot, last status).
    if let Some(node) = ros2_node {
        node.close().await;
    }
    for (what, result) in [("frames", rgbd.undeclare().await), ("goals", goal.undeclare().await)] {
        if let Err(e) = result {
            warn!(what, error = %e, "cannot undeclare a subscriber");
        }
    }
    let _ = events_tx.send(Event::Shutdown);
    drop(events_tx);
    let core_stopped =
        ended_by_itself || tokio::time::timeout(SHUTDOWN_WAIT, &mut done_rx).await.is_ok();
    let core_panicked = if core_stopped {
        core_thread.join().is_err()
    } else {
        error!("the core loop did not stop in time");
        false
    };
    if let Some(http) = http {
        http.stop().await;
    }
    if let Err(e) = token.undeclare().await {
        warn!(error = %e, "cannot undeclare the liveliness token");
    }
    if let Err(e) = cloud_health.undeclare().await {
        warn!(error = %e, "cannot undeclare the liveliness subscriber");
    }
    if let Err(e) = session.close().await {
        warn!(error = %e, "cannot close the zenoh session");
    }
    if core_panicked || ended_by_itself || !core_stopped {
        return Err(anyhow!("the core loop stopped unexpectedly"));
    }
    info!("edge stopped");
    Ok(())
}
