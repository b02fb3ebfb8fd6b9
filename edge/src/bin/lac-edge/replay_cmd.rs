//! `lac-edge replay`: runs the edge core offline over a recorded RGB-D run (a TUM RGB-D
//! folder, a rosbag2 MCAP or a LaC recording) in time-stamp order, with hazards from
//! recorded reports, a running cloud or an OpenAI-compatible backend, and writes the final map layers, a bird's-eye PNG, a LaC recording
//! of the replayed core (`replay.mcap`) and a summary JSON into `--out`.

mod answer_source;
mod cloud;
mod inputs;
mod live_answers;
mod openai;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{Context, bail};
use clap::Args;
use lac_edge::core::EdgeCore;
use lac_edge::monotonic::MonotonicClock;
use lac_edge::record::{Backpressure, RecordHook, RecorderConfig};
use lac_edge::replay::driver::{DriveOptions, DriveStats, drive};
use lac_edge::replay::outputs::summary::{HazardSummary, MapInfo, ReportCounts};
use lac_edge::replay::outputs::{
    FrameTimings, ReplaySummary, hazard_regions, write_birdseye, write_layers,
};
use lac_edge::replay::tum_frames::TUM_DEFAULT_INTRINSICS;
use lac_edge::ros2::inbound::{AssemblerConfig, PoseSource};
use lac_shared::Goal;

use crate::run::config::{Overrides, RunConfig};
use crate::run::segmenter;
use answer_source::{AnswerChoice, AnswerSource};
use inputs::InputKind;
use openai::OpenAiOptions;

#[derive(Debug, Clone, Args)]
pub struct ReplayArgs {
    /// Recording: a TUM RGB-D folder, a rosbag2 MCAP file or a LaC recording (MCAP).
    #[arg(long)]
    pub input: PathBuf,
    /// The `lac-edge run` configuration (TOML): robot id, `[edge]`, segmenter, goal.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Output folder (created).
    #[arg(long)]
    pub out: PathBuf,
    /// Multiple of real time to replay at (1 = as recorded); 0 or absent = as fast as possible.
    #[arg(long, default_value_t = 0.0)]
    pub rate: f64,
    /// Recorded hazard reports (JSON lines: the cloud's report log or bare reports)
    /// answering the keyframes the core sends.
    #[arg(long, conflicts_with_all = ["cloud", "base_url"])]
    pub reports: Option<PathBuf>,
    /// Ask a running `lac-cloud` over zenoh (see `--connect`), as the live edge does.
    #[arg(long, conflicts_with = "base_url")]
    pub cloud: bool,
    /// zenoh endpoint to connect to with `--cloud`, e.g. `tcp/10.0.0.2:7447` (repeatable;
    /// replaces the configuration's `[zenoh] connect`).
    #[arg(long, requires = "cloud")]
    pub connect: Vec<String>,
    /// Ask an OpenAI-compatible endpoint directly with the cloud's `openai` backend,
    /// e.g. `http://localhost:8000/v1`.
    #[arg(long)]
    pub base_url: Option<String>,
    /// `--base-url`: the model of both VLM stages (default: the cloud's defaults).
    #[arg(long, requires = "base_url")]
    pub model: Option<String>,
    /// `--base-url`: environment variable holding the API key (none needed if unset).
    #[arg(long, default_value = "OPENAI_API_KEY")]
    pub api_key_env: String,
    /// `--base-url`: limit for one VLM request, seconds.
    #[arg(long, default_value_t = 60.0)]
    pub vlm_timeout: f64,
    /// Segmenter backend(s), replacing the configuration's `segmenter`.
    #[arg(long)]
    pub segmenter: Option<String>,
    /// Robot id (replaces `robot_id`).
    #[arg(long)]
    pub robot_id: Option<String>,
    /// rosbag2: colour topic (sensor_msgs/Image or CompressedImage).
    #[arg(long, default_value = lac_edge::ros2::inbound::config::DEFAULT_COLOR_TOPIC)]
    pub color_topic: String,
    /// rosbag2: depth topic aligned to colour (16UC1 mm or 32FC1 m).
    #[arg(long, default_value = lac_edge::ros2::inbound::config::DEFAULT_DEPTH_TOPIC)]
    pub depth_topic: String,
    /// rosbag2: camera info topic of the colour camera.
    #[arg(long, default_value = lac_edge::ros2::inbound::config::DEFAULT_CAMERA_INFO_TOPIC)]
    pub camera_info_topic: String,
    #[arg(long, default_value = lac_edge::ros2::inbound::config::DEFAULT_TF_TOPIC)]
    pub tf_topic: String,
    #[arg(long, default_value = lac_edge::ros2::inbound::config::DEFAULT_TF_STATIC_TOPIC)]
    pub tf_static_topic: String,
    /// rosbag2: odometry topic, used with `--pose-source odom`.
    #[arg(long, default_value = lac_edge::ros2::inbound::config::DEFAULT_ODOMETRY_TOPIC)]
    pub odom_topic: String,
    /// rosbag2: where the pose comes from: `tf` or `odom`.
    #[arg(long, default_value = "tf")]
    pub pose_source: String,
    /// rosbag2, TF: the world frame (`map` or `odom`).
    #[arg(long, default_value = "map")]
    pub world_frame: String,
    /// rosbag2, TF: the robot's base frame.
    #[arg(long, default_value = "base_link")]
    pub base_frame: String,
    /// rosbag2, TF: the camera's optical frame (default: the colour image's frame_id).
    #[arg(long)]
    pub camera_frame: Option<String>,
    /// rosbag2, odometry: the camera optical frame on the base, `x,y,z,qw,qx,qy,qz`.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub camera_to_base: Option<Vec<f64>>,
    /// rosbag2: colour and depth pair within this many seconds.
    #[arg(long, default_value_t = 0.02)]
    pub pair_tolerance: f64,
    /// TUM: pinhole intrinsics `fx,fy,cx,cy` (default the TUM ROS defaults 525,525,319.5,239.5).
    #[arg(long, value_delimiter = ',')]
    pub intrinsics: Option<Vec<f64>>,
    /// Do not write `replay.mcap` (the LaC recording of the replayed core).
    #[arg(long)]
    pub no_mcap: bool,
}

/// The recording of the replayed core, in the output folder.
pub const REPLAY_MCAP: &str = "replay.mcap";
/// The output folder's subfolder for the prior map a LaC recording carries.
pub const PRIOR_MAP_DIR: &str = "prior_map";

fn assembler_config(args: &ReplayArgs, robot_id: &str) -> anyhow::Result<AssemblerConfig> {
    let pose = match args.pose_source.as_str() {
        "tf" => PoseSource::Tf {
            world_frame: args.world_frame.clone(),
            base_frame: args.base_frame.clone(),
            camera_frame: args.camera_frame.clone(),
        },
        "odom" | "odometry" => {
            let Some(v) = args.camera_to_base.as_deref().filter(|v| v.len() == 7) else {
                bail!("--pose-source odom needs --camera-to-base x,y,z,qw,qx,qy,qz (7 numbers)");
            };
            PoseSource::Odometry {
                camera_to_base: lac_shared::Pose3 {
                    translation: [v[0], v[1], v[2]],
                    rotation: [v[3], v[4], v[5], v[6]],
                },
            }
        }
        other => bail!("--pose-source {other:?}: expected tf or odom"),
    };
    let config = AssemblerConfig {
        robot_id: robot_id.to_owned(),
        color_topic: args.color_topic.clone(),
        depth_topic: args.depth_topic.clone(),
        camera_info_topic: args.camera_info_topic.clone(),
        tf_topic: args.tf_topic.clone(),
        tf_static_topic: args.tf_static_topic.clone(),
        odometry_topic: args.odom_topic.clone(),
        pose,
        pair_tolerance_s: args.pair_tolerance,
        ..AssemblerConfig::default()
    };
    config.validate().map_err(|e| anyhow::anyhow!("rosbag2 options: {e}"))?;
    Ok(config)
}

fn load_config(args: &ReplayArgs) -> anyhow::Result<RunConfig> {
    let mut config = match &args.config {
        Some(path) => RunConfig::load(path)?,
        None => RunConfig::default(),
    };
    config.apply(Overrides {
        robot_id: args.robot_id.clone(),
        connect: args.connect.clone(),
        ..Overrides::default()
    })?;
    if let Some(spec) = &args.segmenter {
        config.segmenter = spec.clone();
    }
    config.validate().context("replay configuration")?;
    Ok(config)
}

pub fn run(args: ReplayArgs) -> anyhow::Result<()> {
    if !(args.rate.is_finite() && args.rate >= 0.0) {
        bail!("--rate {}: must be >= 0", args.rate);
    }
    let mut config = load_config(&args)?;
    let kind = inputs::detect(&args.input)?;
    let lac = match kind {
        InputKind::Lac => Some(
            lac_edge::replay::lac_mcap::LacRecording::open(&args.input)
                .with_context(|| format!("opening LaC recording {}", args.input.display()))?,
        ),
        _ => None,
    };
    // Without --config, a LaC recording runs with the edge configuration it was recorded with.
    if args.config.is_none()
        && let Some(recorded) = lac.as_ref().and_then(|r| r.setup().config.clone())
    {
        config.robot_id = recorded.robot_id.clone();
        config.edge = recorded;
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    // The recorded config's prior map names a file of the recording machine: the recording
    // carries its files, written here into the output folder.
    if args.config.is_none()
        && config.edge.map.obstacle.prior_map_yaml.is_some()
        && let Some(prior) = lac.as_ref().and_then(|r| r.setup().prior_map.as_ref())
    {
        let yaml = prior
            .write_to(args.out.join(PRIOR_MAP_DIR))
            .context("writing the recording's prior map")?;
        tracing::info!(path = %yaml.display(), "prior map from the recording");
        config.edge.map.obstacle.prior_map_yaml = Some(yaml.display().to_string());
    }
    let choice = match (&args.reports, args.cloud, &args.base_url) {
        (Some(path), _, _) => AnswerChoice::Recorded(path),
        (None, true, _) => AnswerChoice::Cloud,
        (None, false, Some(url)) => AnswerChoice::OpenAi(OpenAiOptions {
            base_url: url.clone(),
            model: args.model.clone(),
            api_key_env: args.api_key_env.clone(),
            request_timeout_s: args.vlm_timeout,
        }),
        (None, false, None) => AnswerChoice::None,
    };
    let mut answers = AnswerSource::open(choice, &config, &args.out)?;
    let backend = segmenter::build(&config.segmenter, &config.onnx_grounded, &config.text_signs)?;
    let mut core =
        EdgeCore::with_clock(config.core_config(), backend, Arc::new(MonotonicClock::new()))
            .context("starting the edge core")?;
    if let Some(snapshot) = lac.as_ref().and_then(|r| r.setup().initial_map.clone()) {
        core.restore_snapshot(snapshot).context("the recording's initial map")?;
    }
    // Virtual time: the replay waits for the recorder rather than drop core inputs.
    let mcap_path = (!args.no_mcap).then(|| args.out.join(REPLAY_MCAP));
    let recorder = RecorderConfig { backpressure: Backpressure::Block, ..Default::default() };
    let mut rec = RecordHook::start(mcap_path.as_deref(), &core, recorder)
        .context("starting the replay's recording")?;
    let options = DriveOptions {
        rate: args.rate,
        answers: answers.answers(),
        goal: config.goal.map(Goal::from),
        record: Some(&mut rec),
    };
    let robot_id = config.robot_id.clone();
    let (stats, error, reader) = match kind {
        InputKind::Tum => {
            let k = match args.intrinsics.as_deref() {
                Some([fx, fy, cx, cy]) => [*fx, *fy, *cx, *cy],
                Some(other) => bail!("--intrinsics: {} numbers, expected fx,fy,cx,cy", other.len()),
                None => TUM_DEFAULT_INTRINSICS,
            };
            let sequence = inputs::open_tum(&args.input)?;
            let mut reader = BTreeMap::new();
            reader.insert("unmatched_colour".to_string(), sequence.unmatched_colour() as u64);
            reader.insert("outside_groundtruth".to_string(), sequence.outside_groundtruth() as u64);
            let (stats, error) =
                drive(&mut core, inputs::tum_stream(&sequence, &robot_id, k), options);
            (stats, error, reader)
        }
        InputKind::Lac => {
            let Some(mut recording) = lac else { bail!("the LaC recording was not opened") };
            let (stats, error) = drive(
                &mut core,
                recording.by_ref().map(|r| r.map_err(anyhow::Error::from)),
                options,
            );
            let mut reader = BTreeMap::new();
            reader.insert("inputs_read".to_string(), recording.inputs_read());
            (stats, error, reader)
        }
        InputKind::Rosbag2 => {
            let mut bag = inputs::open_rosbag2(&args.input, assembler_config(&args, &robot_id)?)?;
            let (stats, error) =
                drive(&mut core, bag.by_ref().map(|r| r.map_err(anyhow::Error::from)), options);
            (stats, error, rosbag2_counters(&bag.stats()))
        }
    };
    let mut written = Vec::new();
    if let Some(recorded) = rec
        .finish(&core, stats.last_t.unwrap_or(0.0))
        .context("finishing the replay's recording")?
    {
        tracing::info!(path = %recorded.path.display(), messages = ?recorded.messages,
            "replay recorded");
        written.push(recorded.path);
    }
    written.extend(answers.log_path());
    let replayed = Replayed { stats: &stats, reader, answers: &answers, written };
    let summary = write_outputs(&args, &config, kind, &core, replayed)?;
    println!(
        "replayed {} frames ({} processed) in {:.2} s: {:.1} frames/s; {} hazard label(s); outputs in {}",
        summary.frames_read,
        summary.frames_processed,
        summary.wall_s,
        summary.frames_per_s,
        summary.hazards.len(),
        args.out.display()
    );
    if let Some(e) = error {
        return Err(e.context(format!(
            "replay of {} stopped after {} frames (outputs cover them)",
            args.input.display(),
            stats.frames_read
        )));
    }
    Ok(())
}

fn rosbag2_counters(stats: &lac_edge::replay::rosbag2::BagStats) -> BTreeMap<String, u64> {
    let a = stats.assembler;
    let mut out = BTreeMap::new();
    for (name, v) in [
        ("frames_assembled", a.frames),
        ("unpaired", a.unpaired),
        ("stale", a.stale),
        ("no_pose", a.no_pose),
        ("no_camera_info", a.no_camera_info),
        ("bad_encoding", a.bad_encoding),
        ("bad_pose", a.bad_pose),
        ("undecodable", stats.undecodable),
        ("rejected", stats.rejected),
    ] {
        out.insert(name.to_string(), v);
    }
    for (topic, n) in &stats.messages_by_topic {
        out.insert(format!("messages {topic}"), *n);
    }
    out
}

fn relative(out: &Path, path: &Path) -> String {
    path.strip_prefix(out).unwrap_or(path).display().to_string()
}

/// What the replay produced besides the core's state.
struct Replayed<'a> {
    stats: &'a DriveStats,
    /// The reader's counters.
    reader: BTreeMap<String, u64>,
    answers: &'a AnswerSource,
    /// Files already written (the recording, the report log).
    written: Vec<PathBuf>,
}

fn write_outputs(
    args: &ReplayArgs,
    config: &RunConfig,
    kind: InputKind,
    core: &EdgeCore,
    replayed: Replayed<'_>,
) -> anyhow::Result<ReplaySummary> {
    let Replayed { stats, reader, answers, written } = replayed;
    let mut outputs: Vec<String> = written.iter().map(|p| relative(&args.out, p)).collect();
    let mut hazards = Vec::new();
    let mut map_info = None;
    if let Some(map) = core.map() {
        for path in write_layers(&args.out, map)? {
            outputs.push(relative(&args.out, &path));
        }
        let png = args.out.join("birdseye.png");
        write_birdseye(&png, map, &stats.trajectory)?;
        outputs.push(relative(&args.out, &png));
        let regions = hazard_regions(map);
        let cells_path = args.out.join("hazard_cells.json");
        std::fs::write(&cells_path, serde_json::to_string_pretty(&regions)?)
            .with_context(|| format!("cannot write {}", cells_path.display()))?;
        outputs.push(relative(&args.out, &cells_path));
        hazards = regions.iter().map(HazardSummary::from).collect();
        let g = map.geometry();
        map_info = Some(MapInfo {
            width: g.width,
            height: g.height,
            resolution: g.resolution,
            origin: [g.origin_x, g.origin_y],
        });
    } else {
        tracing::warn!("no frame reached the core: no map to write");
    }
    let wall_s = stats.wall.as_secs_f64();
    let processed = core.counter(lac_edge::core::Counter::FramesProcessed);
    let summary_path = args.out.join("summary.json");
    outputs.push(relative(&args.out, &summary_path));
    let mut counters = core.counters();
    counters.insert("frames_processed".into(), processed);
    let summary = ReplaySummary {
        input: args.input.display().to_string(),
        input_kind: kind.name().into(),
        segmenter: config.segmenter.clone(),
        frames_read: stats.frames_read,
        frames_processed: processed,
        frames_rejected: stats.frames_rejected,
        keyframes_sent: stats.keyframes_sent,
        duration_s: match (stats.first_t, stats.last_t) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        },
        wall_s,
        frames_per_s: if wall_s > 0.0 { processed as f64 / wall_s } else { 0.0 },
        frame_timings: FrameTimings::from_samples(&stats.frame_ms),
        hazards,
        reports: ReportCounts {
            source: answers.name().into(),
            recorded: answers.recorded(),
            applied: stats.reports_applied,
            failed: stats.keyframes_failed,
            pending_at_end: stats.pending_at_end,
            unused: stats.reports_unused,
        },
        counters,
        reader,
        map: map_info,
        outputs,
    };
    summary.write(&summary_path)?;
    Ok(summary)
}
