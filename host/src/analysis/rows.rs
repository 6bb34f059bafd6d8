//! Decoded analyser records (`rebound_shared::record`) as host rows in SI and paper units.
//!
//! The shared analyser works in pixels and frames (fixed point); here they become m/s, degrees and
//! rev/s with the scale (px/mm) and frame rate given once in [`Units`]. The derived values of an
//! impact (e, en, et, theta1, theta2, dtheta) are taken as the analyser computed them, with the
//! estimator it was configured for; the other estimator's e and en are added as extra columns.

use std::io::Write;

use rebound_shared::record::{
    Estimator, FrameRecord, ImpactRecord, LINK_FRAMES, LINK_IMPACTS, LINK_TRACK_POINTS,
    RATIO_UNDEFINED, Record, Reject, TrackPoint, Velocities,
};
use rebound_shared::threshold::Polarity;
use serde::Serialize;

use crate::collisions::{CollisionRow, CollisionTable, CollisionsError};
use crate::experiment::{GRAVITY, JIANG2019};

/// Camera scale and frame rate (defaults: Table 1 of the paper).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Units {
    pub scale_px_per_mm: f64,
    pub frame_rate_hz: f64,
}

impl Default for Units {
    fn default() -> Self {
        Self {
            scale_px_per_mm: JIANG2019.scale_px_per_mm,
            frame_rate_hz: JIANG2019.frame_rate_hz,
        }
    }
}

impl Units {
    /// Speed in m/s of a q16 pixel-per-frame value.
    pub fn speed_m_s(&self, q16_px_per_frame: f64) -> f64 {
        q16_px_per_frame / 65536.0 * self.frame_rate_hz / (self.scale_px_per_mm * 1000.0)
    }
    /// Rotational frequency omega/(2 pi) in 1/s of a rate in 1/256 milli-degree per frame.
    pub fn rev_per_s(&self, q8_mdeg_per_frame: f64) -> f64 {
        q8_mdeg_per_frame / 256.0 / 1000.0 * self.frame_rate_hz / 360.0
    }
    /// Gravity in q16 pixel per frame^2 for the shared tracker.
    pub fn gravity_q16(&self) -> i32 {
        let px_per_frame2 = GRAVITY * self.scale_px_per_mm * 1000.0 / self.frame_rate_hz.powi(2);
        (px_per_frame2 * 65536.0).round() as i32
    }
    /// A rotational frequency (rev/s) as the shared analyser's rate unit, 1/256 mdeg per frame
    /// (e.g. for `ImpactConfig::pre_spin_max_q8`).
    pub fn spin_rate_q8(&self, rev_per_s: f64) -> u32 {
        (rev_per_s * 360.0 / self.frame_rate_hz * 1000.0 * 256.0)
            .round()
            .max(0.0) as u32
    }
    /// Set the camera-dependent values of an analyser configuration: gravity of the tracker and
    /// the pre-impact rotation limit (`pre_spin_max_rev_s`, the paper's analysis: 50 rev/s).
    pub fn apply(
        &self,
        cfg: &mut rebound_shared::analyser::AnalyserConfig,
        pre_spin_max_rev_s: f64,
    ) {
        cfg.tracker.gravity_q16 = self.gravity_q16();
        cfg.impact.pre_spin_max_q8 = self.spin_rate_q8(pre_spin_max_rev_s);
    }
}

fn ratio(q16: u32) -> f64 {
    if q16 == RATIO_UNDEFINED {
        f64::NAN
    } else {
        f64::from(q16) / 65536.0
    }
}

/// The impact's velocities of one estimator in m/s: (v1, v1n, v1t, v2, v2n, v2t) with n = |vy| and
/// t = vx signed along x (to the right).
pub fn velocities_si(v: &Velocities, u: &Units) -> [f64; 6] {
    let s = |q: i32| u.speed_m_s(f64::from(q));
    let (v1x, v1y, v2x, v2y) = (s(v.v1x_q16), s(v.v1y_q16), s(v.v2x_q16), s(v.v2y_q16));
    [
        v1x.hypot(v1y),
        v1y.abs(),
        v1x,
        v2x.hypot(v2y),
        v2y.abs(),
        v2x,
    ]
}

/// e and en of one estimator's velocities (NaN when v1 is zero, or when the window after the
/// impact gave no velocity: the shared analyser leaves those at 0, which means unknown here).
pub fn e_en(v: &Velocities, u: &Units) -> (f64, f64) {
    if v.v2x_q16 == 0 && v.v2y_q16 == 0 {
        return (f64::NAN, f64::NAN);
    }
    let [v1, v1n, _, v2, v2n, _] = velocities_si(v, u);
    let div = |a: f64, b: f64| if b > 0.0 { a / b } else { f64::NAN };
    (div(v2, v1), div(v2n, v1n))
}

/// The rejection reasons of an impact as `name;name` (empty when qualified).
pub fn reject_reasons(r: Reject) -> String {
    Reject::NAMES
        .iter()
        .enumerate()
        .filter(|(i, _)| r.contains(1 << i))
        .map(|(_, n)| *n)
        .collect::<Vec<_>>()
        .join(";")
}

pub fn estimator_name(e: Estimator) -> &'static str {
    match e {
        Estimator::WindowMean => "mean",
        Estimator::Fit => "fit",
    }
}

/// One `collisions.csv` row of an impact record.
pub fn collision_row(r: &ImpactRecord, u: &Units) -> CollisionRow {
    let chosen = match r.estimator {
        Estimator::WindowMean => &r.mean,
        Estimator::Fit => &r.fit,
    };
    let [mut v1, mut v1n, mut v1t, mut v2, mut v2n, mut v2t] = velocities_si(chosen, u);
    let deg = |m: i32| f64::from(m) / 1000.0;
    let (mut theta1, mut theta2, mut dtheta) =
        (deg(r.theta1_mdeg), deg(r.theta2_mdeg), deg(r.dtheta_mdeg));
    let nan = f64::NAN;
    // A window that gave no velocity (the shared analyser leaves e undefined and the velocities
    // at 0): what it would have measured is unknown, not zero.
    if r.e_q16 == RATIO_UNDEFINED && chosen.v2x_q16 == 0 && chosen.v2y_q16 == 0 {
        (v2, v2n, v2t, theta2, dtheta) = (nan, nan, nan, nan, nan);
    }
    if r.e_q16 == RATIO_UNDEFINED && chosen.v1x_q16 == 0 && chosen.v1y_q16 == 0 {
        (v1, v1n, v1t, theta1, dtheta) = (nan, nan, nan, nan, nan);
    }
    CollisionRow {
        track: u64::from(r.track),
        impact_frame: u64::from(r.impact_frame),
        e: ratio(r.e_q16),
        en: ratio(r.en_q16),
        et: ratio(r.et_q16),
        omega2: u.rev_per_s(f64::from(r.omega2_q8)),
        theta1,
        theta2,
        dtheta,
        v1,
        v1n,
        v1t,
        v2,
        v2n,
        v2t,
        area_cv: ratio(r.area_cv_q16),
        aspect_cv: ratio(r.aspect_cv_q16),
        qualified: r.reject.is_qualified(),
        omega1: u.rev_per_s(f64::from(r.spin_pre_net_q8)).abs(),
        aspect: f64::from(r.aspect_mean_q16) / 65536.0,
    }
}

/// Extra columns [`collision_table`] appends after the base ones.
pub const COLLISION_EXTRA_COLUMNS: [&str; 9] = [
    "reject_reason",
    "estimator",
    "e_mean",
    "en_mean",
    "e_fit",
    "en_fit",
    "omega1_rev_s",
    "area_px",
    "aspect",
];

/// A `collisions.csv` table of impact records, with [`COLLISION_EXTRA_COLUMNS`]: the reasons of a
/// rejection, the estimator used, both estimators' e and en, |net spin before impact| (rev/s), the mean area (px) and mean aspect ratio over the track.
pub fn collision_table(
    impacts: &[ImpactRecord],
    u: &Units,
) -> Result<CollisionTable, CollisionsError> {
    let mut t = CollisionTable::from_rows(impacts.iter().map(|r| collision_row(r, u)).collect());
    let col = |f: &dyn Fn(&ImpactRecord) -> String| impacts.iter().map(f).collect::<Vec<_>>();
    let fmt = crate::collisions::format_value;
    let columns: [Vec<String>; 9] = [
        col(&|r| reject_reasons(r.reject)),
        col(&|r| estimator_name(r.estimator).to_string()),
        col(&|r| fmt(e_en(&r.mean, u).0)),
        col(&|r| fmt(e_en(&r.mean, u).1)),
        col(&|r| fmt(e_en(&r.fit, u).0)),
        col(&|r| fmt(e_en(&r.fit, u).1)),
        col(&|r| fmt(u.rev_per_s(f64::from(r.spin_pre_net_q8)).abs())),
        col(&|r| fmt(f64::from(r.area_mean_q8) / 256.0)),
        col(&|r| fmt(f64::from(r.aspect_mean_q16) / 65536.0)),
    ];
    for (name, values) in COLLISION_EXTRA_COLUMNS.iter().zip(columns) {
        t.push_column(name, values)?;
    }
    Ok(t)
}

/// One row of `tracks.csv`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TrackRow {
    #[serde(rename = "particle")]
    pub track: u64,
    pub frame: u64,
    pub x_px: f64,
    pub y_px: f64,
    pub area_px: f64,
    pub aspect: f64,
    pub orientation_deg: f64,
}

/// Header of `tracks.csv` (docs/architecture.md, "tracks.csv, frames.csv").
pub const TRACK_COLUMNS: [&str; 7] = [
    "particle",
    "frame",
    "x_px",
    "y_px",
    "area_px",
    "aspect",
    "orientation_deg",
];

impl From<&TrackPoint> for TrackRow {
    fn from(p: &TrackPoint) -> Self {
        Self {
            track: u64::from(p.track),
            frame: u64::from(p.frame),
            x_px: f64::from(p.cx_q8) / 256.0,
            y_px: f64::from(p.cy_q8) / 256.0,
            area_px: f64::from(p.area),
            aspect: f64::from(p.aspect_q16) / 65536.0,
            orientation_deg: f64::from(p.orientation_mdeg) / 1000.0,
        }
    }
}

/// Write `tracks.csv` (header [`TRACK_COLUMNS`]). The text of every value is `format!("{x}")`'s
/// (as the other CSV files), written through [`crate::report::number`]: a dense recording has
/// tens of thousands of points per second of film, and `core::fmt` was most of the command's time.
pub fn write_tracks(rows: &[TrackRow], mut w: impl Write) -> Result<(), csv::Error> {
    use crate::report::number::{push_f64, push_int};
    let mut line = Vec::with_capacity(128);
    line.extend_from_slice(TRACK_COLUMNS.join(",").as_bytes());
    line.push(b'\n');
    w.write_all(&line)?;
    for r in rows {
        line.clear();
        push_int(&mut line, r.track);
        line.push(b',');
        push_int(&mut line, r.frame);
        for x in [r.x_px, r.y_px, r.area_px, r.aspect, r.orientation_deg] {
            line.push(b',');
            push_f64(&mut line, x);
        }
        line.push(b'\n');
        w.write_all(&line)?;
    }
    w.flush()?;
    Ok(())
}

/// A frame summary for reports (counters as the analyser gave them).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct FrameRow {
    pub frame: u64,
    pub threshold: u16,
    /// "dark" (on a bright back-light, the paper's) or "bright" particles.
    pub polarity: &'static str,
    pub blobs: u32,
    pub runs_dropped: u32,
    pub blobs_dropped: u32,
    pub blobs_unprocessed: u32,
    pub bad_pixels: u32,
    pub rejected_rows: u32,
    pub abandoned_blobs: u32,
    pub tracks_live: u32,
    pub births: u32,
    pub deaths: u32,
    pub births_dropped: u32,
    pub ambiguous: u32,
    pub merges: u32,
    pub group_overflow: u32,
    pub impacts: u32,
    /// Records the sender dropped on its link since its previous frame record, by kind.
    pub link_dropped_track_points: u32,
    pub link_dropped_impacts: u32,
    pub link_dropped_frames: u32,
}

impl From<&FrameRecord> for FrameRow {
    fn from(f: &FrameRecord) -> Self {
        Self {
            frame: u64::from(f.frame),
            threshold: f.threshold,
            polarity: match f.polarity() {
                Ok(Polarity::DarkOnBright) => "dark",
                Ok(Polarity::BrightOnDark) => "bright",
                // The decoder refuses other codes; only a record built in memory can have one.
                Err(_) => "invalid",
            },
            blobs: u32::from(f.blobs),
            runs_dropped: f.runs_dropped,
            blobs_dropped: f.blobs_dropped,
            blobs_unprocessed: f.blobs_unprocessed,
            bad_pixels: f.bad_pixels,
            rejected_rows: u32::from(f.rejected_rows),
            abandoned_blobs: u32::from(f.abandoned_blobs),
            tracks_live: u32::from(f.tracks_live),
            births: u32::from(f.births),
            deaths: u32::from(f.deaths),
            births_dropped: u32::from(f.births_dropped),
            ambiguous: u32::from(f.ambiguous),
            merges: u32::from(f.merges),
            group_overflow: u32::from(f.group_overflow),
            impacts: u32::from(f.impacts),
            link_dropped_track_points: u32::from(f.link_dropped[LINK_TRACK_POINTS]),
            link_dropped_impacts: u32::from(f.link_dropped[LINK_IMPACTS]),
            link_dropped_frames: u32::from(f.link_dropped[LINK_FRAMES]),
        }
    }
}

/// Totals over frame summaries (for `summary.json`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct FrameTotals {
    pub frames: u64,
    pub blobs: u64,
    pub runs_dropped: u64,
    pub blobs_dropped: u64,
    pub blobs_unprocessed: u64,
    pub bad_pixels: u64,
    pub rejected_rows: u64,
    pub abandoned_blobs: u64,
    pub births: u64,
    pub deaths: u64,
    pub births_dropped: u64,
    pub ambiguous: u64,
    pub merges: u64,
    pub group_overflow: u64,
    pub impacts: u64,
    pub link_dropped_track_points: u64,
    pub link_dropped_impacts: u64,
    pub link_dropped_frames: u64,
}

impl FrameTotals {
    pub fn add(&mut self, f: &FrameRow) {
        self.frames += 1;
        self.blobs += u64::from(f.blobs);
        self.runs_dropped += u64::from(f.runs_dropped);
        self.blobs_dropped += u64::from(f.blobs_dropped);
        self.blobs_unprocessed += u64::from(f.blobs_unprocessed);
        self.bad_pixels += u64::from(f.bad_pixels);
        self.rejected_rows += u64::from(f.rejected_rows);
        self.abandoned_blobs += u64::from(f.abandoned_blobs);
        self.births += u64::from(f.births);
        self.deaths += u64::from(f.deaths);
        self.births_dropped += u64::from(f.births_dropped);
        self.ambiguous += u64::from(f.ambiguous);
        self.merges += u64::from(f.merges);
        self.group_overflow += u64::from(f.group_overflow);
        self.impacts += u64::from(f.impacts);
        self.link_dropped_track_points += u64::from(f.link_dropped_track_points);
        self.link_dropped_impacts += u64::from(f.link_dropped_impacts);
        self.link_dropped_frames += u64::from(f.link_dropped_frames);
    }
}

/// Records sorted by kind, in arrival order; feed it every decoded or emitted record.
#[derive(Clone, Debug, Default)]
pub struct RecordRows {
    pub impacts: Vec<ImpactRecord>,
    pub tracks: Vec<TrackRow>,
    pub frames: Vec<FrameRow>,
    pub totals: FrameTotals,
    /// Every blob of every frame (`analyse frames --detections`), written as `detections.csv`.
    pub detections: Option<crate::analysis::detections::Detections>,
}

impl RecordRows {
    pub fn push(&mut self, r: &Record) {
        match r {
            Record::Frame(f) => {
                let row = FrameRow::from(f);
                self.totals.add(&row);
                self.frames.push(row);
            }
            Record::TrackPoint(p) => self.tracks.push(TrackRow::from(p)),
            Record::Impact(i) => self.impacts.push(*i),
        }
    }

    /// Rejected impacts counted by reason name (an impact with two reasons counts in both).
    pub fn rejected_by_reason(&self) -> Vec<(&'static str, u64)> {
        Reject::NAMES
            .iter()
            .enumerate()
            .map(|(i, name)| {
                let n = self.impacts.iter().filter(|r| r.reject.contains(1 << i));
                (*name, n.count() as u64)
            })
            .collect()
    }

    pub fn collision_table(&self, u: &Units) -> Result<CollisionTable, CollisionsError> {
        collision_table(&self.impacts, u)
    }
}

#[cfg(test)]
mod tests;
