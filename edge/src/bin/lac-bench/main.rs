//! `lac-bench`: measured figures for the edge (map engine, planner, controller).
//! Each subcommand prints one JSON object per case when given `--json`.

use clap::{Parser, Subcommand};

mod plan;

#[derive(Debug, Parser)]
#[command(name = "lac-bench", about = "Measured figures for the LaC edge")]
struct Cli {
    #[command(subcommand)]
    command: Bench,
}

#[derive(Debug, Subcommand)]
enum Bench {
    /// D* Lite initial plan and replans on an 800x800 grid against A* from scratch.
    Plan {
        #[arg(long)]
        json: bool,
    },
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        Bench::Plan { json } => plan::run(json),
    }
}
