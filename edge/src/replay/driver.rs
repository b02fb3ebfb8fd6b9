//! Runs the edge core over a recording's inputs in their order: frames through
//! `on_frame`, keyframes answered by a [`KeyframeAnswers`] (recorded reports, a cloud)
//! at the time each answer gives, goals and recorded reports/failures as the recording
//! gives them; every core input and output goes to a [`RecordHook`] as it happens.
//! Optionally paced at a multiple of real time.

use std::time::{Duration, Instant};

use lac_shared::Goal;

use super::ReplayInput;
use super::answers::KeyframeAnswers;
use super::reports::Answer;
use crate::core::EdgeCore;
use crate::record::RecordHook;

/// How to drive the core.
#[derive(Default)]
pub struct DriveOptions<'a> {
    /// Multiple of real time (1 = as recorded); 0 = as fast as possible.
    pub rate: f64,
    /// What answers the core's keyframes; `None` uses the recording's own reports and
    /// failures (if any).
    pub answers: Option<&'a mut dyn KeyframeAnswers>,
    /// A goal set before the first input (recorded at that input's time).
    pub goal: Option<Goal>,
    /// Where the replayed core's inputs and outputs are recorded (off by default).
    pub record: Option<&'a mut RecordHook>,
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
    /// Answers held and never asked for (recorded reports left over).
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
    options: DriveOptions<'_>,
) -> (DriveStats, Option<E>)
where
    I: IntoIterator<Item = Result<ReplayInput, E>>,
{
    let started = Instant::now();
    let mut stats = DriveStats::default();
    let mut pending: Vec<(u64, Answer)> = Vec::new();
    let mut answer_index = 0u64;
    let DriveOptions { rate, mut answers, mut goal, record } = options;
    let mut no_record = RecordHook::off();
    let rec = record.unwrap_or(&mut no_record);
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
        if let Some(goal) = goal.take() {
            rec.goal(goal, t);
            core.set_goal(goal);
        }
        apply_due(core, rec, &mut pending, Some(t), &mut stats);
        if rate > 0.0 {
            let (t0, wall0) = *pace.get_or_insert((t, Instant::now()));
            let due = Duration::from_secs_f64(((t - t0) / rate).max(0.0));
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
                rec.frame(&frame, t);
                match result {
                    Ok(out) => {
                        rec.after_frame(core, t, &out);
                        if let Some(request) = &out.keyframe {
                            stats.keyframes_sent += 1;
                            if let Some(answers) = answers.as_deref_mut() {
                                let answer = answers.answer(request, t, &robot_id);
                                pending.push((answer_index, answer));
                                answer_index += 1;
                                // Ties in time keep the order the keyframes were sent.
                                pending.sort_by(|a, b| {
                                    a.1.at().total_cmp(&b.1.at()).then(a.0.cmp(&b.0))
                                });
                                apply_due(core, rec, &mut pending, Some(t), &mut stats);
                            }
                        }
                    }
                    Err(_) => stats.frames_rejected += 1,
                }
            }
            ReplayInput::Goal { t, goal } => {
                rec.goal(goal, t);
                core.set_goal(goal);
            }
            ReplayInput::Report { t, report } => {
                if answers.is_some() {
                    stats.recording_reports_ignored += 1;
                } else {
                    apply(core, rec, Answer::Report { at: t, report }, &mut stats);
                }
            }
            ReplayInput::KeyframeFailed { t, seq, reason } => {
                if answers.is_some() {
                    stats.recording_reports_ignored += 1;
                } else {
                    rec.keyframe_failed(seq, t, &reason);
                    core.on_keyframe_failed(seq, t, &reason);
                    stats.keyframes_failed += 1;
                }
            }
        }
    }
    stats.pending_at_end = pending.len();
    stats.reports_unused = answers.as_deref().map_or(0, |a| a.unused());
    stats.wall = started.elapsed();
    (stats, error)
}

fn apply_due(
    core: &mut EdgeCore,
    rec: &mut RecordHook,
    pending: &mut Vec<(u64, Answer)>,
    until: Option<f64>,
    stats: &mut DriveStats,
) {
    while let Some((_, first)) = pending.first() {
        if until.is_some_and(|t| first.at() > t) {
            break;
        }
        let (_, answer) = pending.remove(0);
        apply(core, rec, answer, stats);
    }
}

fn apply(core: &mut EdgeCore, rec: &mut RecordHook, answer: Answer, stats: &mut DriveStats) {
    match answer {
        Answer::Report { at, report } => {
            let seq = report.keyframe_seq;
            rec.report(&report, at);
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
                rec.keyframe_failed(seq, at, &reason);
                core.on_keyframe_failed(seq, at, &reason);
            }
            stats.keyframes_failed += 1;
        }
    }
}
