//! The render thread: turns world snapshots into wire RGB-D frames (with the ground-truth
//! label image) stamped with simulated time, and hands the encoded bytes to a sink (the
//! zenoh publisher in the shell). Rendering is CPU heavy and stays off the async runtime.

use std::sync::Arc;
use std::sync::mpsc::Receiver;
use std::thread::JoinHandle;

use tracing::warn;

use super::state::{Counters, SharedState};
use crate::render::Renderer;
use crate::robot::Robot;
use crate::world::World;

/// One frame to render: the world and robot at simulated time `stamp`.
#[derive(Debug, Clone)]
pub struct RenderJob {
    pub world: World,
    pub robot: Robot,
    pub seq: u64,
    pub stamp: f64,
}

/// Where encoded frames go.
pub type FrameSink = Box<dyn FnMut(Vec<u8>) -> Result<(), String> + Send>;

/// Renders one job into the encoded wire frame of robot `robot_id`.
pub fn render_frame(
    renderer: &Renderer,
    job: &RenderJob,
    robot_id: &str,
) -> Result<Vec<u8>, String> {
    let rendered = renderer.render_robot(&job.world, &job.robot, job.seq);
    let mut frame = rendered.to_rgbd(robot_id);
    frame.header.stamp = job.stamp;
    frame.header.seq = job.seq;
    frame.encode().map_err(|e| e.to_string())
}

/// Starts the render thread; it ends when the job sender is dropped.
pub fn spawn_renderer(
    renderer: Renderer,
    robot_id: String,
    jobs: Receiver<RenderJob>,
    mut sink: FrameSink,
    shared: Arc<SharedState>,
) -> std::io::Result<JoinHandle<()>> {
    std::thread::Builder::new().name("lac-sim-render".into()).spawn(move || {
        while let Ok(job) = jobs.recv() {
            let result = render_frame(&renderer, &job, &robot_id).and_then(&mut sink);
            match result {
                Ok(()) => Counters::bump(&shared.counters.frames_published),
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
