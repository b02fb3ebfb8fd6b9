//! `lac-edge`: the onboard process and its one-shot tools.

fn main() -> anyhow::Result<()> {
    Ok(())
}
