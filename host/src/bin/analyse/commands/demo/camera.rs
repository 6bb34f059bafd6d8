//! The demo's simulated-camera part, in two steps:
//! 1. the default scenario rendered (full frames) and analysed as `analyse render` + `frames`
//!    run it, with its optics and why its impacts fail qualification;
//! 2. the measurement lens (`analyse simulate --observe camera`) over a batch of P1 multi-sphere
//!    impacts at Table 4's velocities: the qualified impacts' statistics beside the truth (the
//!    ideal camera-plane values of the same impacts, and of the whole batch) and the paper's
//!    Table 4 (tablet), each difference explained in one line.

use anyhow::Context;
use rebound_host::analysis::frames::{FramesOptions, analyse_frames};
use rebound_host::analysis::rows::{RecordRows, reject_reasons};
use rebound_host::camera::Scenario;
use rebound_host::camera::lens::{Lens, LensConfig};
use rebound_host::camera::lens_batch::{observe_batch, tally};
use rebound_host::camera::qualification::{SceneFocus, Tally};
use rebound_host::camera::recording::write_render;
use rebound_host::camera::thin_lens::Optics;
use rebound_host::camera::truth::particles_table;
use rebound_host::collisions::CollisionRow;
use rebound_host::dem::drop::{Impactor, VN_DEFAULT, VT_DEFAULT};
use rebound_host::dem::material::ContactMaterial;
use rebound_host::dem::shape::{ClumpMass, Model};
use rebound_host::particle::resolve::resolve_shape;
use rebound_host::report::Reference;
use rebound_host::report::stats::{Describe, describe};

/// Frames of the demo's scenario (0.1 s at 5000 fps).
const FRAMES: u32 = 500;
/// Impacts through the measurement lens (about a third qualify).
const LENS_IMPACTS: u64 = 1200;

/// The observables printed beside the paper's Table 4 (tablet).
const OBSERVABLES: [&str; 5] = ["e", "en", "omega2", "dtheta", "v1"];

pub fn run() -> anyhow::Result<()> {
    let table4 = Reference::by_key("tablet").context("the paper's Table 4 (tablet)")?;
    let sc = Scenario::jiang2019();
    let optics = Optics::of(&sc.camera)?;
    println!("== simulated camera: Table 1's optics");
    print!("{}", optics.describe());
    scene(&sc, &optics)?;
    lens(table4, &optics)
}

/// Step 1: the rendered scenario through `analyse frames`.
fn scene(base: &Scenario, optics: &Optics) -> anyhow::Result<()> {
    println!(
        "-- default scenario, {FRAMES} frames rendered and analysed (analyse render + frames)"
    );
    let dir = std::env::temp_dir().join(format!("rebound-demo-camera-{}", std::process::id()));
    let mut sc = base.clone();
    sc.frames = FRAMES;
    let r = write_render(&sc, &dir)?;
    let pop = &r.population;
    for (name, vt) in pop.shape_names.iter().zip(&pop.terminal_velocity) {
        println!("terminal velocity of {name} (Schiller-Naumann, 20 C air): {vt:.3} m/s");
    }
    let opts = FramesOptions::default();
    let mut rows = RecordRows::default();
    let bar = crate::args::progress::labelled(u64::from(FRAMES), "frames", "analyser");
    let run = analyse_frames(
        std::slice::from_ref(&dir),
        &opts,
        &mut |rec| rows.push(rec),
        &mut |done, _| bar.set_position(done),
    );
    bar.finish_and_clear();
    std::fs::remove_dir_all(&dir).ok();
    run?;
    let focus = SceneFocus::of(pop, optics.depth_of_field_mm);
    let mut t = Tally::new(optics.depth_of_field_mm);
    for i in &rows.impacts {
        t.add(true, &reject_reasons(i.reject), 0.0, 0.0);
    }
    let truth = particles_table(pop);
    println!(
        "{} particles, {} truth impacts; of the {} in view {} are out of focus at the touch, {} \
         leave the depth of field within the windows, {} stay in it",
        pop.particles.len(),
        truth.rows.len(),
        focus.impacts,
        focus.blurred_at_touch,
        focus.leave_in_windows,
        focus.in_focus
    );
    print!("analyser: {}", t.describe());
    if let Some(w) = t
        .warning()
        .or_else(|| focus.warning(optics.depth_of_field_mm))
    {
        println!("{w}");
    }
    println!(
        "(cv(area) and cv(aspect) cover a whole track, some 300 frames here as the paper's sample \
         particle's 320: a rebound that drifts out of the depth of field fades and fails, and the \
         area of a 10-px blob flickers by a pixel or two; the full frame qualifies a few per cent)"
    );
    Ok(())
}

/// Step 2: the measurement lens over a batch, its qualified impacts beside truth and Table 4.
fn lens(table4: &Reference, optics: &Optics) -> anyhow::Result<()> {
    println!(
        "-- measurement lens: {LENS_IMPACTS} impacts of P1 (multi-sphere) at Table 4's \
         velocities, each rendered in a window that follows it and measured by the shared \
         analyser (analyse simulate --observe camera)"
    );
    let (shape, _) = resolve_shape("P1", Model::MultiSphere, ClumpMass::SumOfSpheres)?;
    let imp = Impactor::new(shape, ContactMaterial::default())?;
    let lens = Lens::new(LensConfig::default());
    let bar = crate::args::progress::labelled(LENS_IMPACTS, "impacts", "camera");
    let results = observe_batch(
        &lens,
        &imp,
        1,
        0..LENS_IMPACTS,
        VN_DEFAULT,
        VT_DEFAULT,
        &|| bar.inc(1),
    );
    bar.finish_and_clear();
    print!("{}", tally(&results, optics.depth_of_field_mm).describe());
    let qualified: Vec<(&CollisionRow, &CollisionRow)> = results
        .iter()
        .filter_map(|r| {
            r.measured
                .as_ref()
                .filter(|m| m.qualified)
                .map(|m| (m, &r.ideal))
        })
        .collect();
    println!(
        "observable   measured (qualified)      truth (same impacts)     truth (all)               paper Table 4"
    );
    let cell = |d: &Option<Describe>| {
        d.as_ref().map_or("-".to_string(), |d| {
            format!("{:>8.3} cv {:>5.1} n {:>4}", d.mean, d.cv, d.n)
        })
    };
    let mut notes = Vec::new();
    for name in OBSERVABLES {
        let paper = table4
            .stats
            .iter()
            .find(|s| s.name == name)
            .with_context(|| format!("{name} in the paper's Table 4"))?;
        let (paper_mean, paper_cv) = (paper.mean, paper.cv.unwrap_or(f64::NAN));
        let m = describe(qualified.iter().filter_map(|(m, _)| m.get(name)));
        let t = describe(qualified.iter().filter_map(|(_, t)| t.get(name)));
        let all = describe(results.iter().filter_map(|r| r.ideal.get(name)));
        println!(
            "{name:<10} {:<24} {:<24} {:<24} {paper_mean:>8.3} cv {paper_cv:>5.1}",
            cell(&m),
            cell(&t),
            cell(&all)
        );
        if let (Some(m), Some(t), Some(all)) = (&m, &t, &all) {
            notes.extend(explain(name, m.mean, t.mean, all.mean, paper_mean));
        }
    }
    for n in notes {
        println!("  {n}");
    }
    Ok(())
}

/// One line per figure that differs by more than 5 %: measured against the truth of the same
/// impacts (the camera), that truth against the whole batch's (the qualification's selection),
/// and the whole batch against Table 4 (the model).
fn explain(name: &str, measured: f64, truth: f64, all: f64, paper: f64) -> Vec<String> {
    let differs = |a: f64, b: f64| (a - b).abs() > 0.05 * b.abs().max(1e-9);
    let mut out = Vec::new();
    if differs(measured, truth) {
        let why = match name {
            "e" | "en" => {
                "the paper's 25-frame mean reads the rebound low: it decelerates under gravity and \
                 drag over the 5 ms after the impact (v2 is the window's mean, not its start)"
            }
            "omega2" => {
                "frame-to-frame orientation of a 10-px blob jitters (about 100 rev/s RMS), on top \
                 of the spin about the optical axis the truth holds"
            }
            "v1" => "the window before the impact averages a particle still accelerating",
            _ => "the angles come from the windowed velocities, whose rebound reads low",
        };
        out.push(format!(
            "{name}: measured {measured:.3} against a truth of {truth:.3}: {why}"
        ));
    }
    if differs(truth, all) {
        out.push(format!(
            "{name}: the qualified impacts' truth {truth:.3} against the whole batch's {all:.3}: \
             qualification keeps the rebounds that stay in the depth of field and turn little \
             out of plane"
        ));
    }
    if differs(all, paper) {
        let why = match name {
            "v1" => {
                "the lens starts every impact at Table 4's velocities; a full scene's P2 and P3 fall slower (0.38, 0.33 m/s terminal)"
            }
            "omega2" | "dtheta" => {
                "the built-in P1 clump's contact geometry (generated silhouettes, not the \
                 paper's SEM ones) sets its rebound spin and angle"
            }
            _ => "the DEM with the paper's input COR 0.536 on the built-in P1 clump",
        };
        out.push(format!(
            "{name}: simulated {all:.3} against Table 4's {paper:.3}: {why}"
        ));
    }
    out
}
