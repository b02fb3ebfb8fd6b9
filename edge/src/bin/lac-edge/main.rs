//! `lac-edge`: the onboard process and its one-shot tools.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod plan_cmd;
mod replay_cmd;
mod run;
mod run_cmd;
mod segment_cmd;

#[derive(Debug, Parser)]
#[command(name = "lac-edge", version, about = "LaC onboard runtime and tools")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Plan once with D* Lite on a saved cost grid (.npy) and print the path.
    Plan(plan_cmd::PlanArgs),
    /// Replay a recorded RGB-D run (TUM folder, rosbag2 MCAP) offline and write its map.
    Replay(Box<replay_cmd::ReplayArgs>),
    /// Run the onboard process: frames in over zenoh, cost maps and commands out.
    Run(run_cmd::RunArgs),
    /// Run a perception backend once on an image and print what it found.
    Segment(segment_cmd::SegmentArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    lac_shared::process::init_logging("info,zenoh=warn");
    let result = match cli.command {
        Command::Plan(args) => plan_cmd::run(args),
        Command::Replay(args) => replay_cmd::run(*args),
        Command::Run(args) => run_cmd::run(args),
        Command::Segment(args) => segment_cmd::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error:#}");
            ExitCode::from(2)
        }
    }
}
