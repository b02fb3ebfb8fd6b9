//! The zenoh/tokio shell of `lac-sim serve`: opens the session, publishes frames, goal and
//! run state, subscribes to commands and to what the edge sends back, watches the edge's
//! liveliness token, serves HTTP, records the run if asked, and on SIGINT/SIGTERM (or the
//! end of the run) stops everything in order, closing the recording last.

use std::sync::atomic::Ordering;
use std::sync::{Arc, Mutex, mpsc};
use std::time::{Duration, Instant};

use anyhow::{Context, anyhow};
use lac_shared::process::{ShutdownSignals, WarnThrottle, open_session};
use lac_shared::{Goal, Limits};
use tracing::{error, info, warn};
use zenoh::Wait;
use zenoh::qos::{CongestionControl, Priority};
use zenoh::sample::SampleKind;

use super::clock::SimClock;
use super::config::{ServeConfig, sim_status_key};
use super::frames::{FrameSink, RenderJob, RenderSetup, SeenWarnings, spawn_renderer};
use super::observed::EdgeObservations;
use super::publish::{publish_goals, publish_status};
use super::recording::ServeRecording;
use super::snapshot::CoreSnapshot;
use super::state::{Counters, SharedState, WARN_INTERVAL, lock};
use super::world_loop::WorldLoop;
use crate::render::Renderer;
use crate::scenario::Scenario;
use crate::stepper::WorldStepper;

/// How long shutdown waits for the world and render threads.
const SHUTDOWN_WAIT: Duration = Duration::from_secs(10);

/// What `lac-sim serve` runs.
pub struct ServeOptions {
    pub scenario: Scenario,
    pub route: usize,
    pub config: ServeConfig,
    /// Publish the route goal whenever the edge's token appears.
    pub publish_goal: bool,
    /// Stop serving once the run finished (goal, collision, hazard zone or time limit).
    pub exit_on_finish: bool,
}

fn zerr(what: &'static str) -> impl Fn(zenoh::Error) -> anyhow::Error {
    move |e| anyhow!("{what}: {e}")
}

/// Serves the scenario until SIGINT/SIGTERM (or the end of the run with `exit_on_finish`).
pub async fn run(options: ServeOptions) -> anyhow::Result<()> {
    let mut signals = ShutdownSignals::new().context("cannot watch SIGTERM and SIGINT")?;
    let ServeOptions { scenario, route, config, publish_goal, exit_on_finish } = options;
    config.validate()?;
    let keys = config.keys()?;
    let id = config.robot()?;
    let stepper = WorldStepper::new(&scenario, route, config.stepper_settings())?;
    let renderer = Renderer::new(config.camera).context("`camera`")?;
    let goal = stepper.route().goal;
    let goal = Goal { x: goal.x, y: goal.y, yaw: None };
    let recording = ServeRecording::start(
        config.record.as_deref(),
        id.as_str(),
        &scenario.name,
        &stepper.route().name,
        config.recorder.clone(),
    )
    .context("cannot start the recording")?;
    let started = Instant::now();
    let shared = Arc::new(SharedState {
        started,
        scenario: scenario.name.clone(),
        route: stepper.route().name.clone(),
        robot_id: id.to_string(),
        rate_window_s: config.costmap_rate_window_s,
        clock: Mutex::new(SimClock::new(config.realtime_factor, started)),
        core: Mutex::new(CoreSnapshot::of(&stepper)),
        observed: Mutex::new(EdgeObservations::new(config.costmap_ring)),
        counters: Counters::default(),
        recording,
        shutdown: Default::default(),
        warnings: Mutex::new(WarnThrottle::new(WARN_INTERVAL)),
    });

    let listener = tokio::net::TcpListener::bind(config.http.listen)
        .await
        .with_context(|| format!("cannot listen for HTTP on {}", config.http.listen))?;
    let http_addr = listener.local_addr().context("HTTP listener address")?;

    let session = open_session(&config.zenoh).await?;
    let rgbd = session
        .declare_publisher(keys.rgbd(&id))
        .congestion_control(CongestionControl::Drop)
        .priority(Priority::DataHigh)
        .await
        .map_err(zerr("cannot declare the frame publisher"))?;
    let sink: FrameSink = Box::new(move |bytes| rgbd.put(bytes).wait().map_err(|e| e.to_string()));
    let (job_tx, job_rx) = mpsc::sync_channel::<RenderJob>(0);
    let (warnings_tx, warnings_rx) = mpsc::channel::<SeenWarnings>();
    let setup = RenderSetup {
        renderer,
        robot_id: id.to_string(),
        zones: stepper.hazard_zones().to_vec(),
        warnings: warnings_tx,
    };
    let render_thread = spawn_renderer(setup, job_rx, sink, shared.clone())
        .context("cannot start the render thread")?;

    let limits = Limits::default();
    let (cmd_tx, cmd_rx) = mpsc::channel::<lac_shared::VelocityCommand>();
    let cmd_sub = {
        let (shared, limits) = (shared.clone(), limits.clone());
        session
            .declare_subscriber(keys.cmd_vel(&id))
            .callback(move |sample| {
                let bytes = sample.payload().to_bytes();
                match lac_shared::VelocityCommand::decode(&bytes, &limits) {
                    Ok(c) => {
                        Counters::bump(&shared.counters.cmd_received);
                        if shared.recording.is_on() {
                            shared.recording.command(shared.sim_s(), c);
                        }
                        let _ = cmd_tx.send(c);
                    }
                    Err(e) => {
                        let n = shared.counters.cmd_rejected.fetch_add(1, Ordering::Relaxed) + 1;
                        if let Some(suppressed) = shared.warn_allowed("cmd_vel") {
                            warn!(rejected = n, suppressed, error = %e, "velocity command rejected");
                        }
                    }
                }
            })
            .await
            .map_err(zerr("cannot subscribe to velocity commands"))?
    };
    let costmap_sub = {
        let (shared, limits) = (shared.clone(), limits.clone());
        session
            .declare_subscriber(keys.costmap(&id))
            .callback(move |sample| {
                let at = shared.wall_s();
                lock(&shared.observed).costmap_arrived(at);
                if shared.recording.is_on() {
                    let bytes = sample.payload().to_bytes();
                    shared.recording.costmap(shared.sim_s(), &bytes, &limits);
                }
            })
            .await
            .map_err(zerr("cannot subscribe to cost maps"))?
    };
    let status_sub = {
        let (shared, limits) = (shared.clone(), limits.clone());
        session
            .declare_subscriber(keys.status(&id))
            .callback(move |sample| {
                let bytes = sample.payload().to_bytes();
                let valid = {
                    let mut observed = lock(&shared.observed);
                    let valid = observed.edge_status_arrived(&bytes, &limits);
                    if valid
                        && let Some(value) = shared
                            .recording
                            .is_on()
                            .then(|| observed.edge_status().cloned())
                            .flatten()
                    {
                        shared.recording.edge_status(shared.sim_s(), value);
                    }
                    valid
                };
                if !valid && let Some(suppressed) = shared.warn_allowed("edge_status") {
                    warn!(suppressed, "edge status rejected");
                }
            })
            .await
            .map_err(zerr("cannot subscribe to edge status"))?
    };
    let hazards_sub = {
        let (shared, limits) = (shared.clone(), limits.clone());
        session
            .declare_subscriber(keys.hazards(&id))
            .callback(move |sample| {
                let bytes = sample.payload().to_bytes();
                let valid = {
                    let mut observed = lock(&shared.observed);
                    let valid = observed.hazards_arrived(&bytes, &limits);
                    if valid
                        && let Some(value) =
                            shared.recording.is_on().then(|| observed.hazards().cloned()).flatten()
                    {
                        shared.recording.hazards(shared.sim_s(), value);
                    }
                    valid
                };
                if !valid && let Some(suppressed) = shared.warn_allowed("hazards") {
                    warn!(suppressed, "edge hazards message rejected");
                }
            })
            .await
            .map_err(zerr("cannot subscribe to edge hazards"))?
    };
    let (token_tx, token_rx) = tokio::sync::mpsc::unbounded_channel::<()>();
    let edge_watch = {
        let shared = shared.clone();
        session
            .liveliness()
            .declare_subscriber(keys.health_edge(&id))
            .history(true)
            .callback(move |sample| {
                let alive = sample.kind() == SampleKind::Put;
                lock(&shared.observed).edge_token(alive);
                info!(alive, key = %sample.key_expr(), "edge liveliness changed");
                if alive {
                    let _ = token_tx.send(());
                }
            })
            .await
            .map_err(zerr("cannot watch the edge's liveliness"))?
    };
    let goal_task = tokio::spawn(publish_goals(
        session.clone(),
        keys.goal(&id),
        goal,
        publish_goal,
        token_rx,
        shared.clone(),
    ));
    let status_task = tokio::spawn(publish_status(
        session.clone(),
        sim_status_key(&keys, &id),
        Duration::from_secs_f64(1.0 / config.status_rate_hz),
        shared.clone(),
    ));

    let (http_stop_tx, http_stop_rx) = tokio::sync::oneshot::channel::<()>();
    let app = super::http::router(shared.clone());
    let mut http_task = tokio::spawn(async move {
        axum::serve(listener, app)
            .with_graceful_shutdown(async {
                let _ = http_stop_rx.await;
            })
            .await
    });

    let (finish_tx, mut finish_rx) = tokio::sync::oneshot::channel::<()>();
    let world_loop = WorldLoop {
        stepper,
        shared: shared.clone(),
        commands: cmd_rx,
        render: job_tx,
        warnings: warnings_rx,
        camera_rate_hz: config.camera_rate_hz,
        on_finish: exit_on_finish.then(|| {
            Box::new(move || {
                let _ = finish_tx.send(());
            }) as Box<dyn FnOnce() + Send>
        }),
    };
    let world_thread = std::thread::Builder::new()
        .name("lac-sim-world".into())
        .spawn(move || world_loop.run())
        .context("cannot start the world thread")?;

    info!(
        scenario = %scenario.name,
        route = %shared.route,
        robot = %id,
        rgbd = %keys.rgbd(&id),
        cmd_vel = %keys.cmd_vel(&id),
        status = %sim_status_key(&keys, &id),
        http = %http_addr,
        zid = %session.zid(),
        realtime_factor = config.realtime_factor,
        "simulator serving"
    );

    let mut failure = None;
    tokio::select! {
        signal = signals.next() => info!(signal, "shutting down"),
        Ok(()) = &mut finish_rx => info!("run finished; shutting down (--exit-on-finish)"),
        result = &mut http_task => {
            let reason = match result {
                Ok(Ok(())) => "the HTTP server stopped".to_string(),
                Ok(Err(e)) => format!("the HTTP server failed: {e}"),
                Err(e) => format!("the HTTP server task failed: {e}"),
            };
            error!(%reason);
            failure = Some(reason);
        }
    }

    shared.shutdown.store(true, Ordering::Relaxed);
    for (what, result) in [
        ("commands", cmd_sub.undeclare().await),
        ("cost maps", costmap_sub.undeclare().await),
        ("edge status", status_sub.undeclare().await),
        ("hazards", hazards_sub.undeclare().await),
        ("edge liveliness", edge_watch.undeclare().await),
    ] {
        if let Err(e) = result {
            warn!(what, error = %e, "cannot undeclare a subscriber");
        }
    }
    let joined = tokio::time::timeout(
        SHUTDOWN_WAIT,
        tokio::task::spawn_blocking(move || {
            world_thread.join().is_ok() && render_thread.join().is_ok()
        }),
    )
    .await;
    if !matches!(joined, Ok(Ok(true))) {
        error!("the world or render thread did not stop cleanly");
    }
    goal_task.abort();
    status_task.abort();
    let _ = goal_task.await;
    let recording = shared.clone();
    match tokio::task::spawn_blocking(move || recording.recording.finish()).await {
        Ok(Some(Ok(summary))) => {
            if !summary.inputs_complete() {
                warn!(dropped = ?summary.dropped, "the recording dropped frames or goals; its replay will not be exact");
            }
            info!(path = %summary.path.display(), messages = ?summary.messages, dropped = ?summary.dropped, "recording finished");
        }
        Ok(Some(Err(e))) => {
            error!(error = %e, "the recording did not finish");
            if failure.is_none() {
                failure = Some(format!("the recording did not finish: {e}"));
            }
        }
        Ok(None) => {}
        Err(e) => error!(error = %e, "the recording task failed"),
    }
    let final_status = shared.status();
    if let Ok(json) = serde_json::to_vec(&final_status) {
        let _ = session.put(sim_status_key(&keys, &id), json).await;
    }
    let _ = http_stop_tx.send(());
    let _ = tokio::time::timeout(SHUTDOWN_WAIT, http_task).await;
    if let Err(e) = session.close().await {
        warn!(error = %e, "cannot close the zenoh session");
    }
    info!(
        sim_time_s = final_status.core.sim_time_s,
        goal_reached = final_status.core.goal_reached,
        collisions = final_status.core.collisions.len(),
        hazard_zone = final_status.core.entered_hazard_zone.as_ref().map(|e| e.zone.as_str()),
        timed_out = final_status.core.timed_out,
        frames_published = final_status.frames_published,
        cmd_received = final_status.cmd_received,
        goals_published = final_status.goals_published,
        costmaps_received = final_status.edge.costmaps_received,
        "simulator stopped"
    );
    match failure {
        Some(reason) => Err(anyhow!(reason)),
        None => Ok(()),
    }
}
