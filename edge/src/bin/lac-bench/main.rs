//! `lac-bench`: measured figures for the edge (map engine, planner, controller).
//! Each subcommand prints one JSON object per case when given `--json`.

fn main() -> anyhow::Result<()> {
    Ok(())
}
