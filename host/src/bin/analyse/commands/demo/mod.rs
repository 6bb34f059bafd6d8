//! `analyse demo`: the chain on built-in defaults, one printed section per capability.

mod camera;
mod dem;
mod diagnose;
mod frontend;

pub fn run() -> anyhow::Result<()> {
    frontend::run()?;
    dem::run()?;
    camera::run()?;
    diagnose::run()?;
    Ok(())
}
