//! The single thread that owns the edge node. Every input (frames, query outcomes,
//! goals, liveliness, timers) arrives here as an event, goes to the node in order, and
//! the actions it returns become zenoh puts, queries and snapshot hand-overs.

use std::sync::Arc;
use std::sync::mpsc::{Receiver, RecvTimeoutError};

use lac_edge::core::Clock;
use lac_edge::monotonic::MonotonicClock;
use lac_edge::node::{Action, EdgeNode, Input, LatestSlot, Topic};
use tracing::debug;
use zenoh::Wait;
use zenoh::pubsub::Publisher;

use super::cloud_query::QueryLauncher;
use super::events::{Arrived, DecodedArrived, Event};
use super::ros2::Ros2Loop;
use super::snapshots::SnapshotWriter;
use super::status_feed::{Published, StatusFeed};

/// The publishers the loop writes to.
pub struct Outputs {
    pub cmd_vel: Publisher<'static>,
    pub costmap: Publisher<'static>,
    pub hazards: Publisher<'static>,
    pub status: Publisher<'static>,
}

impl Outputs {
    fn publisher(&self, topic: Topic) -> &Publisher<'static> {
        match topic {
            Topic::CmdVel => &self.cmd_vel,
            Topic::Costmap => &self.costmap,
            Topic::Hazards => &self.hazards,
            Topic::Status => &self.status,
        }
    }
}

/// Everything [`NodeLoop::new`] needs.
pub struct NodeLoopParts {
    pub node: EdgeNode,
    pub clock: MonotonicClock,
    pub frames: Arc<LatestSlot<Arrived>>,
    pub events: Receiver<Event>,
    pub outputs: Outputs,
    pub queries: QueryLauncher,
    pub snapshots: Option<SnapshotWriter>,
    /// Where each status publish is also left for the HTTP endpoint.
    pub feed: StatusFeed,
    /// The ROS 2 front end, when `[ros2]` is enabled: its frames and its outputs.
    pub ros2: Option<(Arc<LatestSlot<DecodedArrived>>, Ros2Loop)>,
}

/// The node and everything it talks to.
pub struct NodeLoop {
    node: EdgeNode,
    clock: MonotonicClock,
    frames: Arc<LatestSlot<Arrived>>,
    events: Receiver<Event>,
    outputs: Outputs,
    queries: QueryLauncher,
    snapshots: Option<SnapshotWriter>,
    feed: StatusFeed,
    ros2: Option<(Arc<LatestSlot<DecodedArrived>>, Ros2Loop)>,
}

impl NodeLoop {
    pub fn new(parts: NodeLoopParts) -> Self {
        let NodeLoopParts { node, clock, frames, events, outputs, queries, snapshots, feed, ros2 } =
            parts;
        Self { node, clock, frames, events, outputs, queries, snapshots, feed, ros2 }
    }

    /// Runs until a shutdown event; then the final snapshot and status.
    pub fn run(mut self) {
        loop {
            self.feed.beat();
            if let Some((_, ros2)) = &self.ros2 {
                self.node.set_shell_counters(ros2.counters());
            }
            self.apply(Input::Tick);
            let wait = self.node.next_deadline().saturating_sub(self.clock.now());
            match self.events.recv_timeout(wait) {
                Ok(Event::Shutdown) | Err(RecvTimeoutError::Disconnected) => break,
                Ok(event) => self.dispatch(event),
                Err(RecvTimeoutError::Timeout) => {}
            }
        }
        self.finish();
    }

    fn dispatch(&mut self, event: Event) {
        match event {
            Event::FrameReady => {
                let Some(arrived) = self.frames.take() else { return };
                let dropped_before = self.frames.take_dropped();
                let payload = arrived.payload.to_bytes();
                self.apply(Input::Frame {
                    payload: &payload,
                    arrived_at: arrived.at,
                    dropped_before,
                });
            }
            Event::DecodedFrameReady => {
                let Some(slot) = self.ros2.as_ref().map(|(slot, _)| slot.clone()) else { return };
                let Some(arrived) = slot.take() else { return };
                let dropped_before = slot.take_dropped();
                self.apply(Input::DecodedFrame {
                    frame: &arrived.frame,
                    arrived_at: arrived.at,
                    dropped_before,
                });
            }
            Event::PayloadOversized { bytes } => self.apply(Input::PayloadOversized { bytes }),
            Event::Query { seq, outcome, round_trip } => {
                self.apply(Input::QueryEnded { seq, outcome, round_trip })
            }
            Event::Goal(bytes) => self.apply(Input::Goal(&bytes)),
            Event::CloudToken { key, alive } => self.apply(Input::CloudToken { key, alive }),
            Event::SnapshotWritten(result) => self.apply(Input::SnapshotWritten(result)),
            Event::Shutdown => {}
        }
    }

    /// Hands `input` to the node and carries out what it asks for.
    fn apply(&mut self, input: Input<'_>) {
        for action in self.node.handle(input) {
            self.carry_out(action);
        }
        self.node.handle(Input::ActionsDone);
    }

    fn carry_out(&mut self, action: Action) {
        match action {
            Action::Publish { topic, payload } => {
                if let Some((_, ros2)) = &mut self.ros2 {
                    ros2.outputs.on_publish(topic, &payload, &self.node);
                }
                if let Err(e) = self.outputs.publisher(topic).put(payload).wait() {
                    self.node.handle(Input::PublishFailed { topic, error: e.to_string() });
                }
            }
            Action::SendKeyframeQuery { seq, payload } => self.queries.launch(seq, payload),
            Action::OfferSnapshot(snapshot) => {
                let accepted = self.snapshots.as_ref().is_some_and(|w| w.offer(*snapshot));
                self.node.handle(Input::SnapshotOffered { accepted });
            }
            Action::FinishSnapshots { last } => {
                if let Some(writer) = self.snapshots.take() {
                    writer.finish(last.map(|s| *s));
                    // The writer reported through the event channel; apply what is there.
                    while let Ok(event) = self.events.try_recv() {
                        if let Event::SnapshotWritten(result) = event {
                            self.node.handle(Input::SnapshotWritten(result));
                        }
                    }
                }
            }
            Action::ShareStatus(share) => self.feed.publish(Published {
                status: share.status,
                status_json: share.status_json.into(),
                hazards_json: share.hazards_json.into(),
            }),
        }
    }

    fn finish(mut self) {
        self.apply(Input::Shutdown);
        self.apply(Input::Finish);
        self.feed.stop();
        if let Some((_, ros2)) = self.ros2 {
            ros2.outputs.undeclare();
        }
        let Outputs { cmd_vel, costmap, hazards, status } = self.outputs;
        for publisher in [cmd_vel, costmap, hazards, status] {
            if let Err(e) = publisher.undeclare().wait() {
                debug!(error = %e, "cannot undeclare a publisher");
            }
        }
    }
}
