//! `lac-bench`: measured figures for the edge (map engine, planner, controller).
//! Each subcommand prints one JSON object per case when given `--json`.

use clap::{Parser, Subcommand};

mod frame;
mod frame_record;
mod map;
mod mppi;
mod perceive;
mod plan;
mod reference_map;

#[derive(Debug, Parser)]
#[command(name = "lac-bench", about = "Measured figures for the LaC edge")]
struct Cli {
    #[command(subcommand)]
    command: Bench,
}

#[derive(Debug, Subcommand)]
enum Bench {
    /// The whole edge core per 640x480 frame: segmentation, map, plan and control.
    Frame {
        #[arg(long)]
        json: bool,
        #[arg(long, default_value_t = 100)]
        frames: usize,
        /// Also record to this MCAP file: the same frames run paced at `--rate-hz`
        /// without and with the recorder, and both are printed.
        #[arg(long)]
        record: Option<std::path::PathBuf>,
        /// Camera rate the recording comparison paces frames at.
        #[arg(long, default_value_t = 10.0)]
        rate_hz: f64,
    },
    /// Map engine against the reference algorithm (grid cases and a 640x480 frame case).
    Map {
        #[arg(long)]
        json: bool,
        /// Fewer frames per case.
        #[arg(long)]
        quick: bool,
        /// Run only the cases whose name starts with this (e.g. `frame`, `grid-uniform-0.02-800`).
        #[arg(long)]
        case: Option<String>,
    },
    /// One MPPI control iteration (2000 x 56) on a 200x200 cost grid, one thread and all.
    Mppi {
        #[arg(long)]
        json: bool,
    },
    /// D* Lite initial plan and replans on an 800x800 grid against A* from scratch.
    Plan {
        #[arg(long)]
        json: bool,
    },
    /// Sign reader and grounded pipeline per 640x480 frame, Rust against Python onnxruntime.
    Perceive {
        #[arg(long)]
        json: bool,
        /// Timed frames per case.
        #[arg(long, default_value_t = 10)]
        frames: usize,
    },
}

fn main() -> anyhow::Result<()> {
    lac_shared::process::init_logging("info,zenoh=warn");
    match Cli::parse().command {
        Bench::Frame { json, frames, record: None, .. } => frame::run(json, frames),
        Bench::Frame { json, frames, record: Some(path), rate_hz } => {
            frame_record::run(json, frames, &path, rate_hz)
        }
        Bench::Map { json, quick, case } => map::run(json, quick, case.as_deref()),
        Bench::Mppi { json } => mppi::run(json),
        Bench::Plan { json } => plan::run(json),
        Bench::Perceive { json, frames } => perceive::run(json, frames),
    }
}
