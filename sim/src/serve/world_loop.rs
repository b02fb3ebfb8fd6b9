//! The real-time loop around the world stepper: steps physics to the clock's simulated time,
//! applies the newest command and the hazard-zone warnings the render thread saw, offers
//! frames to the render thread at the camera rate (counting skipped ones when behind or
//! busy), and refreshes the shared snapshot (recording the run events it shows).

use std::sync::Arc;
use std::sync::mpsc::{Receiver, SyncSender, TrySendError};
use std::time::{Duration, Instant};

use tracing::info;

use lac_shared::VelocityCommand;

use super::frames::{RenderJob, SeenWarnings};
use super::snapshot::CoreSnapshot;
use super::state::{SharedState, lock};
use crate::stepper::WorldStepper;

/// Longest sleep between iterations (commands, pause and shutdown are seen this quickly).
const MAX_SLEEP: Duration = Duration::from_millis(20);
/// Most physics steps per iteration, so a stalled loop catches up in bounded bites.
const MAX_STEPS_PER_ITERATION: usize = 500;
const TIME_EPS: f64 = 1e-9;

/// The parts the loop owns.
pub struct WorldLoop {
    pub stepper: WorldStepper,
    pub shared: Arc<SharedState>,
    pub commands: Receiver<VelocityCommand>,
    pub render: SyncSender<RenderJob>,
    /// Warnings of hazard zones the rendered frames showed: a zone counts as entered only
    /// after its warning was seen, as in the experiment.
    pub warnings: Receiver<SeenWarnings>,
    pub camera_rate_hz: f64,
    /// Called once when the run finishes (goal, collision, hazard zone or time limit).
    pub on_finish: Option<Box<dyn FnOnce() + Send>>,
}

/// Frame times due at simulated time `now`, from the next due time `next` and the period:
/// (frames to skip, next due time after this frame), or `None` when none is due.
pub fn frame_due(now: f64, next: f64, period: f64) -> Option<(u64, f64)> {
    if now + TIME_EPS < next {
        return None;
    }
    let late = ((now - next) / period + TIME_EPS).floor().max(0.0) as u64;
    Some((late, next + (late + 1) as f64 * period))
}

impl WorldLoop {
    /// Runs until shutdown is requested or the render thread goes away.
    pub fn run(mut self) {
        let period = 1.0 / self.camera_rate_hz;
        let dt = self.stepper.settings().physics_dt_s;
        let (mut next_frame, mut seq) = (0.0f64, 0u64);
        let mut finished_reported = false;
        while !self.shared.is_shutting_down() {
            let now = Instant::now();
            let clock = *lock(&self.shared.clock);
            if let Some(cmd) = self.commands.try_iter().last() {
                let t = self.stepper.time();
                self.stepper.apply_command(cmd, t);
            }
            for seen in self.warnings.try_iter() {
                self.stepper.note_warnings_seen(&seen.zones, seen.stamp);
            }
            if !clock.is_paused() {
                self.stepper.advance_to(clock.sim_at(now), MAX_STEPS_PER_ITERATION);
                if let Some((late, next)) = frame_due(self.stepper.time(), next_frame, period) {
                    next_frame = next;
                    let mut skipped = late;
                    let job = RenderJob {
                        world: self.stepper.world().clone(),
                        robot: self.stepper.robot().clone(),
                        seq,
                        stamp: self.stepper.time(),
                    };
                    match self.render.try_send(job) {
                        Ok(()) => seq += 1,
                        Err(TrySendError::Full(_)) => skipped += 1,
                        Err(TrySendError::Disconnected(_)) => break,
                    }
                    self.shared
                        .counters
                        .frames_skipped
                        .fetch_add(skipped, std::sync::atomic::Ordering::Relaxed);
                }
            }
            let snapshot = CoreSnapshot::of(&self.stepper);
            {
                let mut core = lock(&self.shared.core);
                self.shared.recording.run_events(&core, &snapshot);
                *core = snapshot;
            }
            if self.stepper.finished() && !finished_reported {
                finished_reported = true;
                let s = CoreSnapshot::of(&self.stepper);
                info!(
                    sim_time_s = s.sim_time_s,
                    goal_reached = s.goal_reached,
                    collisions = s.collisions.len(),
                    hazard_zone = s.entered_hazard_zone.as_ref().map(|e| e.zone.as_str()),
                    timed_out = s.timed_out,
                    "run finished"
                );
                if let Some(f) = self.on_finish.take() {
                    f();
                }
            }
            let next_t = (self.stepper.time() + dt).min(next_frame);
            let wake = clock.wall_at(next_t).map_or(now + MAX_SLEEP, |w| w.min(now + MAX_SLEEP));
            let pause = wake.saturating_duration_since(Instant::now());
            if !pause.is_zero() {
                std::thread::sleep(pause);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::frame_due;

    #[test]
    fn frames_are_scheduled_on_the_grid_and_late_ones_skipped() {
        assert_eq!(frame_due(0.05, 0.1, 0.1), None);
        assert_eq!(frame_due(0.1, 0.1, 0.1), Some((0, 0.2)));
        let (late, next) = frame_due(0.35, 0.1, 0.1).unwrap();
        assert_eq!(late, 2);
        assert!((next - 0.4).abs() < 1e-12);
    }
}
