//! The running cloud service: builds the backend, scheduler, report log and fleet state
//! from the config, opens the zenoh session (queryable on `lac/cloud/reason/**`,
//! liveliness token, cost-map/status/edge-liveliness subscribers), serves HTTP, and
//! shuts down gracefully: stop taking queries, let running cycles finish, flush the log.

use crate::config::{BackendKind, CloudConfig};
use crate::http::{AppState, router};
use crate::intake::{Answer, ReasonIntake, Refused};
use crate::metrics::Metrics;
use crate::reason::BoxFuture;
use crate::reason::prompts::Prompts;
use crate::reason::{OpenAiReasoner, ReasonError, Reasoner, ReplayReasoner, SceneOracle};
use crate::schedule::{CycleObserver, Scheduler};
use crate::seconds::duration_s;
use crate::state::FleetState;
use crate::store::{LogRecord, ReportLog, now_unix_ms};
use crate::vlm::{ApiKey, VlmClient};
use lac_shared::{HazardReport, KeySpace, KeyframeRequest};
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;

/// Why the service could not start.
#[derive(Debug, thiserror::Error)]
pub enum ServiceError {
    #[error("report log: {0}")]
    Store(#[from] crate::store::StoreError),
    #[error("reasoning backend: {0}")]
    Backend(String),
    #[error("zenoh: {0}")]
    Zenoh(String),
    #[error("HTTP server on {addr}: {source}")]
    Http { addr: SocketAddr, source: std::io::Error },
    #[error("{0}")]
    Config(String),
}

/// Longest wait for the log commit before a reply goes out anyway.
const COMMIT_WAIT: Duration = Duration::from_secs(2);

/// Logs every finished cycle and updates the fleet state.
struct Recorder {
    store: Arc<ReportLog>,
    fleet: Arc<FleetState>,
    metrics: Arc<Metrics>,
}

impl CycleObserver for Recorder {
    fn finished(
        &self,
        keyframe: &KeyframeRequest,
        result: &Result<HazardReport, ReasonError>,
        _took: Duration,
    ) -> BoxFuture<'static, ()> {
        let now = now_unix_ms();
        let record = match result {
            Ok(report) => LogRecord::report(report.clone(), now),
            Err(e) => LogRecord::failure(&keyframe.robot_id, keyframe.seq, e.to_string(), now),
        };
        self.fleet
            .cycle_finished(&keyframe.robot_id, result.as_ref().err().map(ToString::to_string));
        let metrics = self.metrics.clone();
        let appended = self.store.append(record);
        Box::pin(async move {
            let committed = match appended {
                Ok(commit) => tokio::time::timeout(COMMIT_WAIT, commit.wait()).await,
                Err(e) => Ok(Err(e)),
            };
            match committed {
                Ok(Ok(())) => {}
                Ok(Err(e)) => {
                    metrics.store_errors.inc();
                    tracing::error!(error = %e, "cannot log reasoning outcome");
                }
                Err(_) => {
                    tracing::warn!("report log commit is slow; answering before it is durable")
                }
            }
        })
    }
}

/// Builds the backend named in the config.
pub fn build_backend(
    config: &CloudConfig,
    metrics: Arc<Metrics>,
    fleet: Arc<FleetState>,
) -> Result<Arc<dyn Reasoner>, ServiceError> {
    let base = &config.base_dir;
    let reasoning = &config.reasoning;
    Ok(match reasoning.backend {
        BackendKind::Openai => {
            let key_file = config.vlm.api_key_file.as_ref().map(|p| config.resolve(p));
            let key = ApiKey::load(key_file.as_deref(), &config.vlm.api_key_env)
                .map_err(|e| ServiceError::Backend(format!("cannot read the API key file: {e}")))?;
            let client = VlmClient::new(config.vlm.clone(), key, metrics.clone())
                .map_err(|e| ServiceError::Backend(e.to_string()))?;
            let prompts = Prompts::load(&reasoning.openai.prompts, base)
                .map_err(|e| ServiceError::Backend(e.to_string()))?;
            Arc::new(
                OpenAiReasoner::new(Arc::new(client), prompts, reasoning.openai.clone(), metrics)
                    .with_current_images(fleet),
            )
        }
        BackendKind::SceneOracle => Arc::new(
            SceneOracle::from_settings(reasoning.scene_oracle.clone(), base)
                .map_err(|e| ServiceError::Backend(e.to_string()))?,
        ),
        BackendKind::Replay => Arc::new(
            ReplayReasoner::load(&reasoning.replay, base)
                .map_err(|e| ServiceError::Backend(e.to_string()))?,
        ),
    })
}

fn load_token(config: &CloudConfig) -> Result<Option<String>, ServiceError> {
    let http = &config.http;
    let raw = match &http.bearer_token_file {
        Some(path) => Some(std::fs::read_to_string(config.resolve(path)).map_err(|e| {
            ServiceError::Config(format!("cannot read http.bearer_token_file: {e}"))
        })?),
        None => std::env::var(&http.bearer_token_env).ok(),
    };
    Ok(raw.map(|t| t.trim().to_string()).filter(|t| !t.is_empty()))
}

/// A started cloud; drop or [`RunningCloud::shutdown`] to stop it.
pub struct RunningCloud {
    pub metrics: Arc<Metrics>,
    pub store: Arc<ReportLog>,
    pub fleet: Arc<FleetState>,
    pub scheduler: Arc<Scheduler>,
    http_addr: Option<SocketAddr>,
    http_stop: Option<tokio::sync::oneshot::Sender<()>>,
    http_task: Option<tokio::task::JoinHandle<()>>,
    session: zenoh::Session,
    queryable: Option<zenoh::query::Queryable<()>>,
    token: Option<zenoh::liveliness::LivelinessToken>,
    grace: Duration,
}

struct QueryContext {
    intake: ReasonIntake,
    scheduler: Arc<Scheduler>,
}

/// Answers one keyframe query: the intake decides, this only moves bytes.
async fn answer(query: zenoh::query::Query, ctx: Arc<QueryContext>) {
    let payload = query.payload().map(|p| p.to_bytes());
    let keyframe = match ctx.intake.accept(
        query.key_expr().as_str(),
        payload.as_deref(),
        now_unix_ms(),
    ) {
        Ok(keyframe) => keyframe,
        Err(Refused { rejection, count, warn }) => {
            let (kind, key) = (rejection.kind(), query.key_expr());
            if let Some(suppressed) = warn {
                tracing::warn!(%key, kind, message = %rejection, count, suppressed, "rejected keyframe query");
            } else {
                tracing::debug!(%key, kind, message = %rejection, count, "rejected keyframe query");
            }
            if let Err(e) = query.reply_err(rejection.reply_body()).await {
                tracing::debug!(error = %e, "cannot send error reply");
            }
            return;
        }
    };
    let sent = match Answer::of(&ctx.scheduler.submit(keyframe).await) {
        Answer::Report(bytes) => query.reply(query.key_expr().clone(), bytes).await,
        Answer::Error(bytes) => query.reply_err(bytes).await,
    };
    if let Err(e) = sent {
        tracing::debug!(error = %e, "cannot send reply (the querier may have timed out)");
    }
}

/// Logs a refused published message (the intake counted it), throttled per cause.
fn log_refused(key: &str, checked: Result<(), Refused>) {
    if let Err(Refused { rejection, count, warn }) = checked {
        let kind = rejection.kind();
        if let Some(suppressed) = warn {
            tracing::warn!(key, kind, message = %rejection, count, suppressed, "ignored message");
        } else {
            tracing::debug!(key, kind, message = %rejection, count, "ignored message");
        }
    }
}

impl RunningCloud {
    /// Starts everything the config asks for.
    pub async fn start(config: CloudConfig) -> Result<Self, ServiceError> {
        let metrics = Arc::new(Metrics::new());
        let store = Arc::new(ReportLog::open(config.store.clone(), metrics.clone())?);
        let recovery = store.recovery();
        tracing::info!(dir = %config.store.dir.display(), records = recovery.records, "report log open");
        let fleet = Arc::new(FleetState::new(config.service.fleet_limits(), metrics.clone()));
        let backend = build_backend(&config, metrics.clone(), fleet.clone())?;
        let recorder = Arc::new(Recorder {
            store: store.clone(),
            fleet: fleet.clone(),
            metrics: metrics.clone(),
        });
        let scheduler =
            Scheduler::with_observer(backend, metrics.clone(), recorder, config.service.max_robots);

        let session = lac_shared::process::open_session(&config.zenoh)
            .await
            .map_err(|e| ServiceError::Zenoh(e.to_string()))?;
        let keys = config.keys.clone();
        let zerr = |e: zenoh::Error| ServiceError::Zenoh(e.to_string());

        let runtime = tokio::runtime::Handle::current();
        let ctx = Arc::new(QueryContext {
            intake: ReasonIntake::new(
                keys.clone(),
                config.limits.clone(),
                fleet.clone(),
                metrics.clone(),
            ),
            scheduler: scheduler.clone(),
        });
        let queryable = session
            .declare_queryable(keys.reason_wildcard())
            .callback({
                let ctx = ctx.clone();
                move |query| {
                    runtime.spawn(answer(query, ctx.clone()));
                }
            })
            .await
            .map_err(zerr)?;

        let cloud_id = lac_shared::RobotId::new(config.service.cloud_id.clone())
            .map_err(|e| ServiceError::Config(e.to_string()))?;
        let token =
            session.liveliness().declare_token(keys.health_cloud(&cloud_id)).await.map_err(zerr)?;
        Self::subscribe(&session, &keys, &ctx).await?;

        let (http_addr, http_stop, http_task) = if config.http.enabled {
            let state = Arc::new(AppState {
                store: store.clone(),
                fleet: fleet.clone(),
                scheduler: scheduler.clone(),
                metrics: metrics.clone(),
                limits: config.limits.clone(),
                token: load_token(&config)?,
                max_history: config.http.max_history,
            });
            let addr = config.http.listen;
            let listener = tokio::net::TcpListener::bind(addr)
                .await
                .map_err(|source| ServiceError::Http { addr, source })?;
            let bound =
                listener.local_addr().map_err(|source| ServiceError::Http { addr, source })?;
            let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
            let app = router(state, config.http.max_body_bytes);
            let task = tokio::spawn(async move {
                let served = axum::serve(listener, app)
                    .with_graceful_shutdown(async move {
                        let _ = stopped.await;
                    })
                    .await;
                if let Err(e) = served {
                    tracing::error!(error = %e, "HTTP server failed");
                }
            });
            tracing::info!(addr = %bound, "HTTP listening");
            (Some(bound), Some(stop), Some(task))
        } else {
            (None, None, None)
        };
        tracing::info!(backend = scheduler.source(), key = %keys.reason_wildcard(), "cloud serving");
        Ok(Self {
            metrics,
            store,
            fleet,
            scheduler,
            http_addr,
            http_stop,
            http_task,
            session,
            queryable: Some(queryable),
            token: Some(token),
            grace: duration_s(config.service.shutdown_grace_s),
        })
    }

    async fn subscribe(
        session: &zenoh::Session,
        keys: &KeySpace,
        intake: &Arc<QueryContext>,
    ) -> Result<(), ServiceError> {
        let zerr = |e: zenoh::Error| ServiceError::Zenoh(e.to_string());
        let ctx = intake.clone();
        session
            .declare_subscriber(keys.robot_topic_wildcard(lac_shared::RobotTopic::Costmap))
            .callback(move |sample| {
                let bytes = sample.payload().to_bytes();
                let checked = ctx.intake.costmap(sample.key_expr().as_str(), &bytes, now_unix_ms());
                log_refused(sample.key_expr().as_str(), checked);
            })
            .background()
            .await
            .map_err(zerr)?;
        let ctx = intake.clone();
        session
            .declare_subscriber(keys.robot_topic_wildcard(lac_shared::RobotTopic::Status))
            .callback(move |sample| {
                let bytes = sample.payload().to_bytes();
                let checked = ctx.intake.status(sample.key_expr().as_str(), &bytes, now_unix_ms());
                log_refused(sample.key_expr().as_str(), checked);
            })
            .background()
            .await
            .map_err(zerr)?;
        let ctx = intake.clone();
        session
            .liveliness()
            .declare_subscriber(keys.health_edge_wildcard())
            .history(true)
            .callback(move |sample| {
                let alive = sample.kind() == zenoh::sample::SampleKind::Put;
                let key = sample.key_expr().as_str();
                log_refused(key, ctx.intake.liveliness(key, alive, now_unix_ms()));
            })
            .background()
            .await
            .map_err(zerr)?;
        Ok(())
    }

    /// Where HTTP listens (the real port when the config said port 0).
    pub fn http_addr(&self) -> Option<SocketAddr> {
        self.http_addr
    }

    /// Stops taking queries, waits up to the grace period for running cycles, flushes
    /// the report log, and closes HTTP and zenoh.
    pub async fn shutdown(mut self) {
        // Edges watching the token see the cloud go at once.
        if let Some(token) = self.token.take()
            && let Err(e) = token.undeclare().await
        {
            tracing::warn!(error = %e, "cannot undeclare the liveliness token");
        }
        if let Some(queryable) = self.queryable.take()
            && let Err(e) = queryable.undeclare().await
        {
            tracing::warn!(error = %e, "cannot undeclare the queryable");
        }
        let idle = self.scheduler.drain(self.grace).await;
        if !idle {
            tracing::warn!(
                busy = self.scheduler.busy_robots(),
                "shutdown grace period over with cycles running"
            );
        }
        // Give the last replies a moment to leave.
        tokio::time::sleep(Duration::from_millis(50)).await;
        let store = self.store.clone();
        match tokio::task::spawn_blocking(move || store.flush()).await {
            Ok(Ok(())) => {}
            Ok(Err(e)) => tracing::error!(error = %e, "cannot flush the report log"),
            Err(e) => tracing::error!(error = %e, "cannot flush the report log"),
        }
        if let Some(stop) = self.http_stop.take() {
            let _ = stop.send(());
        }
        if let Some(task) = self.http_task.take() {
            let _ = tokio::time::timeout(Duration::from_secs(5), task).await;
        }
        if let Err(e) = self.session.close().await {
            tracing::warn!(error = %e, "cannot close the zenoh session");
        }
        tracing::info!("cloud stopped");
    }
}
