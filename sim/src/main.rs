//! `lac-sim`: renders scenario frames for inspection and measures the renderer.

mod cli;

use clap::Parser;

fn main() -> anyhow::Result<()> {
    lac_shared::process::init_logging("info");
    cli::Cli::parse().run()
}
