//! `analyse demo`: the whole chain on built-in defaults (grows with each capability).

#[derive(Debug, clap::Args)]
pub struct Args {}

pub fn run(_args: Args) -> anyhow::Result<()> {
    super::demo_dem::run()
}
