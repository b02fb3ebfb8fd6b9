//! `lac-sim render`: steps a scenario to a time with the robot on a route (or at a given
//! pose) and writes the camera frame as PNGs and JSON.

use anyhow::{Context, bail};
use lac_sim::render::write_frame;
use lac_sim::{CameraConfig, Pose2, Renderer, Robot, Scenario};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// Scenario file, or the name of a built-in scenario.
    #[arg(long)]
    scenario: String,
    /// Simulated time of the frame (seconds).
    #[arg(long, default_value_t = 0.0)]
    time: f64,
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
    /// Route whose straight line the robot drives until `time` (default: the first).
    #[arg(long)]
    route: Option<String>,
    /// Speed along the route (m/s).
    #[arg(long, default_value_t = 0.5)]
    speed: f64,
    /// Keep the robot at x,y,yaw_deg instead of driving the route.
    #[arg(long, value_parser = super::parse_pose, allow_hyphen_values = true)]
    pose: Option<Pose2>,
    /// Render from a base at x,y,yaw_deg while the robot (which triggers events) stays on
    /// its route or `--pose`.
    #[arg(long, value_parser = super::parse_pose, allow_hyphen_values = true)]
    view: Option<Pose2>,
    #[arg(long, default_value_t = 320)]
    width: u32,
    #[arg(long, default_value_t = 240)]
    height: u32,
    /// Horizontal field of view (degrees).
    #[arg(long, default_value_t = 70.0)]
    hfov: f64,
    /// Depth noise standard deviation (metres).
    #[arg(long, default_value_t = 0.0)]
    noise: f64,
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

pub fn run(a: RenderArgs) -> anyhow::Result<()> {
    if !(a.time.is_finite() && a.time >= 0.0) {
        bail!("--time must be a non-negative number");
    }
    if !(a.speed.is_finite() && a.speed >= 0.0) {
        bail!("--speed must be a non-negative number");
    }
    let scenario = Scenario::load_or_builtin(&a.scenario)?;
    let route = match &a.route {
        Some(name) => scenario
            .route(name)
            .with_context(|| format!("scenario {} has no route {name:?}", scenario.name))?,
        None => &scenario.routes[0],
    };
    let camera = CameraConfig {
        width: a.width,
        height: a.height,
        hfov_deg: a.hfov,
        noise_std_m: a.noise,
        seed: a.seed,
        ..CameraConfig::default()
    };
    let renderer = Renderer::new(camera)?;
    let mut world = scenario.world.clone();
    let dt = 0.02;
    let pose_at = |t: f64| a.pose.unwrap_or_else(|| route.straight_line_pose(t, a.speed));
    while world.time() < a.time {
        let step = (a.time - world.time()).min(dt);
        let pose = pose_at(world.time() + step);
        for e in world.step(step, pose) {
            tracing::info!(event = %e.name, time = e.time, "event fired");
        }
    }
    let robot = Robot::new(scenario.robot, a.view.unwrap_or_else(|| pose_at(a.time)));
    let frame = renderer.render_robot(&world, &robot, 0);
    let files = write_frame(&frame, &a.out)?;
    let p = robot.pose();
    println!(
        "{} at t={:.2}s, camera base at ({:.2}, {:.2}, {:.1} deg), {}x{}",
        scenario.name,
        world.time(),
        p.x,
        p.y,
        p.yaw.to_degrees(),
        frame.width,
        frame.height
    );
    for ann in &frame.annotations {
        println!(
            "  #{:<3} {:<28} {:>6} px  nearest {}",
            ann.instance_id,
            ann.label,
            ann.pixel_count,
            ann.min_depth_m.map_or("-".to_string(), |d| format!("{d:.2} m"))
        );
    }
    for f in files {
        println!("wrote {}", f.display());
    }
    Ok(())
}
