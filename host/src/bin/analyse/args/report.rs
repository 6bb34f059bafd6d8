//! Flags shared by the subcommands that write an analysis folder (`frames`, `records`).

use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::Args;
use rebound_host::analysis::output::ReportOptions;
use rebound_host::analysis::records::Units;
use rebound_host::report::{REFERENCES, Reference, TrendConfig};

#[derive(Debug, Args)]
pub struct UnitArgs {
    /// Camera frame rate in frames per second (the paper's camera: 5000).
    #[arg(long, default_value_t = 5000.0)]
    pub frame_rate: f64,
    /// Image scale in pixels per millimetre (the paper's optics: 28.4).
    #[arg(long, default_value_t = 28.4)]
    pub scale: f64,
}

impl UnitArgs {
    pub fn units(&self) -> Result<Units> {
        if !(self.frame_rate.is_finite() && self.frame_rate > 0.0) {
            bail!(
                "--frame-rate must be a positive number, got {}",
                self.frame_rate
            );
        }
        if !(self.scale.is_finite() && self.scale > 0.0) {
            bail!("--scale must be a positive number, got {}", self.scale);
        }
        Ok(Units {
            scale_px_per_mm: self.scale,
            frame_rate_hz: self.frame_rate,
        })
    }
}

#[derive(Debug, Args)]
pub struct ReportArgs {
    /// Output folder (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Bins of the trends en/e against omega2 and dtheta (equal width over the data's range).
    #[arg(long, default_value_t = 10)]
    pub bins: usize,
    /// Bins with fewer impacts are left out of the trends and fits.
    #[arg(long, default_value_t = 5)]
    pub min_bin_count: usize,
    /// Published figures to print beside ours: tablet, glass or none.
    #[arg(long, default_value = "tablet")]
    pub reference: String,
    /// Do not draw the plots.
    #[arg(long)]
    pub no_plots: bool,
}

impl ReportArgs {
    pub fn options(&self) -> Result<ReportOptions> {
        if self.bins == 0 {
            bail!("--bins must be at least 1");
        }
        let reference: Option<&'static Reference> = match self.reference.as_str() {
            "none" => None,
            key => match Reference::by_key(key) {
                Some(r) => Some(r),
                None => bail!(
                    "--reference {key}: unknown (choose none, {})",
                    REFERENCES.map(|r| r.key).join(", ")
                ),
            },
        };
        Ok(ReportOptions {
            trend: TrendConfig {
                bins: self.bins,
                min_count: self.min_bin_count,
            },
            reference,
            no_plots: self.no_plots,
        })
    }
}
