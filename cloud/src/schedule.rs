//! Per-robot scheduling of reasoning cycles: at most one cycle in flight per robot, one
//! keyframe waiting behind it, and a newer keyframe replacing a waiting older one (the
//! replaced query is answered with `Superseded`). Robots run concurrently; at most
//! `max_robots` robots hold a slot at once, a further robot is refused (`TooManyRobots`).

use crate::metrics::Metrics;
use crate::reason::{BoxFuture, ReasonError, Reasoner};
use lac_shared::{HazardReport, KeyframeRequest};
use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tokio::sync::{oneshot, watch};

/// Told about every finished cycle (to log it, update dashboards ...). The returned
/// future (e.g. the log commit) completes before the querier gets its answer.
pub trait CycleObserver: Send + Sync {
    fn finished(
        &self,
        keyframe: &KeyframeRequest,
        result: &Result<HazardReport, ReasonError>,
        took: Duration,
    ) -> BoxFuture<'static, ()>;
}

type Reply = oneshot::Sender<Result<HazardReport, ReasonError>>;

struct Pending {
    keyframe: Arc<KeyframeRequest>,
    reply: Reply,
    queued_at: Instant,
}

#[derive(Default)]
struct Slot {
    running: bool,
    waiting: Option<Pending>,
}

/// The scheduler shared by every entry point (zenoh queries, HTTP).
pub struct Scheduler {
    backend: Arc<dyn Reasoner>,
    observer: Option<Arc<dyn CycleObserver>>,
    metrics: Arc<Metrics>,
    slots: Mutex<HashMap<String, Slot>>,
    running: watch::Sender<usize>,
    max_robots: usize,
}

impl Scheduler {
    /// A scheduler with no observer and no cap on robots.
    pub fn new(backend: Arc<dyn Reasoner>, metrics: Arc<Metrics>) -> Arc<Self> {
        Self::build(backend, metrics, None, usize::MAX)
    }

    /// A scheduler telling `observer` about every cycle, serving at most `max_robots`
    /// robots at once.
    pub fn with_observer(
        backend: Arc<dyn Reasoner>,
        metrics: Arc<Metrics>,
        observer: Arc<dyn CycleObserver>,
        max_robots: usize,
    ) -> Arc<Self> {
        Self::build(backend, metrics, Some(observer), max_robots)
    }

    fn build(
        backend: Arc<dyn Reasoner>,
        metrics: Arc<Metrics>,
        observer: Option<Arc<dyn CycleObserver>>,
        max_robots: usize,
    ) -> Arc<Self> {
        Arc::new(Self {
            backend,
            observer,
            metrics,
            slots: Mutex::new(HashMap::new()),
            running: watch::Sender::new(0),
            max_robots,
        })
    }

    /// Robots holding a slot now (a cycle running, maybe one waiting).
    pub fn tracked_robots(&self) -> usize {
        self.slots.lock().unwrap_or_else(|p| p.into_inner()).len()
    }

    pub fn source(&self) -> &str {
        self.backend.source()
    }

    /// Reasons about `keyframe` once the robot's previous cycle is done. Resolves to the
    /// report, or to `Superseded` when a newer keyframe of the robot arrived while this
    /// one was waiting.
    pub async fn submit(
        self: &Arc<Self>,
        keyframe: KeyframeRequest,
    ) -> Result<HazardReport, ReasonError> {
        let (reply, answer) = oneshot::channel();
        let pending = Pending { keyframe: Arc::new(keyframe), reply, queued_at: Instant::now() };
        if let Some(start) = self.enqueue(pending)? {
            let this = self.clone();
            tokio::spawn(async move { this.drive(start).await });
        }
        answer.await.unwrap_or(Err(ReasonError::ShuttingDown))
    }

    /// Puts a keyframe in its robot's slot; returns it when it can start right away.
    /// A new robot past `max_robots` is refused.
    fn enqueue(&self, pending: Pending) -> Result<Option<Pending>, ReasonError> {
        let mut slots = self.slots.lock().unwrap_or_else(|p| p.into_inner());
        let robot_id = &pending.keyframe.robot_id;
        if !slots.contains_key(robot_id) && slots.len() >= self.max_robots {
            self.metrics.robots_refused.inc();
            self.metrics.cycle(self.backend.source(), "refused");
            return Err(ReasonError::TooManyRobots {
                robot_id: robot_id.clone(),
                max_robots: self.max_robots,
            });
        }
        let slot = slots.entry(robot_id.clone()).or_default();
        if !slot.running {
            slot.running = true;
            self.running.send_modify(|n| *n += 1);
            return Ok(Some(pending));
        }
        let seq = pending.keyframe.seq;
        match slot.waiting.take() {
            // An older arrival must not replace a newer waiting keyframe.
            Some(waiting) if waiting.keyframe.seq > seq => {
                let by_seq = waiting.keyframe.seq;
                slot.waiting = Some(waiting);
                self.supersede(pending, by_seq);
            }
            Some(waiting) => {
                slot.waiting = Some(pending);
                self.supersede(waiting, seq);
            }
            None => slot.waiting = Some(pending),
        }
        Ok(None)
    }

    fn supersede(&self, pending: Pending, by_seq: u64) {
        self.metrics.cycle(self.backend.source(), "superseded");
        let _ =
            pending.reply.send(Err(ReasonError::Superseded { seq: pending.keyframe.seq, by_seq }));
    }

    /// Runs cycles for one robot until its slot is empty.
    async fn drive(self: Arc<Self>, mut pending: Pending) {
        loop {
            self.metrics.stage("queue", pending.queued_at.elapsed());
            let started = Instant::now();
            self.metrics.cycles_in_flight.inc();
            let backend = self.backend.clone();
            let keyframe = pending.keyframe.clone();
            // Its own task, so that a panicking backend fails one cycle, not the robot's slot.
            let result = tokio::spawn(async move { backend.reason(&keyframe).await })
                .await
                .unwrap_or_else(|e| Err(ReasonError::Internal(e.to_string())));
            self.metrics.cycles_in_flight.dec();
            let took = started.elapsed();
            self.metrics.stage("cycle", took);
            let source = self.backend.source();
            match &result {
                Ok(_) => self.metrics.cycle(source, "ok"),
                Err(e) => {
                    self.metrics.cycle(source, "error");
                    tracing::warn!(robot = %pending.keyframe.robot_id, seq = pending.keyframe.seq, error = %e, "reasoning cycle failed");
                }
            }
            if let Some(observer) = &self.observer {
                observer.finished(&pending.keyframe, &result, took).await;
            }
            let _ = pending.reply.send(result);
            let next = {
                let mut slots = self.slots.lock().unwrap_or_else(|p| p.into_inner());
                let robot = &pending.keyframe.robot_id;
                match slots.get_mut(robot).and_then(|slot| slot.waiting.take()) {
                    Some(next) => Some(next),
                    None => {
                        slots.remove(robot);
                        self.running.send_modify(|n| *n -= 1);
                        None
                    }
                }
            };
            match next {
                Some(next) => pending = next,
                None => return,
            }
        }
    }

    /// Robots with a cycle running now.
    pub fn busy_robots(&self) -> usize {
        *self.running.borrow()
    }

    /// Waits until no cycle is running, or `timeout` passes; returns whether it is idle.
    pub async fn drain(&self, timeout: Duration) -> bool {
        let mut watcher = self.running.subscribe();
        tokio::time::timeout(timeout, watcher.wait_for(|n| *n == 0)).await.is_ok()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};
    use tokio::sync::Semaphore;

    /// A backend that waits for a permit per cycle and records concurrency per robot.
    struct Gated {
        gate: Semaphore,
        active: Mutex<HashMap<String, usize>>,
        max_per_robot: AtomicUsize,
        max_total: AtomicUsize,
        total: AtomicUsize,
        seen: Mutex<Vec<(String, u64)>>,
    }

    impl Gated {
        fn new() -> Arc<Self> {
            Arc::new(Self {
                gate: Semaphore::new(0),
                active: Mutex::new(HashMap::new()),
                max_per_robot: AtomicUsize::new(0),
                max_total: AtomicUsize::new(0),
                total: AtomicUsize::new(0),
                seen: Mutex::new(Vec::new()),
            })
        }
    }

    impl Reasoner for Gated {
        fn source(&self) -> &str {
            "gated"
        }
        fn reason<'a>(
            &'a self,
            kf: &'a KeyframeRequest,
        ) -> BoxFuture<'a, Result<HazardReport, ReasonError>> {
            Box::pin(async move {
                {
                    let mut active = self.active.lock().unwrap();
                    let n = active.entry(kf.robot_id.clone()).or_default();
                    *n += 1;
                    self.max_per_robot.fetch_max(*n, Ordering::SeqCst);
                    let total = self.total.fetch_add(1, Ordering::SeqCst) + 1;
                    self.max_total.fetch_max(total, Ordering::SeqCst);
                    self.seen.lock().unwrap().push((kf.robot_id.clone(), kf.seq));
                }
                self.gate.acquire().await.unwrap().forget();
                *self.active.lock().unwrap().get_mut(&kf.robot_id).unwrap() -= 1;
                self.total.fetch_sub(1, Ordering::SeqCst);
                if kf.seq == 666 {
                    panic!("backend bug");
                }
                Ok(HazardReport {
                    robot_id: kf.robot_id.clone(),
                    keyframe_seq: kf.seq,
                    ..Default::default()
                })
            })
        }
    }

    fn kf(robot: &str, seq: u64) -> KeyframeRequest {
        KeyframeRequest {
            robot_id: robot.into(),
            seq,
            stamp: 0.0,
            jpeg: Vec::new(),
            previous_labels: Vec::new(),
            annotations: Vec::new(),
            sign_texts: Vec::new(),
        }
    }

    async fn settle() {
        for _ in 0..20 {
            tokio::task::yield_now().await;
        }
    }

    #[tokio::test]
    async fn newer_keyframes_replace_waiting_ones() {
        let backend = Gated::new();
        let scheduler = Scheduler::new(backend.clone(), Arc::new(Metrics::new()));
        let spawn = |seq| {
            let s = scheduler.clone();
            tokio::spawn(async move { s.submit(kf("go1", seq)).await })
        };
        let first = spawn(1);
        settle().await;
        let second = spawn(2);
        settle().await;
        let third = spawn(3);
        settle().await;
        // Out of order: older than the waiting keyframe 3, so it is the one dropped.
        let stale = spawn(2);
        settle().await;
        assert_eq!(second.await.unwrap(), Err(ReasonError::Superseded { seq: 2, by_seq: 3 }));
        assert_eq!(stale.await.unwrap(), Err(ReasonError::Superseded { seq: 2, by_seq: 3 }));
        backend.gate.add_permits(2);
        assert_eq!(first.await.unwrap().unwrap().keyframe_seq, 1);
        assert_eq!(third.await.unwrap().unwrap().keyframe_seq, 3);
        assert_eq!(*backend.seen.lock().unwrap(), [("go1".to_string(), 1), ("go1".to_string(), 3)]);
        assert_eq!(backend.max_per_robot.load(Ordering::SeqCst), 1);
        assert!(scheduler.drain(Duration::from_secs(1)).await);
    }

    #[tokio::test]
    async fn robots_run_concurrently_and_panics_fail_one_cycle() {
        let backend = Gated::new();
        let scheduler = Scheduler::new(backend.clone(), Arc::new(Metrics::new()));
        let tasks: Vec<_> = (0..5)
            .map(|r| {
                let s = scheduler.clone();
                tokio::spawn(async move {
                    s.submit(kf(&format!("r{r}"), if r == 0 { 666 } else { 1 })).await
                })
            })
            .collect();
        settle().await;
        assert_eq!(backend.max_total.load(Ordering::SeqCst), 5);
        assert_eq!(scheduler.busy_robots(), 5);
        backend.gate.add_permits(5);
        let results: Vec<_> = futures_join(tasks).await;
        assert!(matches!(results[0], Err(ReasonError::Internal(_))));
        assert!(results[1..].iter().all(|r| r.is_ok()));
        // The robot whose cycle panicked is served again.
        backend.gate.add_permits(1);
        assert!(scheduler.submit(kf("r0", 2)).await.is_ok());
        assert!(scheduler.drain(Duration::from_secs(1)).await);
    }

    #[tokio::test]
    async fn robots_past_the_cap_are_refused_until_a_slot_frees() {
        let backend = Gated::new();
        let metrics = Arc::new(Metrics::new());
        let scheduler = Scheduler::build(backend.clone(), metrics.clone(), None, 2);
        let spawn = |robot: &'static str| {
            let s = scheduler.clone();
            tokio::spawn(async move { s.submit(kf(robot, 1)).await })
        };
        let a = spawn("a");
        let b = spawn("b");
        settle().await;
        assert_eq!(scheduler.tracked_robots(), 2);
        assert_eq!(
            scheduler.submit(kf("c", 1)).await,
            Err(ReasonError::TooManyRobots { robot_id: "c".into(), max_robots: 2 })
        );
        backend.gate.add_permits(2);
        assert!(a.await.unwrap().is_ok() && b.await.unwrap().is_ok());
        assert_eq!(scheduler.tracked_robots(), 0);
        backend.gate.add_permits(1);
        assert!(scheduler.submit(kf("c", 1)).await.is_ok());
        assert!(metrics.encode().contains("lac_cloud_robots_refused_total 1"));
    }

    async fn futures_join<T>(tasks: Vec<tokio::task::JoinHandle<T>>) -> Vec<T> {
        let mut out = Vec::new();
        for t in tasks {
            out.push(t.await.unwrap());
        }
        out
    }
}
