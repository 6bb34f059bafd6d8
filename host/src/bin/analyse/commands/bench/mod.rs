//! `analyse bench NAME`: benchmarks, each printing its figures with the last line as JSON.

mod dem;
mod diagnose;
mod feeder;
mod firmware;
mod frames;
mod frontend;
mod lens;
mod render;
mod shape;
mod tracker;

use clap::Subcommand;

#[derive(Debug, Subcommand)]
pub enum Which {
    /// The shared front end (threshold, labelling, moments) on synthetic 10-bit frames, one thread.
    Frontend(frontend::Args),
    /// 1000 impacts of the built-in P1 clump and of its superquadric (the DEM, all cores).
    Dem,
    /// The firmware's budget: static RAM, instructions per row and frame, Cortex-M7 projection.
    Firmware(firmware::Args),
    /// Tracker + impact analysis against the front end, 50 particles on 384 x 384 frames.
    Tracker,
    /// `analyse frames` on 1000 recorded frames of 384x384 (16-bit PGM), reading included.
    Frames(frames::Args),
    /// Signals + feeder controller per frame against the whole analyser (50 particles, 384x384).
    Feeder,
    /// A 400 x 400 px silhouette to a 50-sphere clump.
    Shape,
    /// Full-frame rendering of the simulated camera (about 40 particles in view).
    Render,
    /// The measurement lens over 1000 DEM impacts.
    Lens,
    /// `analyse diagnose` on 1000 measured impacts with all candidates (target < 60 s).
    Diagnose(diagnose::Args),
}

pub fn run(which: Which) -> anyhow::Result<()> {
    match which {
        Which::Frontend(a) => frontend::run(a),
        Which::Dem => dem::run(),
        Which::Diagnose(a) => diagnose::run(a),
        Which::Firmware(a) => firmware::run(a),
        Which::Tracker => tracker::run(),
        Which::Frames(a) => frames::run(a),
        Which::Feeder => feeder::run(),
        Which::Shape => shape::run(),
        Which::Render => render::run(),
        Which::Lens => lens::run(),
    }
}
