//! The one vocabulary of every CSV file `analyse` writes: each column's name, unit and meaning,
//! and the names earlier versions used for it (read with a note, written never).
//!
//! Units sit in the column names (`v1_m_s`, `omega2_rev_s`, `contact_time_us`), so a plain
//! `pandas.read_csv` gives named, self-describing columns; a name without a unit suffix is a
//! count, an index, a ratio, a flag or text. docs/columns.md is this table in prose form, and a
//! test keeps the two identical; another test checks every CSV the commands write against it.

/// One column of the vocabulary.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Column {
    pub name: &'static str,
    /// The unit, or `-` for counts, indices, ratios, flags and text.
    pub unit: &'static str,
    pub meaning: &'static str,
    /// The files that have it.
    pub files: &'static str,
    /// Names earlier versions wrote for it (accepted when reading, with a note).
    pub old: &'static [&'static str],
}

const fn c(
    name: &'static str,
    unit: &'static str,
    meaning: &'static str,
    files: &'static str,
    old: &'static [&'static str],
) -> Column {
    Column {
        name,
        unit,
        meaning,
        files,
        old,
    }
}

const IMPACTS: &str = "collisions, gt_particles";
const FRAMES: &str = "frames";

/// Every column of every CSV file, grouped by the files that have it.
pub const VOCABULARY: &[Column] = &[
    // The particle and the impact.
    c(
        "particle",
        "-",
        "particle index: the analyser's track id (measured) or the simulated particle's index (DEM, render); the same particle has the same index in every file of a run",
        "collisions, gt_particles, gt_frames, tracks, contacts",
        &["track"],
    ),
    c(
        "impact_frame",
        "-",
        "frame of the impact (0 in a DEM batch, which has no frames)",
        "collisions, gt_particles, contacts",
        &[],
    ),
    c(
        "e",
        "-",
        "coefficient of restitution |v2|/|v1|",
        IMPACTS,
        &[],
    ),
    c("en", "-", "normal COR v2n/v1n", IMPACTS, &[]),
    c(
        "et",
        "-",
        "tangential COR |v2t|/|v1t| (NaN when v1t = 0)",
        IMPACTS,
        &[],
    ),
    c(
        "omega2_rev_s",
        "rev/s",
        "|spin about the optical axis| after impact, omega/(2 pi)",
        IMPACTS,
        &["omega2"],
    ),
    c(
        "theta1_deg",
        "deg",
        "impact angle atan(|v1t|/v1n)",
        IMPACTS,
        &["theta1"],
    ),
    c(
        "theta2_deg",
        "deg",
        "rebound angle atan(|v2t|/v2n)",
        IMPACTS,
        &["theta2"],
    ),
    c(
        "dtheta_deg",
        "deg",
        "|theta2 - theta1|",
        IMPACTS,
        &["dtheta"],
    ),
    c(
        "v1_m_s",
        "m/s",
        "impact speed in the camera plane",
        IMPACTS,
        &["v1"],
    ),
    c(
        "v1n_m_s",
        "m/s",
        "|normal impact velocity|",
        IMPACTS,
        &["v1n"],
    ),
    c(
        "v1t_m_s",
        "m/s",
        "tangential impact velocity, signed along the image x axis (to the right)",
        IMPACTS,
        &["v1t"],
    ),
    c(
        "v2_m_s",
        "m/s",
        "rebound speed in the camera plane",
        IMPACTS,
        &["v2"],
    ),
    c(
        "v2n_m_s",
        "m/s",
        "|normal rebound velocity|",
        IMPACTS,
        &["v2n"],
    ),
    c(
        "v2t_m_s",
        "m/s",
        "tangential rebound velocity, signed along the image x axis",
        IMPACTS,
        &["v2t"],
    ),
    c(
        "area_cv",
        "-",
        "cv of the silhouette area over the track (fraction; NaN for the DEM, which has no silhouette)",
        IMPACTS,
        &[],
    ),
    c(
        "aspect_cv",
        "-",
        "cv of the silhouette aspect ratio over the track (fraction)",
        IMPACTS,
        &[],
    ),
    c(
        "qualified",
        "-",
        "1 when the impact passes qualification (and, in the DEM, finished), else 0",
        IMPACTS,
        &[],
    ),
    // Measured impacts (frames, records, simulate --observe lens|camera).
    c(
        "reject_reason",
        "-",
        "why the impact is not qualified: the reasons' names joined by `;` (a set of flags, empty when qualified)",
        "collisions",
        &["rejected", "reason"],
    ),
    c(
        "estimator",
        "-",
        "velocity estimator of the base columns: `mean` (window mean, the paper's) or `fit`",
        "collisions (frames)",
        &[],
    ),
    c(
        "e_mean",
        "-",
        "e of the window-mean estimator (NaN when a window gave no velocity)",
        "collisions (frames)",
        &[],
    ),
    c(
        "en_mean",
        "-",
        "en of the window-mean estimator",
        "collisions (frames)",
        &[],
    ),
    c(
        "e_fit",
        "-",
        "e of the gravity-and-drag fit",
        "collisions (frames)",
        &[],
    ),
    c(
        "en_fit",
        "-",
        "en of the gravity-and-drag fit",
        "collisions (frames)",
        &[],
    ),
    c(
        "omega1_rev_s",
        "rev/s",
        "|net spin about the optical axis before impact|, omega/(2 pi) (the pre-rotation qualification tests it)",
        "collisions",
        &["omega1_net", "omega1"],
    ),
    c(
        "area_px",
        "px",
        "mean silhouette area over the track (collisions), the blob's area (tracks, detections, gt_frames)",
        "collisions (frames), tracks, detections, gt_frames",
        &[],
    ),
    c(
        "aspect",
        "-",
        "silhouette aspect ratio Lmajor/Lminor (mean over the track in collisions)",
        "collisions, tracks, detections, gt_frames",
        &[],
    ),
    // DEM values (simulate, render's truth).
    c("e_3d", "-", "3-D COR |v2|/|v1|", IMPACTS, &[]),
    c(
        "spin_3d_rev_s",
        "rev/s",
        "|3-D spin| after impact, |omega|/(2 pi)",
        IMPACTS,
        &["spin_3d"],
    ),
    c(
        "omega2_x_rev_s",
        "rev/s",
        "spin after impact about x, omega_x/(2 pi)",
        IMPACTS,
        &["omega2_x"],
    ),
    c(
        "omega2_y_rev_s",
        "rev/s",
        "spin after impact about y",
        IMPACTS,
        &["omega2_y"],
    ),
    c(
        "omega2_z_rev_s",
        "rev/s",
        "spin after impact about z (the optical axis)",
        IMPACTS,
        &["omega2_z"],
    ),
    c(
        "v1z_m_s",
        "m/s",
        "impact velocity along the optical axis",
        IMPACTS,
        &["v1z"],
    ),
    c(
        "v2z_m_s",
        "m/s",
        "rebound velocity along the optical axis",
        IMPACTS,
        &["v2z"],
    ),
    c(
        "contact_spheres",
        "-",
        "clump parts touching the wall during the impact (their radii: contacts.csv)",
        IMPACTS,
        &[],
    ),
    c(
        "max_simultaneous",
        "-",
        "most parts touching at once",
        IMPACTS,
        &[],
    ),
    c(
        "contact_episodes",
        "-",
        "separate contact episodes of the impact",
        IMPACTS,
        &[],
    ),
    c("contact_time_us", "us", "total contact time", IMPACTS, &[]),
    c(
        "finished",
        "-",
        "1 when the impact finished within the step budget",
        IMPACTS,
        &[],
    ),
    c("dt_us", "us", "DEM time step used", IMPACTS, &[]),
    c(
        "energy_gain",
        "-",
        "1 when the impact gained kinetic energy even at the finest time step (not qualified)",
        "collisions (simulate --observe none)",
        &[],
    ),
    // The measurement lens's ideal values beside the measured ones.
    c(
        "e_ideal",
        "-",
        "e of the ideal camera (the DEM's camera-plane value)",
        "collisions (simulate --observe camera)",
        &[],
    ),
    c(
        "en_ideal",
        "-",
        "en of the ideal camera",
        "collisions (simulate --observe camera)",
        &[],
    ),
    c(
        "omega2_ideal_rev_s",
        "rev/s",
        "omega2 of the ideal camera",
        "collisions (simulate --observe camera)",
        &["omega2_ideal"],
    ),
    c(
        "dtheta_ideal_deg",
        "deg",
        "dtheta of the ideal camera",
        "collisions (simulate --observe camera)",
        &["dtheta_ideal"],
    ),
    c(
        "v1_ideal_m_s",
        "m/s",
        "v1 of the ideal camera",
        "collisions (simulate --observe camera)",
        &["v1_ideal"],
    ),
    c(
        "window_w_px",
        "px",
        "width of the lens's render window",
        "collisions (simulate --observe camera)",
        &[],
    ),
    c(
        "window_h_px",
        "px",
        "height of the lens's render window",
        "collisions (simulate --observe camera)",
        &[],
    ),
    c(
        "dz_touch_mm",
        "mm",
        "distance from the focal plane at the contact",
        "collisions (simulate --observe camera)",
        &[],
    ),
    c(
        "dz_max_mm",
        "mm",
        "largest distance from the focal plane over the measured frames",
        "collisions (simulate --observe camera)",
        &[],
    ),
    c(
        "shape_area_cv",
        "-",
        "cv of the shape's projected area over the frames (the shape's share of area_cv)",
        "collisions (simulate --observe camera)",
        &[],
    ),
    c(
        "shape_aspect_cv",
        "-",
        "cv of the shape's projected aspect ratio over the frames",
        "collisions (simulate --observe camera)",
        &[],
    ),
    // render's truth.
    c(
        "impact",
        "-",
        "impact number of the particle (0 = first bounce)",
        "gt_particles",
        &[],
    ),
    c(
        "z_mm",
        "mm",
        "distance from the focal plane (at the contact in gt_particles)",
        "gt_particles, gt_frames",
        &[],
    ),
    c(
        "blur_px",
        "px",
        "blur radius of the thin lens at that distance",
        "gt_particles, gt_frames",
        &[],
    ),
    c(
        "in_view",
        "-",
        "1 when the impact is inside the recorded frames and the image",
        "gt_particles",
        &[],
    ),
    // Positions.
    c(
        "frame",
        "-",
        "frame index (0 = first file)",
        "tracks, frames, detections, gt_frames",
        &[],
    ),
    c(
        "x_px",
        "px",
        "centroid x, image x to the right; the first pixel's centre is at 0",
        "tracks, detections, gt_frames",
        &[],
    ),
    c(
        "y_px",
        "px",
        "centroid y, image y down",
        "tracks, detections, gt_frames",
        &[],
    ),
    c(
        "orientation_deg",
        "deg",
        "major axis from +x, in (-90, 90]",
        "tracks, detections, gt_frames",
        &[],
    ),
    c(
        "major_px",
        "px",
        "semi-major axis of the equivalent ellipse",
        "detections",
        &[],
    ),
    c(
        "minor_px",
        "px",
        "semi-minor axis of the equivalent ellipse",
        "detections",
        &[],
    ),
    c(
        "flags",
        "-",
        "bits: 1 left, 2 right, 4 top, 8 bottom border touched, 16 incomplete (a capacity overflow)",
        "detections",
        &[],
    ),
    // Per-frame counters.
    c(
        "threshold",
        "grey level",
        "the frame's threshold",
        FRAMES,
        &[],
    ),
    c(
        "polarity",
        "-",
        "`dark` (particles on a bright back-light, the paper's) or `bright`",
        FRAMES,
        &[],
    ),
    c("blobs", "-", "blobs detected", FRAMES, &[]),
    c(
        "runs_dropped",
        "-",
        "runs lost to a full run table",
        FRAMES,
        &[],
    ),
    c(
        "blobs_dropped",
        "-",
        "blobs lost to a full blob table",
        FRAMES,
        &[],
    ),
    c(
        "blobs_unprocessed",
        "-",
        "blobs left unmeasured",
        FRAMES,
        &[],
    ),
    c(
        "bad_pixels",
        "-",
        "pixels outside the bit depth",
        FRAMES,
        &[],
    ),
    c(
        "rejected_rows",
        "-",
        "rows refused (too many runs)",
        FRAMES,
        &[],
    ),
    c(
        "abandoned_blobs",
        "-",
        "blobs abandoned at a capacity limit",
        FRAMES,
        &[],
    ),
    c(
        "tracks_live",
        "-",
        "open tracks after the frame",
        FRAMES,
        &[],
    ),
    c("births", "-", "tracks started", FRAMES, &[]),
    c("deaths", "-", "tracks ended", FRAMES, &[]),
    c(
        "births_dropped",
        "-",
        "tracks not started (track table full)",
        FRAMES,
        &[],
    ),
    c(
        "ambiguous",
        "-",
        "detections with more than one candidate track",
        FRAMES,
        &[],
    ),
    c(
        "merges",
        "-",
        "blobs taken as two touching particles",
        FRAMES,
        &[],
    ),
    c(
        "group_overflow",
        "-",
        "association groups over capacity",
        FRAMES,
        &[],
    ),
    c("impacts", "-", "impacts found", FRAMES, &[]),
    c(
        "link_dropped_track_points",
        "-",
        "track points the sender dropped on its link since its previous frame record",
        FRAMES,
        &[],
    ),
    c(
        "link_dropped_impacts",
        "-",
        "impacts the sender dropped on its link",
        FRAMES,
        &[],
    ),
    c(
        "link_dropped_frames",
        "-",
        "frame records the sender dropped on its link",
        FRAMES,
        &[],
    ),
    // Lists, one row per item.
    c(
        "contact",
        "-",
        "number of the contacting clump part within its impact (0, 1, ...)",
        "contacts",
        &[],
    ),
    c(
        "contact_radius_um",
        "um",
        "radius of that part",
        "contacts",
        &["contact_radii_um"],
    ),
    // Shapes.
    c(
        "x_m",
        "m",
        "sphere centre x in the particle frame",
        "clump",
        &["x"],
    ),
    c("y_m", "m", "sphere centre y", "clump", &["y"]),
    c("z_m", "m", "sphere centre z", "clump", &["z"]),
    c("r_m", "m", "sphere radius", "clump", &["r"]),
];

/// The column of `name`, by its current name.
pub fn column(name: &str) -> Option<&'static Column> {
    VOCABULARY.iter().find(|c| c.name == name)
}

/// The current name of a column an earlier version wrote as `old` (`None` when `old` is not a
/// former name). A former name that is also a current name (none today) stays itself.
pub fn renamed(old: &str) -> Option<&'static str> {
    if column(old).is_some() {
        return None;
    }
    VOCABULARY
        .iter()
        .find(|c| c.old.contains(&old))
        .map(|c| c.name)
}

/// The column of an observable in `collisions.csv` (`omega2` -> `omega2_rev_s`; unit-less ones
/// keep their name). Statistics and measured tables (summary.json, `[measured.X]`) name the
/// observables without units.
pub fn of_observable(observable: &str) -> &str {
    VOCABULARY
        .iter()
        .find(|c| c.old.contains(&observable) && column(observable).is_none())
        .map_or(observable, |c| c.name)
}

/// The note to print for a CSV file whose header has an earlier version's column names (read as
/// the current ones), or `None` (current names, or the file cannot be read: its reader reports that).
pub fn legacy_note(path: &std::path::Path) -> Option<String> {
    use std::io::BufRead;
    let file = std::fs::File::open(path).ok()?;
    let mut first = String::new();
    std::io::BufReader::new(file).read_line(&mut first).ok()?;
    let names: Vec<&str> = first.trim_end().split(',').map(str::trim).collect();
    let old: Vec<String> = names
        .iter()
        .filter_map(|n| {
            renamed(n)
                .filter(|new| !names.contains(new))
                .map(|new| format!("{n} -> {new}"))
        })
        .collect();
    (!old.is_empty()).then(|| {
        format!(
            "note: {} has an earlier version's column names, read as the current ones ({})",
            path.display(),
            old.join(", ")
        )
    })
}

/// The markdown table of docs/columns.md (between its marker lines).
pub fn markdown_table() -> String {
    let mut out =
        String::from("| column | unit | meaning | files | earlier name |\n|---|---|---|---|---|\n");
    for c in VOCABULARY {
        let old = c
            .old
            .iter()
            .map(|o| format!("`{o}`"))
            .collect::<Vec<_>>()
            .join(", ");
        // A `|` inside a cell (|v2|/|v1|) would end it.
        out.push_str(&format!(
            "| `{}` | {} | {} | {} | {} |\n",
            c.name,
            c.unit,
            c.meaning.replace('|', "\\|"),
            c.files,
            old
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_old_names_map_to_one_column() {
        for (i, a) in VOCABULARY.iter().enumerate() {
            assert!(
                VOCABULARY[i + 1..].iter().all(|b| b.name != a.name),
                "{} twice",
                a.name
            );
            for o in a.old {
                assert_eq!(renamed(o), Some(a.name), "{o}");
            }
        }
        assert_eq!(renamed("e"), None);
        assert_eq!(of_observable("omega2"), "omega2_rev_s");
        assert_eq!(of_observable("dtheta"), "dtheta_deg");
        assert_eq!(of_observable("e"), "e");
    }

    #[test]
    fn docs_columns_md_is_this_table() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/columns.md");
        let mut doc = std::fs::read_to_string(path).expect("docs/columns.md");
        let begin = "<!-- columns:begin -->\n";
        let end = "<!-- columns:end -->";
        let (Some(a), Some(b)) = (doc.find(begin), doc.find(end)) else {
            panic!("docs/columns.md lacks its marker lines");
        };
        if std::env::var_os("REBOUND_UPDATE_GOLDEN").is_some() {
            doc.replace_range(a + begin.len()..b, &markdown_table());
            std::fs::write(path, &doc).unwrap();
        }
        let (a, b) = (doc.find(begin).unwrap(), doc.find(end).unwrap());
        let table = &doc[a + begin.len()..b];
        if table != markdown_table() {
            panic!(
                "docs/columns.md differs from host/src/columns.rs; rewrite it with \
                 REBOUND_UPDATE_GOLDEN=1 cargo test -p rebound-host columns:: and review the diff"
            );
        }
    }
}
