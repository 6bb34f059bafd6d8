//! Flags shared by the commands that write an analysis folder (`frames`, `records`): the units of
//! the records and the report's options.

use std::path::PathBuf;
use std::sync::LazyLock;

use anyhow::{Result, bail};
use clap::Args;
use clap::builder::PossibleValue;
use rebound_host::analysis::output::{ReportOptions, Written};
use rebound_host::analysis::rows::Units;
use rebound_host::experiment::JIANG2019;
use rebound_host::limits;
use rebound_host::report::provenance::Provenance;
use rebound_host::report::{FigureOptions, REFERENCES, Reference, TrendConfig};

#[derive(Debug, Args)]
pub struct UnitArgs {
    /// Camera frame rate in frames per second (the paper's camera: 5000).
    #[arg(long, default_value_t = JIANG2019.frame_rate_hz)]
    pub frame_rate: f64,
    /// Image scale in pixels per millimetre (the paper's optics: 28.4).
    #[arg(long, default_value_t = JIANG2019.scale_px_per_mm)]
    pub scale: f64,
}

impl UnitArgs {
    pub fn units(&self) -> Result<Units> {
        if !(self.frame_rate >= 1.0 && self.frame_rate <= limits::MAX_FRAME_RATE) {
            bail!(
                "--frame-rate must be 1..={} frames per second, got {:e}",
                limits::MAX_FRAME_RATE,
                self.frame_rate
            );
        }
        if !(self.scale >= 1e-3 && self.scale <= limits::MAX_SCALE) {
            bail!(
                "--scale must be 1e-3..={} px/mm, got {:e}",
                limits::MAX_SCALE,
                self.scale
            );
        }
        Ok(Units {
            scale_px_per_mm: self.scale,
            frame_rate_hz: self.frame_rate,
        })
    }
}

#[derive(Debug, Args)]
pub struct ReportArgs {
    /// Output folder (created if missing; an earlier output of the same command is replaced).
    #[arg(long)]
    pub out: PathBuf,
    /// Bins of the trends en/e against omega2 and dtheta (equal width over the data's range);
    /// a trend from fewer than 3 bins is reported with a warning.
    #[arg(long, default_value_t = 10)]
    pub bins: usize,
    /// Bins with fewer impacts (a count) are left out of the trends and fits.
    #[arg(long, default_value_t = 5)]
    pub min_bin_count: usize,
    /// Published figures to print beside ours: tablet, glass or none.
    #[arg(long, value_enum, default_value = "tablet")]
    pub reference: ReferenceArg,
    /// Do not write the plot files (report.html still has its figures).
    #[arg(long)]
    pub no_plots: bool,
    #[command(flatten)]
    pub figures: FigureArgs,
}

/// How figures are drawn (every command that writes PNGs).
#[derive(Debug, Args)]
pub struct FigureArgs {
    /// Resolution of the PNG figures, dots per inch (the SVGs are resolution-free).
    #[arg(long, default_value_t = rebound_host::report::style::DEFAULT_DPI)]
    pub dpi: u32,
    /// The run's name in every figure title (and in report.html, where the command writes one)
    /// [default: the --out folder's name].
    #[arg(long)]
    pub label: Option<String>,
}

impl FigureArgs {
    /// The figure options for a run writing into `out`.
    pub fn options(&self, out: &std::path::Path) -> Result<FigureOptions> {
        let (lo, hi) = rebound_host::report::style::DPI_RANGE;
        if !(lo..=hi).contains(&self.dpi) {
            bail!("--dpi {}: give {lo} to {hi} dots per inch", self.dpi);
        }
        let label = self.label.clone().or_else(|| {
            let p = crate::args::out::resolved(out);
            p.file_name().map(|n| n.to_string_lossy().into_owned())
        });
        Ok(FigureOptions {
            dpi: self.dpi,
            label,
        })
    }
}

/// `--reference`: a published set of figures by the library's key (`report::REFERENCES`), or
/// `none`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceArg(pub Option<&'static Reference>);

static REFERENCE_ARGS: LazyLock<Vec<ReferenceArg>> = LazyLock::new(|| {
    REFERENCES
        .iter()
        .map(|r| ReferenceArg(Some(r)))
        .chain([ReferenceArg(None)])
        .collect()
});

impl clap::ValueEnum for ReferenceArg {
    fn value_variants<'a>() -> &'a [Self] {
        &REFERENCE_ARGS
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(self.0.map_or("none", |r| r.key)))
    }
}

impl ReportArgs {
    /// What an analysis wrote into `--out`: the table on stdout, its warnings and the count of
    /// files on stderr.
    pub fn print(&self, written: &Written) {
        print!("{}", written.table);
        // With --no-plots none was asked for; report.txt and report.html still say why.
        for why in written.not_drawn.iter().filter(|_| !self.no_plots) {
            eprintln!("plot not drawn: {why}");
        }
        for w in &written.summary.warnings {
            eprintln!("warning: {w}");
        }
        eprintln!(
            "wrote {} files into {}",
            written.files.len(),
            self.out.display()
        );
    }

    /// The report's options, the run's provenance recorded in its `summary.json`.
    pub fn options(&self, provenance: Provenance) -> Result<ReportOptions> {
        if self.bins == 0 {
            bail!("--bins must be at least 1");
        }
        limits::check("--bins", self.bins as u64, limits::MAX_BINS)?;
        limits::check(
            "--min-bin-count",
            self.min_bin_count as u64,
            limits::MAX_IMPACTS,
        )?;
        Ok(ReportOptions {
            trend: TrendConfig {
                bins: self.bins,
                min_count: self.min_bin_count,
            },
            reference: self.reference.0,
            no_plots: self.no_plots,
            figures: self.figures.options(&self.out)?,
            provenance: Some(provenance),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::ValueEnum;

    #[test]
    fn reference_names_are_the_library_keys_and_none() {
        let names: Vec<&str> = ReferenceArg::value_variants()
            .iter()
            .map(|r| r.0.map_or("none", |r| r.key))
            .collect();
        let mut want: Vec<&str> = REFERENCES.iter().map(|r| r.key).collect();
        want.push("none");
        assert_eq!(names, want);
        assert_eq!(
            ReferenceArg::from_str("glass", false).map(|r| r.0.map(|r| r.key)),
            Ok(Some("glass"))
        );
        assert_eq!(
            ReferenceArg::from_str("none", false),
            Ok(ReferenceArg(None))
        );
        assert!(ReferenceArg::from_str("steel", false).is_err());
    }
}
