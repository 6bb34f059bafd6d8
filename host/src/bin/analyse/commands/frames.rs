//! `analyse frames PATH... --out DIR`: recorded frames through the shared analyser.

use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::ValueEnum;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rebound_host::analysis::detections::Detections;
use rebound_host::analysis::frames::{Capacity, FramesOptions, analyse_frames_with};
use rebound_host::analysis::output::write_outputs_with_truth;
use rebound_host::analysis::record_stream::{StreamError, StreamWriter};
use rebound_host::analysis::rows::RecordRows;
use rebound_host::collisions::CollisionTable;
use rebound_host::image::FrameSequence;
use rebound_shared::record::Estimator;
use rebound_shared::threshold::{Polarity, PolarityMode};

use rebound_host::report::provenance::Provenance;

use crate::args::out::{OutDir, check_not_input, check_out_file};
use crate::args::report::{ReportArgs, UnitArgs};

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum PolarityArg {
    /// From the data (the particles are the minority side of the threshold).
    Auto,
    /// Dark particles on a bright back-light (the paper's set-up).
    Dark,
    /// Bright particles on a dark background.
    Bright,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum CapacityArg {
    /// Rows up to 2048 px, 256 open blobs, 64 tracks (sensor-sized frames, the paper's density).
    Sensor,
    /// Rows up to 4096 px, 4096 open blobs, 2048 tracks (large, crowded frames).
    Crowd,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum EstimatorArg {
    /// The paper's: mean velocity over the window before and after impact.
    Mean,
    /// Fit of the motion (gravity and drag) in each window, extrapolated to the impact.
    Fit,
}

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Frames: folders of PGM/TIFF/PNG files (sorted by name), files, multi-page TIFFs; in order.
    #[arg(required = true)]
    pub paths: Vec<PathBuf>,
    #[command(flatten)]
    pub units: UnitArgs,
    #[command(flatten)]
    pub report: ReportArgs,
    /// Particle polarity [default: auto].
    #[arg(long, value_enum)]
    pub polarity: Option<PolarityArg>,
    /// Substrate line at this image row (px, y down) [default: found from the data, the lowest
    /// turning point of the tracks].
    #[arg(long)]
    pub substrate: Option<f64>,
    /// Frames averaged or fitted before and after the impact (default: the paper's).
    #[arg(long, default_value_t = FramesOptions::default().window)]
    pub window: u8,
    /// Frames next to the impact left out on each side.
    #[arg(long, default_value_t = FramesOptions::default().guard)]
    pub guard: u8,
    /// Velocity estimator of e, en, et and the angles [default: mean, the paper's].
    #[arg(long, value_enum)]
    pub estimator: Option<EstimatorArg>,
    /// Qualification: largest cv of the area over the track, a fraction [default: 0.10].
    #[arg(long)]
    pub area_cv_max: Option<f64>,
    /// Qualification: largest cv of the aspect ratio over the track [default: 0.10].
    #[arg(long)]
    pub aspect_cv_max: Option<f64>,
    /// Qualification: largest net rotation rate before impact, rev/s [default: 50].
    #[arg(long)]
    pub pre_spin_max: Option<f64>,
    /// Smallest blob counted as a particle, px [default: 3].
    #[arg(long)]
    pub min_area: Option<u32>,
    /// Significant bits of the pixels, 1..=16 [default: the PGM maxval, a PNG's sBIT or a TIFF's
    /// MaxSampleValue; for other 16-bit samples the bits the first frame's largest pixel needs,
    /// rounded up to an even count: 10- and 12-bit cameras write 16-bit files].
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=16))]
    pub bit_depth: Option<u8>,
    /// Also write detections.csv: every blob of every frame, tracked or not (centroid, area,
    /// ellipse, flags; the first pixel's centre is at x = 0, y = 0).
    #[arg(long)]
    pub detections: bool,
    /// Expected particles per frame, for sizing the analyser [default: one per 48 x 48 px of the
    /// frame].
    #[arg(long)]
    pub particles: Option<u32>,
    /// The analyser's capacities [default: the smallest that holds the frames and the expected
    /// particles].
    #[arg(long, value_enum)]
    pub capacity: Option<CapacityArg>,
    /// Also write the record stream (what the firmware would send) to this file.
    #[arg(long)]
    pub records: Option<PathBuf>,
    /// Truth of a rendered scenario (the `gt_particles.csv` of `analyse render`): adds "measured
    /// against truth" per observable to the report and summary.json (impacts matched by impact
    /// frame within +-3 frames, nearest first, one-to-one).
    #[arg(long)]
    pub truth: Option<PathBuf>,
}

impl Args {
    pub fn options(&self) -> Result<FramesOptions> {
        let d = FramesOptions::default();
        Ok(FramesOptions {
            units: self.units.units()?,
            polarity: match self.polarity {
                None => d.polarity,
                Some(PolarityArg::Auto) => PolarityMode::Auto,
                Some(PolarityArg::Dark) => PolarityMode::Fixed(Polarity::DarkOnBright),
                Some(PolarityArg::Bright) => PolarityMode::Fixed(Polarity::BrightOnDark),
            },
            substrate_y_px: self.substrate.or(d.substrate_y_px),
            window: self.window,
            guard: self.guard,
            estimator: match self.estimator {
                None => d.estimator,
                Some(EstimatorArg::Mean) => Estimator::WindowMean,
                Some(EstimatorArg::Fit) => Estimator::Fit,
            },
            area_cv_max: self.area_cv_max.unwrap_or(d.area_cv_max),
            aspect_cv_max: self.aspect_cv_max.unwrap_or(d.aspect_cv_max),
            pre_spin_max_rev_s: self.pre_spin_max.unwrap_or(d.pre_spin_max_rev_s),
            min_area_px: self.min_area.unwrap_or(d.min_area_px),
            track_points: d.track_points,
            bit_depth: self.bit_depth,
            particles: self.particles,
            capacity: self.capacity.map(|c| match c {
                CapacityArg::Sensor => Capacity::Sensor,
                CapacityArg::Crowd => Capacity::Crowd,
            }),
        })
    }
}

fn progress_bar() -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
    if let Ok(style) =
        ProgressStyle::with_template("{bar:40} {pos}/{len} frames {per_sec} eta {eta}")
    {
        bar.set_style(style);
    }
    bar
}

pub fn run(args: Args, provenance: Provenance) -> Result<()> {
    // Everything is checked before the frames are read, and nothing is written before the
    // analysis ran: the record stream is kept in memory (the encoded records, a few hundred
    // bytes per frame) and written with the analysis folder.
    let opts = args.options()?;
    let report = args.report.options(provenance)?;
    if let Some(p) = &args.records {
        check_out_file(p, &args.report.out)?;
    }
    // The inputs: the paths given, every frame file they list, and the truth file.
    let mut inputs = args.paths.clone();
    inputs.extend(FrameSequence::open(&args.paths)?.files().iter().cloned());
    inputs.extend(args.truth.iter().cloned());
    let mut out = OutDir::prepare(&args.report.out, "frames", &inputs)?;
    if let Some(p) = &args.records {
        check_not_input(p, &inputs)?;
    }
    let truth = args
        .truth
        .as_deref()
        .map(CollisionTable::read)
        .transpose()?;
    if let Some(note) = args
        .truth
        .as_deref()
        .and_then(rebound_host::columns::legacy_note)
    {
        eprintln!("{note}");
    }
    let mut rows = RecordRows::default();
    let mut stream = args
        .records
        .as_ref()
        .map(|p| StreamWriter::new(Vec::new(), &p.display().to_string()));
    let mut stream_error: Option<StreamError> = None;
    let bar = progress_bar();
    let mut detections = args.detections.then(Detections::default);
    let run = analyse_frames_with(
        &args.paths,
        &opts,
        &mut |r| {
            rows.push(r);
            if let (Some(w), None) = (&mut stream, &stream_error)
                && let Err(e) = w.write(r)
            {
                stream_error = Some(e);
            }
        },
        &mut |frame, blobs| {
            if let Some(d) = &mut detections {
                d.push_frame(frame, blobs);
            }
        },
        &mut |done, total| {
            if let Some(t) = total {
                bar.set_length(t);
            }
            bar.set_position(done);
        },
    );
    bar.finish_and_clear();
    let run = run?;
    if let Some(e) = stream_error {
        return Err(e.into());
    }
    if let Some(f) = run.format {
        eprintln!(
            "{} frames of {f} from {} files (significant bits {}); substrate line at y = {}",
            run.frames,
            run.files,
            run.depth_source,
            run.substrate_y_px
                .map_or_else(|| "(none found)".to_string(), |y| format!("{y} px"))
        );
    }
    if let Some(c) = run.capacity {
        eprintln!("analyser capacities: {c}");
    }
    rows.detections = detections;
    if let (Some(w), Some(p)) = (stream, &args.records) {
        let bytes = w.finish()?;
        let tmp = out.file(p)?;
        std::fs::write(&tmp, bytes).with_context(|| format!("{}: cannot create", p.display()))?;
    }
    let written = write_outputs_with_truth(
        &rows,
        &opts.units,
        &Default::default(),
        out.path()?,
        &report,
        truth.as_ref(),
    )?;
    out.commit()?;
    args.report.print(&written);
    Ok(())
}
