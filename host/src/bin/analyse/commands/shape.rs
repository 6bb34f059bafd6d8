//! `analyse shape`: a particle image (or CT stack, or a built-in shape) to a multi-sphere clump and
//! a superquadric, with the paper's Figure 3 figures.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use rebound_host::image::read_image;
use rebound_host::limits;
use rebound_host::particle::builtin;
use rebound_host::particle::mask::silhouette_from_image;
use rebound_host::particle::output::{report_md, write_all_with};
use rebound_host::particle::pipeline::{ShapeModel, ShapeParams, from_silhouette, from_voxels};
use rebound_host::particle::stack::read_stack;

use rebound_host::report::provenance::Provenance;

use crate::args::out::OutDir;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Grey or binary image of one particle (PGM, PNG, TIFF).
    pub image: Option<PathBuf>,
    /// Stack of binary slices (multi-page TIFF or a folder of slices): starts at step 4.
    #[arg(long, conflicts_with_all = ["image", "builtin"])]
    pub ct: Option<PathBuf>,
    /// Built-in shape P1, P2 or P3 (Figure 3 of the paper).
    #[arg(long, conflicts_with = "image")]
    pub builtin: Option<String>,
    /// Output folder: clump.csv, superquadric.toml/json, report.json, report.md, overlay.svg/png
    /// (an earlier shape output is replaced).
    #[arg(long)]
    pub out: PathBuf,
    /// Resolution of overlay.png, dots per inch.
    #[arg(long, default_value_t = rebound_host::report::style::DEFAULT_DPI)]
    pub dpi: u32,
    /// Pixel size of IMAGE, micrometres (required for images).
    #[arg(long)]
    pub um_per_px: Option<f64>,
    /// Voxel size of the CT stack, micrometres (required with --ct).
    #[arg(long)]
    pub um_per_voxel: Option<f64>,
    /// Stop at this sum V_spheres / V_particle (rho_p / rho_solid; 900/1500 for maltodextrin).
    #[arg(long, default_value_t = 0.6)]
    pub fill: f64,
    /// Maximum number of spheres.
    #[arg(long, default_value_t = rebound_host::particle::cluster::DEFAULT_MAX_SPHERES)]
    pub max_spheres: usize,
    /// Smallest sphere radius, micrometres (default: the grid's resolution, half a pixel).
    #[arg(long, default_value_t = 0.0)]
    pub min_radius_um: f64,
    /// Bin the silhouette by K x K pixels first (pixel size x K): for images where the particle spans
    /// many hundreds of pixels.
    #[arg(long, default_value_t = 1)]
    pub bin: usize,
    /// Superquadric blockiness n1,n2 (2,2: the paper's ellipsoid).
    #[arg(long, value_parser = parse_pair, default_value = "2,2")]
    pub blockiness: [f64; 2],
}

/// Where the particle comes from, with its pixel or voxel size in micrometres.
enum Source<'a> {
    Builtin(&'a str),
    Ct(&'a PathBuf, f64),
    Image(&'a PathBuf, f64),
}

pub fn run(args: Args, provenance: Provenance) -> Result<()> {
    // Everything is checked before the particle is read, and nothing is written before it is
    // modelled.
    let source = if let Some(name) = &args.builtin {
        Source::Builtin(name)
    } else if let Some(stack) = &args.ct {
        Source::Ct(
            stack,
            args.um_per_voxel.context("--ct needs --um-per-voxel")?,
        )
    } else if let Some(image) = &args.image {
        Source::Image(
            image,
            args.um_per_px.context(
                "--um-per-px is required for an image (nothing is assumed about the pixel size)",
            )?,
        )
    } else {
        bail!("give an IMAGE, --ct STACK or --builtin P1|P2|P3");
    };
    // Pixel sizes from 1 nm to 1 m: outside, the clump's numbers over- or underflow.
    for (flag, v) in [
        ("--um-per-px", args.um_per_px),
        ("--um-per-voxel", args.um_per_voxel),
    ] {
        if let Some(um) = v
            && !(um.is_finite() && (1e-3..=1e6).contains(&um))
        {
            bail!("{flag} {um:e}: give a pixel size in 1e-3..=1e6 micrometres");
        }
    }
    limits::check(
        "--max-spheres",
        args.max_spheres as u64,
        limits::MAX_CLUMP_SPHERES,
    )?;
    if !(1..=4096).contains(&args.bin) {
        bail!("--bin {}: give 1..=4096 pixels", args.bin);
    }
    if !(args.min_radius_um.is_finite() && args.min_radius_um >= 0.0) {
        bail!("--min-radius-um must be a number >= 0");
    }
    let params = ShapeParams {
        fill: args.fill,
        max_spheres: args.max_spheres,
        min_radius: args.min_radius_um * 1e-6,
        blockiness: args.blockiness,
    };
    let inputs: Vec<PathBuf> = args.image.iter().chain(&args.ct).cloned().collect();
    let (lo, hi) = rebound_host::report::style::DPI_RANGE;
    if !(lo..=hi).contains(&args.dpi) {
        anyhow::bail!("--dpi {}: give {lo} to {hi} dots per inch", args.dpi);
    }
    let mut out = OutDir::prepare(&args.out, "shape", &inputs)?;
    let mut reference = None;
    let mut model: ShapeModel = match source {
        Source::Builtin(name) => {
            let t = builtin::target(name)?;
            reference = Some(t);
            let mask = builtin::silhouette(&t.name)?;
            from_silhouette(&mask, builtin::UM_PER_PX, &params, &t.name)?
        }
        Source::Ct(stack, um) => {
            let (inside, dims) = read_stack(stack)?;
            from_voxels(&inside, dims, um, &params, &stack.display().to_string())?
        }
        Source::Image(image, um) => {
            let img = read_image(image)?;
            let mask = silhouette_from_image(&img).with_context(|| image.display().to_string())?;
            let mask = if args.bin > 1 {
                mask.binned(args.bin)?.largest_blob()?
            } else {
                mask
            };
            from_silhouette(
                &mask,
                um * args.bin as f64,
                &params,
                &image.display().to_string(),
            )?
        }
    };
    model.report.provenance = Some(provenance);
    write_all_with(&model, out.path()?, reference, args.dpi)?;
    out.commit()?;
    print!("{}", report_md(&model, reference));
    println!("{}", serde_json::to_string(&model.report)?);
    Ok(())
}

fn parse_pair(s: &str) -> Result<[f64; 2], String> {
    let (a, b) = s
        .split_once(',')
        .ok_or_else(|| format!("expected N1,N2, got `{s}`"))?;
    let parse = |v: &str| {
        v.trim()
            .parse::<f64>()
            .map_err(|_| format!("bad number `{v}`"))
    };
    Ok([parse(a)?, parse(b)?])
}
