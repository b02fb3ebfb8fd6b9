//! Runs the edge core over a recording's inputs in their order: frames through
//! `on_frame`, keyframes answered from recorded reports (see [`super::reports`]) after
//! their recorded latency, goals and recorded reports/failures as the recording gives
//! them. Optionally paced at a multiple of real time.

use std::time::{Duration, Instant};

use lac_shared::Goal;

use super::ReplayInput;
use super::reports::{Answer, ReportSchedule};
use crate::core::EdgeCore;

/// How to drive the core.
#[derive(Debug, Clone, Default)]
pub struct DriveOptions {
    /// Multiple of real time (1 = as recorded); 0 = as fast as possible.
    pub rate: f64,
    /// Recorded reports answering the core's keyframes; `None` uses the recording's own
    /// reports and failures (if any).
    pub reports: Option<ReportSchedule>,
    /// A goal set before the first frame.
    pub goal: Option<Goal>,
}

/// What driving produced, besides the core's state.
#[derive(Debug, Clone, Default)]
pub struct DriveStats {
    pub frames_read: u64,
    pub frames_rejected: u64,
    /// Base positions (m) of the frames, in order.
    pub trajectory: Vec<(f64, f64)>,
    /// Wall milliseconds of each `on_frame`.
    pub frame_ms: Vec<f64>,
    pub first_t: Option<f64>,
    pub last_t: Option<f64>,
    pub keyframes_sent: u64,
    pub reports_applied: u64,
    pub reports_rejected: u64,
    pub keyframes_failed: u64,
    /// Answers scheduled after the last input.
    pub pending_at_end: usize,
    /// Recorded outcomes never asked for.
    pub reports_unused: usize,
    /// Reports or failures in the recording ignored because `--reports` replaced them.
    pub recording_reports_ignored: u64,
    pub wall: Duration,
}

/// Drives `core` over `inputs` until they end or one fails; the error (if any) comes
/// back beside the statistics of everything before it.
pub fn drive<I, E>(
    core: &mut EdgeCore,
    inputs: I,
    mut options: DriveOptions,
) -> (DriveStats, Option<E>)
where
    I: IntoIterator<Item = Result<ReplayInput, E>>,
{
    let started = Instant::now();
    let mut stats = DriveStats::default();
    let mut pending: Vec<(u64, Answer)> = Vec::new();
    let mut answer_index = 0u64;
    if let Some(goal) = options.goal {
        core.set_goal(goal);
    }
    let robot_id = core.config().robot_id.clone();
    let mut pace: Option<(f64, Instant)> = None;
    let mut error = None;
    for input in inputs {
        let input = match input {
            Ok(i) => i,
            Err(e) => {
                error = Some(e);
                break;
            }
        };
        let t = input.time();
        apply_due(core, &mut pending, Some(t), &mut stats);
        if options.rate > 0.0 {
            let (t0, wall0) = *pace.get_or_insert((t, Instant::now()));
            let due = Duration::from_secs_f64(((t - t0) / options.rate).max(0.0));
            if let Some(wait) = due.checked_sub(wall0.elapsed()) {
                std::thread::sleep(wait);
            }
        }
        match input {
            ReplayInput::Frame { t, frame } => {
                stats.frames_read += 1;
                stats.first_t.get_or_insert(t);
                stats.last_t = Some(t);
                let p = frame.header.base_in_world.translation;
                stats.trajectory.push((p[0], p[1]));
                let start = Instant::now();
                let result = core.on_frame(&frame, t);
                stats.frame_ms.push(start.elapsed().as_secs_f64() * 1e3);
                match result {
                    Ok(out) => {
                        if let Some(request) = out.keyframe {
                            stats.keyframes_sent += 1;
                            if let Some(schedule) = options.reports.as_mut() {
                                let answer =
                                    schedule.answer(request.seq, request.stamp, t, &robot_id);
                                pending.push((answer_index, answer));
                                answer_index += 1;
                                // Ties in time keep the order the keyframes were sent.
                                pending.sort_by(|a, b| {
                                    a.1.at().total_cmp(&b.1.at()).then(a.0.cmp(&b.0))
                                });
                                apply_due(core, &mut pending, Some(t), &mut stats);
                            }
                        }
                    }
                    Err(_) => stats.frames_rejected += 1,
                }
            }
            ReplayInput::Goal { goal, .. } => core.set_goal(goal),
            ReplayInput::Report { t, report } => {
                if options.reports.is_some() {
                    stats.recording_reports_ignored += 1;
                } else {
                    apply(core, Answer::Report { at: t, report }, &mut stats);
                }
            }
            ReplayInput::KeyframeFailed { t, seq, reason } => {
                if options.reports.is_some() {
                    stats.recording_reports_ignored += 1;
                } else {
                    core.on_keyframe_failed(seq, t, &reason);
                    stats.keyframes_failed += 1;
                }
            }
        }
    }
    stats.pending_at_end = pending.len();
    stats.reports_unused = options.reports.as_ref().map_or(0, ReportSchedule::remaining);
    stats.wall = started.elapsed();
    (stats, error)
}

fn apply_due(
    core: &mut EdgeCore,
    pending: &mut Vec<(u64, Answer)>,
    until: Option<f64>,
    stats: &mut DriveStats,
) {
    while let Some((_, first)) = pending.first() {
        if until.is_some_and(|t| first.at() > t) {
            break;
        }
        let (_, answer) = pending.remove(0);
        apply(core, answer, stats);
    }
}

fn apply(core: &mut EdgeCore, answer: Answer, stats: &mut DriveStats) {
    match answer {
        Answer::Report { at, report } => {
            let seq = report.keyframe_seq;
            match core.on_report(*report, at) {
                Ok(()) => stats.reports_applied += 1,
                Err(e) => {
                    stats.reports_rejected += 1;
                    tracing::warn!(seq, error = %e, "recorded report rejected");
                }
            }
        }
        Answer::Failed { at, reason } => {
            // The failure ends the query the core is waiting for.
            if let Some(seq) = core.query_in_flight() {
                core.on_keyframe_failed(seq, at, &reason);
            }
            stats.keyframes_failed += 1;
        }
    }
}
