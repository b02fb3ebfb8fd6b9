//! The render thread: turns world snapshots into wire RGB-D frames (with the ground-truth
//! label image) stamped with simulated time, and hands the encoded bytes to a sink (the
//! zenoh publisher in the shell). It also tells the world loop which hazard zones'
//! warnings each frame showed, so they are armed as in the experiment. Rendering is CPU
//! heavy and stays off the async runtime. Published frames go to the recording, if any.

use std::sync::Arc;
use std::sync::mpsc::{Receiver, Sender};
use std::thread::JoinHandle;

use tracing::warn;

use lac_shared::RgbdFrame;

use super::state::{Counters, SharedState};
use crate::render::Renderer;
use crate::robot::Robot;
use crate::scenario::HazardZone;
use crate::stepper::warnings_in_view;
use crate::world::World;

/// One frame to render: the world and robot at simulated time `stamp`.
#[derive(Debug, Clone)]
pub struct RenderJob {
    pub world: World,
    pub robot: Robot,
    pub seq: u64,
    pub stamp: f64,
}

/// Hazard zones (indices in the scenario) whose warning the frame stamped `stamp` showed.
#[derive(Debug, Clone, PartialEq)]
pub struct SeenWarnings {
    pub zones: Vec<usize>,
    pub stamp: f64,
}

/// One rendered job: the frame, its encoded wire bytes and the warnings it showed.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderedJob {
    pub frame: RgbdFrame,
    pub bytes: Vec<u8>,
    pub warnings: SeenWarnings,
}

/// Where encoded frames go.
pub type FrameSink = Box<dyn FnMut(Vec<u8>) -> Result<(), String> + Send>;

/// What the render thread needs besides its jobs.
pub struct RenderSetup {
    pub renderer: Renderer,
    pub robot_id: String,
    /// The scenario's hazard zones.
    pub zones: Vec<HazardZone>,
    /// Where the warnings seen go (the world loop); nothing is sent for frames that
    /// showed none.
    pub warnings: Sender<SeenWarnings>,
}

/// Renders one job into the encoded wire frame of robot `robot_id`, with the warnings of
/// `zones` it shows.
pub fn render_frame(
    renderer: &Renderer,
    job: &RenderJob,
    robot_id: &str,
    zones: &[HazardZone],
) -> Result<RenderedJob, String> {
    let rendered = renderer.render_robot(&job.world, &job.robot, job.seq);
    let warnings =
        SeenWarnings { zones: warnings_in_view(zones, &job.world, &rendered), stamp: job.stamp };
    let mut frame = rendered.to_rgbd(robot_id);
    frame.header.stamp = job.stamp;
    frame.header.seq = job.seq;
    let bytes = frame.encode().map_err(|e| e.to_string())?;
    Ok(RenderedJob { frame, bytes, warnings })
}

/// Starts the render thread; it ends when the job sender is dropped.
pub fn spawn_renderer(
    setup: RenderSetup,
    jobs: Receiver<RenderJob>,
    mut sink: FrameSink,
    shared: Arc<SharedState>,
) -> std::io::Result<JoinHandle<()>> {
    let RenderSetup { renderer, robot_id, zones, warnings } = setup;
    std::thread::Builder::new().name("lac-sim-render".into()).spawn(move || {
        while let Ok(job) = jobs.recv() {
            let result = render_frame(&renderer, &job, &robot_id, &zones).and_then(|r| {
                // The camera saw the warning whether or not the frame gets published; a
                // closed channel means the world loop has stopped.
                if !r.warnings.zones.is_empty() {
                    let _ = warnings.send(r.warnings);
                }
                sink(r.bytes)?;
                Ok(r.frame)
            });
            match result {
                Ok(frame) => {
                    Counters::bump(&shared.counters.frames_published);
                    shared.recording.frame(frame, job.robot.pose());
                }
                Err(e) => {
                    Counters::bump(&shared.counters.frames_failed);
                    if let Some(suppressed) = shared.warn_allowed("frame_publish") {
                        warn!(seq = job.seq, suppressed, error = %e, "frame not published");
                    }
                }
            }
        }
    })
}
