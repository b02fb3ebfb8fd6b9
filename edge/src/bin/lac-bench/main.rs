//! `lac-bench`: measured figures for the edge (map engine, planner, controller).
//! Each subcommand prints one JSON object per case when given `--json`.

use clap::{Parser, Subcommand};

mod mppi;
mod plan;

#[derive(Debug, Parser)]
#[command(name = "lac-bench", about = "Measured figures for the LaC edge")]
struct Cli {
    #[command(subcommand)]
    command: Bench,
}

#[derive(Debug, Subcommand)]
enum Bench {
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
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        Bench::Mppi { json } => mppi::run(json),
        Bench::Plan { json } => plan::run(json),
    }
}
