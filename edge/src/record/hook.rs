//! One-line recording hooks for loops that drive an [`EdgeCore`]: each call is a no-op
//! without a recorder, and with one it hands the recorder owned copies of the core's
//! inputs (in the order the core gets them) and outputs.

use std::path::{Path, PathBuf};

use lac_shared::{Goal, HazardReport, RgbdFrame};

use super::error::RecordError;
use super::events::{RecordSetup, RecorderConfig};
use super::recorder::{RecordSummary, Recorder};
use crate::core::replay_input::ReplayInput;
use crate::core::{EdgeCore, FrameOutput};
use crate::map::PriorMapFiles;

/// An optional recording of one core's run.
#[derive(Default)]
pub struct RecordHook {
    recorder: Option<Recorder>,
}

/// `path` for run 0; `<stem>_run<k>.<ext>` for run `k` of a multi-run command.
pub fn numbered_path(path: &Path, run: usize) -> PathBuf {
    if run == 0 {
        return path.to_path_buf();
    }
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("recording");
    let ext = path.extension().and_then(|s| s.to_str()).unwrap_or("mcap");
    path.with_file_name(format!("{stem}_run{run}.{ext}"))
}

impl RecordHook {
    /// No recording.
    pub fn off() -> Self {
        Self { recorder: None }
    }

    /// Records to `path` (when given) a core set up as `core` is now: its config and,
    /// if it already holds a map (installed or restored), that map as the initial map.
    pub fn start(
        path: Option<&Path>,
        core: &EdgeCore,
        config: RecorderConfig,
    ) -> Result<Self, RecordError> {
        let Some(path) = path else { return Ok(Self::off()) };
        let config_prior = core.config().map.obstacle.prior_map_yaml.as_deref();
        // A prior the recording cannot read is one the core cannot load either: the run goes
        // on (and says so) without it in the recording.
        let prior_map = config_prior.and_then(|yaml| match PriorMapFiles::read(yaml) {
            Ok(files) => Some(files),
            Err(e) => {
                tracing::warn!(error = %e, "the prior map is not carried in the recording");
                None
            }
        });
        let setup =
            RecordSetup { config: core.config().clone(), initial_map: core.snapshot(), prior_map };
        Ok(Self { recorder: Some(Recorder::create(path, setup, config)?) })
    }

    pub fn is_on(&self) -> bool {
        self.recorder.is_some()
    }

    /// The recorder, if recording.
    pub fn recorder(&mut self) -> Option<&mut Recorder> {
        self.recorder.as_mut()
    }

    /// After `core.on_frame(frame, t)` returns, whatever it returned, and before the next
    /// input: the writer then encodes the frame while the loop waits for the next one,
    /// not while the core works on this one.
    pub fn frame(&mut self, frame: &RgbdFrame, t: f64) {
        if let Some(r) = &mut self.recorder {
            r.input(ReplayInput::Frame { t, frame: Box::new(frame.clone()) });
        }
    }

    /// Before `core.on_report(report, t)`.
    pub fn report(&mut self, report: &HazardReport, t: f64) {
        if let Some(r) = &mut self.recorder {
            r.input(ReplayInput::Report { t, report: Box::new(report.clone()) });
        }
    }

    /// With `core.set_goal(goal)` at `t`.
    pub fn goal(&mut self, goal: Goal, t: f64) {
        if let Some(r) = &mut self.recorder {
            r.input(ReplayInput::Goal { t, goal });
        }
    }

    /// With `core.on_keyframe_failed(seq, t, reason)` (or `on_query_failed`).
    pub fn keyframe_failed(&mut self, seq: u64, t: f64, reason: &str) {
        if let Some(r) = &mut self.recorder {
            r.input(ReplayInput::KeyframeFailed { t, seq, reason: reason.to_owned() });
        }
    }

    /// After `on_frame` at `t` returned `output`: the output, and the map when due.
    pub fn after_frame(&mut self, core: &EdgeCore, t: f64, output: &FrameOutput) {
        if let Some(r) = &mut self.recorder {
            r.output(t, output.clone());
            if r.map_due(t) {
                r.force_map(core.map(), core.status(t), t);
            }
        }
    }

    /// Writes the final map and closes the file; `None` when not recording.
    pub fn finish(
        &mut self,
        core: &EdgeCore,
        t: f64,
    ) -> Result<Option<RecordSummary>, RecordError> {
        let Some(mut r) = self.recorder.take() else { return Ok(None) };
        r.force_map(core.map(), core.status(t), t);
        let summary = r.finish()?;
        if !summary.inputs_complete() {
            tracing::warn!(dropped = ?summary.dropped, path = %summary.path.display(),
                "recording dropped core inputs; its replay will not be exact");
        }
        Ok(Some(summary))
    }
}
