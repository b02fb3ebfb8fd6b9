//! `lac-sim render-bench`: renders frames along a route (halting where the straight line
//! would collide) and prints time statistics per resolution.

use anyhow::{Context, bail};
use lac_sim::collision::first_contact;
use lac_sim::{CameraConfig, PlanarPose, Renderer, Robot, Scenario};
use std::time::Instant;

#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// Scenario file, or the name of a built-in scenario.
    #[arg(long, default_value = "seated_chair")]
    scenario: String,
    /// Route to drive (default: the first).
    #[arg(long)]
    route: Option<String>,
    /// Frames per resolution.
    #[arg(long, default_value_t = 100)]
    frames: usize,
    /// Resolutions as WIDTHxHEIGHT.
    #[arg(long, value_delimiter = ',', default_value = "320x240,640x480")]
    resolutions: Vec<String>,
    /// Rayon threads (0 = rayon's default).
    #[arg(long, default_value_t = 0)]
    threads: usize,
}

pub fn run(a: BenchArgs) -> anyhow::Result<()> {
    if a.frames == 0 {
        bail!("--frames must be at least 1");
    }
    if a.threads > 0 {
        rayon::ThreadPoolBuilder::new().num_threads(a.threads).build_global()?;
    }
    let scenario = Scenario::load_or_builtin(&a.scenario)?;
    let route = match &a.route {
        Some(n) => scenario.route(n).with_context(|| format!("no route {n:?}"))?,
        None => &scenario.routes[0],
    };
    println!(
        "scenario {} route {} ({} objects), {} frames per resolution, {} threads",
        scenario.name,
        route.name,
        scenario.world.objects().len(),
        a.frames,
        rayon::current_num_threads()
    );
    for res in &a.resolutions {
        let (w, h) = res
            .split_once('x')
            .and_then(|(w, h)| Some((w.parse().ok()?, h.parse().ok()?)))
            .with_context(|| format!("bad resolution {res:?}, expected WIDTHxHEIGHT"))?;
        let renderer =
            Renderer::new(CameraConfig { width: w, height: h, ..CameraConfig::default() })?;
        let mut world = scenario.world.clone();
        let speed = route.length() / (a.frames as f64 * 0.1);
        let mut times = Vec::with_capacity(a.frames);
        let mut pose = route.start;
        for i in 0..a.frames {
            // Drive the straight line, halting (and looking on) where it would collide.
            let next = route.straight_line_pose(world.time() + 0.1, speed);
            let (r, h) = (scenario.robot.radius, scenario.robot.height);
            if first_contact(&world, next.position(), r, h).is_none() {
                pose = next;
            }
            world.step(0.1, pose);
            let robot = Robot::new(scenario.robot, pose);
            let t0 = Instant::now();
            let frame = renderer.render_robot(&world, &robot, i as u64);
            times.push(t0.elapsed().as_secs_f64() * 1e3);
            std::hint::black_box(&frame);
        }
        times.sort_by(f64::total_cmp);
        let mean = times.iter().sum::<f64>() / times.len() as f64;
        let pct = |q: f64| times[((times.len() - 1) as f64 * q).round() as usize];
        println!(
            "{w}x{h}: mean {mean:.2} ms, median {:.2} ms, p95 {:.2} ms, max {:.2} ms",
            pct(0.5),
            pct(0.95),
            times[times.len() - 1]
        );
    }
    Ok(())
}
