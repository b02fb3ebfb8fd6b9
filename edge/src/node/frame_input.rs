//! The node's frame path: payload checks (size, decoding, robot id, stamp order), robot
//! time anchoring, the core's frame step, and the outputs and timings of one frame.

use std::time::Duration;

use lac_shared::RgbdFrame;
use tracing::{debug, warn};

use super::action::{Action, Topic};
use super::edge_node::{EdgeNode, FrameTiming, ms};
use crate::core::{Counter, FrameOutput, QueryFailure};

impl EdgeNode {
    fn reject_frame(&mut self, counter: Counter, reason: &str, bytes: usize) {
        self.core.count(counter);
        if let Some(suppressed) = self.warn_limit.allow(counter.name(), self.clock.now()) {
            warn!(
                counter = counter.name(),
                bytes,
                suppressed,
                error = reason,
                "rgbd payload rejected"
            );
        }
    }

    /// An rgbd payload over the payload limit, turned away where it arrived.
    pub(super) fn on_oversized(&mut self, bytes: usize) {
        self.core.count(Counter::PayloadsOversized);
        self.core.count(Counter::FramesRejected);
        let limit = self.config.limits.max_payload_bytes;
        let kind = Counter::PayloadsOversized.name();
        if let Some(suppressed) = self.warn_limit.allow(kind, self.clock.now()) {
            warn!(bytes, limit, suppressed, "rgbd payload rejected: larger than the payload limit");
        }
    }

    pub(super) fn on_frame(
        &mut self,
        payload: &[u8],
        arrived: Duration,
        actions: &mut Vec<Action>,
    ) {
        let started = self.clock.now();
        let frame = match RgbdFrame::decode(payload, &self.config.limits) {
            Ok(frame) => frame,
            Err(e) => {
                return self.reject_frame(Counter::FramesRejected, &e.to_string(), payload.len());
            }
        };
        self.on_decoded_frame(&frame, payload.len(), arrived, started, actions);
    }

    /// A decoded frame (`payload_len` bytes on the wire, 0 when it came decoded): robot
    /// id and stamp checks, then the core's step.
    pub(super) fn on_decoded_frame(
        &mut self,
        frame: &RgbdFrame,
        payload_len: usize,
        arrived: Duration,
        started: Duration,
        actions: &mut Vec<Action>,
    ) {
        let robot_id = &self.core.config().robot_id;
        if frame.header.robot_id != *robot_id {
            let reason =
                format!("frame of robot `{}` on the key of `{robot_id}`", frame.header.robot_id);
            return self.reject_frame(Counter::FramesRejected, &reason, payload_len);
        }
        let stamp = frame.header.stamp;
        if let Some(last) = self.robot_clock.last_stamp().filter(|&last| stamp <= last) {
            let reason = format!("stamp {stamp} is not after the last frame's {last}");
            return self.reject_frame(Counter::FramesOutOfOrder, &reason, payload_len);
        }
        let decoded = self.clock.now();
        self.robot_clock.anchor(stamp, arrived);
        // The core runs on robot time: `now` is the frame's own stamp.
        let result = self.core.on_frame(frame, stamp);
        self.record.frame(frame, stamp);
        let Ok(output) = result else {
            // The core counted and logged it.
            return;
        };
        self.record.after_frame(&self.core, stamp, &output);
        let processed = self.clock.now();
        self.io_ms.insert("queue".into(), ms(started.saturating_sub(arrived)));
        self.io_ms.insert("decode".into(), ms(decoded.saturating_sub(started)));
        self.frame_actions(&output, stamp, actions);
        self.last_plan = output.plan;
        self.sending = Some(FrameTiming { arrived, processed });
    }

    fn frame_actions(&mut self, output: &FrameOutput, stamp: f64, actions: &mut Vec<Action>) {
        // The command first: it is what the robot waits for.
        match output.cmd.encode() {
            Ok(payload) => actions.push(Action::Publish { topic: Topic::CmdVel, payload }),
            Err(e) => warn!(error = %e, "cannot encode the velocity command"),
        }
        if let Some(costmap) = &output.costmap {
            match costmap.encode() {
                Ok(payload) => actions.push(Action::Publish { topic: Topic::Costmap, payload }),
                Err(e) => warn!(error = %e, "cannot encode the cost map"),
            }
        }
        if let Some(keyframe) = &output.keyframe {
            match keyframe.encode() {
                Ok(payload) => {
                    debug!(seq = keyframe.seq, bytes = payload.len(), "keyframe query sent");
                    actions.push(Action::SendKeyframeQuery { seq: keyframe.seq, payload });
                }
                Err(e) => {
                    let failure =
                        QueryFailure::EncodeFailed(format!("cannot encode the keyframe: {e}"));
                    self.fail_query(keyframe.seq, stamp, failure);
                }
            }
        }
    }

    /// The shell sent the last frame's outputs: publish time and frame-to-command latency.
    pub(super) fn on_actions_done(&mut self) {
        let Some(timing) = self.sending.take() else { return };
        let published = self.clock.now();
        let latency = ms(published.saturating_sub(timing.arrived));
        self.io_ms.insert("publish".into(), ms(published.saturating_sub(timing.processed)));
        self.io_ms.insert("frame_to_cmd".into(), latency);
        self.window.frames += 1;
        self.window.latency_ms_sum += latency;
        self.window.latency_ms_max = self.window.latency_ms_max.max(latency);
    }
}
