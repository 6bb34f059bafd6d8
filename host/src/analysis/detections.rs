//! `detections.csv` of `analyse frames --detections`: every blob of every frame, tracked or not,
//! the first list a PTV tool gives (one row per particle image and frame).
//!
//! Pixel-centre convention: pixel (i, j) (column i, row j, both from 0) has its centre at
//! x = i, y = j, so the first pixel's centre is at (0, 0) and its area spans -0.5..0.5; y points
//! down as the rows do. (Tools that put the first centre at 0.5, e.g. some that work in
//! pixel-edge coordinates, differ by half a pixel in x and y.) The same convention holds for
//! `tracks.csv` and for the records.
//!
//! The blobs are not in the record stream: a record per blob would triple what the firmware's
//! link sends at the paper's density (the link is sized for track points, impacts and frame
//! records), and on the host the list comes straight from the analyser's blobs of each frame.

use std::io::Write;

use rebound_shared::track::Observation;

/// Column names of `detections.csv`, after the comment lines.
pub const COLUMNS: [&str; 9] = [
    "frame",
    "x_px",
    "y_px",
    "area_px",
    "major_px",
    "minor_px",
    "orientation_deg",
    "aspect",
    "flags",
];

/// The blobs of a run, frame by frame, compactly (written out at the end with the analysis folder).
#[derive(Clone, Debug, Default)]
pub struct Detections {
    rows: Vec<(u32, Observation)>,
}

impl Detections {
    pub fn push_frame(&mut self, frame: u32, blobs: &[Observation]) {
        self.rows.extend(blobs.iter().map(|b| (frame, *b)));
    }

    pub fn len(&self) -> usize {
        self.rows.len()
    }

    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// Writes the column names and one line per detection (no comment lines, so a plain CSV reader
    /// takes it; the columns' meanings are in docs/columns.md).
    pub fn write(&self, mut w: impl Write) -> std::io::Result<()> {
        use crate::report::number::{push_int, push_milli, push_q};
        writeln!(w, "{}", COLUMNS.join(","))?;
        let mut line = Vec::with_capacity(128);
        for (frame, b) in &self.rows {
            let f = &b.features;
            line.clear();
            push_int(&mut line, *frame);
            line.push(b',');
            push_q(&mut line, i64::from(f.cx_q8), 8);
            line.push(b',');
            push_q(&mut line, i64::from(f.cy_q8), 8);
            line.push(b',');
            push_int(&mut line, f.area);
            line.push(b',');
            push_q(&mut line, i64::from(f.major_q8), 8);
            line.push(b',');
            push_q(&mut line, i64::from(f.minor_q8), 8);
            line.push(b',');
            push_milli(&mut line, i64::from(f.orientation_mdeg));
            line.push(b',');
            push_q(&mut line, i64::from(f.aspect_q16), 16);
            line.push(b',');
            push_int(&mut line, b.flags.0);
            line.push(b'\n');
            w.write_all(&line)?;
        }
        w.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rebound_shared::{BlobFeatures, BlobFlags};

    #[test]
    fn rows_have_the_columns_and_no_comment_lines() {
        let mut d = Detections::default();
        let obs = Observation {
            features: BlobFeatures {
                area: 9,
                cx_q8: 256 + 128,
                cy_q8: 0,
                major_q8: 512,
                minor_q8: 384,
                orientation_mdeg: -45_000,
                aspect_q16: 65536 * 4 / 3,
            },
            flags: BlobFlags(BlobFlags::TOUCHES_TOP),
        };
        d.push_frame(3, &[obs, obs]);
        d.push_frame(4, &[]);
        let mut out = Vec::new();
        d.write(&mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        // No comment lines: a plain CSV reader takes the file (the convention is in the docs).
        assert!(!text.contains('#'));
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], COLUMNS.join(","));
        assert_eq!(lines.len(), 3);
        assert_eq!(lines[1], "3,1.5,0,9,2,1.5,-45,1.3333282470703125,4");
        use crate::report::number::{push_milli, push_q};
        let f = |push: &dyn Fn(&mut Vec<u8>)| {
            let mut v = Vec::new();
            push(&mut v);
            String::from_utf8(v).unwrap()
        };
        assert_eq!(f(&|v| push_q(v, -1, 8)), "-0.00390625");
        assert_eq!(f(&|v| push_q(v, -256 * 3 - 64, 8)), "-3.25");
        assert_eq!(f(&|v| push_milli(v, -90)), "-0.09");
        assert_eq!(f(&|v| push_milli(v, 89_999)), "89.999");
        assert_eq!(
            f(&|v| push_q(v, i64::from(u32::MAX), 16)),
            "65535.9999847412109375"
        );
    }
}
