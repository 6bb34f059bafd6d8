//! The demo's simulated-camera part: the default scenario rendered, its frames through the shared
//! analyser (as `analyse frames` runs it), the measured statistics beside the truth (ideal
//! camera-plane values of the same impacts) and the paper's Table 4 (tablet).

use anyhow::Context;
use rebound_host::analysis::frames::{FramesOptions, analyse_frames};
use rebound_host::analysis::rows::{RecordRows, collision_row};
use rebound_host::camera::Scenario;
use rebound_host::camera::recording::write_render;
use rebound_host::camera::truth::particles_table;
use rebound_host::report::Reference;
use rebound_host::report::stats::describe;

/// Frames of the demo's scenario (0.1 s at 5000 fps).
const FRAMES: u32 = 500;

/// The observables printed beside the paper's Table 4 (tablet).
const OBSERVABLES: [&str; 5] = ["e", "en", "omega2", "dtheta", "v1"];

pub fn run() -> anyhow::Result<()> {
    let table4 = Reference::by_key("tablet").context("the paper's Table 4 (tablet)")?;
    println!(
        "== simulated camera: default scenario, {FRAMES} frames rendered and analysed (analyse render + frames)"
    );
    let dir = std::env::temp_dir().join(format!("rebound-demo-camera-{}", std::process::id()));
    let mut sc = Scenario::jiang2019();
    sc.frames = FRAMES;
    let r = write_render(&sc, &dir)?;
    let pop = &r.population;
    for (name, vt) in pop.shape_names.iter().zip(&pop.terminal_velocity) {
        println!("terminal velocity of {name} (Schiller-Naumann, 20 C air): {vt:.3} m/s");
    }
    let opts = FramesOptions::default();
    let mut rows = RecordRows::default();
    analyse_frames(
        std::slice::from_ref(&dir),
        &opts,
        &mut |rec| rows.push(rec),
        &mut |_, _| {},
    )?;
    std::fs::remove_dir_all(&dir).ok();
    let measured: Vec<_> = rows
        .impacts
        .iter()
        .map(|i| collision_row(i, &opts.units))
        .collect();
    let qualified: Vec<_> = measured.iter().filter(|m| m.qualified).collect();
    let truth = particles_table(pop);
    let in_frames: Vec<_> = truth
        .rows
        .iter()
        .filter(|t| t.impact_frame > 0 && t.impact_frame < u64::from(FRAMES))
        .collect();
    println!(
        "{} particles, {} truth impacts inside the frames; analyser: {} impacts, {} qualified",
        pop.particles.len(),
        in_frames.len(),
        measured.len(),
        qualified.len()
    );
    println!(
        "observable   measured (qualified)      measured (all)          truth (ideal)          paper Table 4"
    );
    for name in OBSERVABLES {
        let paper = table4
            .stats
            .iter()
            .find(|s| s.name == name)
            .with_context(|| format!("{name} in the paper's Table 4"))?;
        let (paper_mean, paper_cv) = (paper.mean, paper.cv.unwrap_or(f64::NAN));
        let cell = |v: Vec<f64>| {
            describe(v).map_or("-".to_string(), |d| {
                format!("{:>8.3} cv {:>5.1} n {:>3}", d.mean, d.cv, d.n)
            })
        };
        let q = cell(qualified.iter().filter_map(|m| m.get(name)).collect());
        let a = cell(measured.iter().filter_map(|m| m.get(name)).collect());
        let t = cell(in_frames.iter().filter_map(|m| m.get(name)).collect());
        println!("{name:<10} {q:<24} {a:<24} {t:<24} {paper_mean:>8.3} cv {paper_cv:>5.1}");
    }
    println!(
        "(the paper's 25-frame mean estimator reads e and en low near terminal velocity; most \
         rebounds leave the 0.1 mm depth of field within a few frames and fade, so their window \
         after impact stays short (no e after impact: \"all\" counts only those with one) and cv(area) \
         < 10 % fails)"
    );
    Ok(())
}
