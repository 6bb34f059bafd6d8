//! A small record producer for the station tests: a track point per row, an impact every few
//! frames, a summary per frame carrying the station's report; and its byte format.

use rebound_firmware::feeder::FrameObservation;
use rebound_firmware::link::{DropCounts, Priority};
use rebound_firmware::producer::{FrameReport, OutgoingRecord, RecordProducer};

/// A record of the test producer; encoded as `[len, tag, payload...]`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Rec {
    Row {
        frame: u32,
        row: u16,
        sum: u32,
    },
    Summary {
        frame: u32,
        rows: u16,
        faulty: bool,
        drops: DropCounts,
        total: DropCounts,
    },
    Impact {
        frame: u32,
    },
}

impl OutgoingRecord for Rec {
    fn priority(&self) -> Priority {
        match self {
            Rec::Row { .. } => Priority::TrackPoint,
            Rec::Summary { .. } => Priority::FrameSummary,
            Rec::Impact { .. } => Priority::Impact,
        }
    }
    fn encode_into(&self, out: &mut [u8]) -> Option<usize> {
        let mut v = vec![0u8];
        match self {
            Rec::Row { frame, row, sum } => {
                v.push(1);
                v.extend(frame.to_le_bytes());
                v.extend(row.to_le_bytes());
                v.extend(sum.to_le_bytes());
            }
            Rec::Summary {
                frame,
                rows,
                faulty,
                drops,
                total,
            } => {
                v.push(2);
                v.extend(frame.to_le_bytes());
                v.extend(rows.to_le_bytes());
                v.push(u8::from(*faulty));
                for c in drops.0.iter().chain(total.0.iter()) {
                    v.extend(c.to_le_bytes());
                }
            }
            Rec::Impact { frame } => {
                v.push(3);
                v.extend(frame.to_le_bytes());
                v.extend([0xAA; 40]);
            }
        }
        v[0] = v.len() as u8;
        out.get_mut(..v.len())?.copy_from_slice(&v);
        Some(v.len())
    }
}

pub fn decode(bytes: &[u8]) -> Vec<Rec> {
    let mut out = Vec::new();
    let mut i = 0;
    let u32at = |b: &[u8], at: usize| u32::from_le_bytes(b[at..at + 4].try_into().unwrap());
    while i < bytes.len() {
        let b = &bytes[i..i + bytes[i] as usize];
        out.push(match b[1] {
            1 => Rec::Row {
                frame: u32at(b, 2),
                row: u16::from_le_bytes([b[6], b[7]]),
                sum: u32at(b, 8),
            },
            2 => Rec::Summary {
                frame: u32at(b, 2),
                rows: u16::from_le_bytes([b[6], b[7]]),
                faulty: b[8] == 1,
                drops: DropCounts([u32at(b, 9), u32at(b, 13), u32at(b, 17)]),
                total: DropCounts([u32at(b, 21), u32at(b, 25), u32at(b, 29)]),
            },
            3 => Rec::Impact { frame: u32at(b, 2) },
            t => panic!("bad tag {t}"),
        });
        i += b.len();
    }
    out
}

/// Emits a track point per row and, every `impact_every` frames, an impact; logs what it saw.
#[derive(Debug, Default)]
pub struct Probe {
    pub impact_every: u32,
    pub frame: u32,
    pub row: u16,
    pub rows_seen: Vec<(u32, Vec<u16>)>,
    pub emitted: Vec<Rec>,
    pub reports: Vec<FrameReport>,
    pub finishes: u32,
}

impl RecordProducer for Probe {
    type Record = Rec;
    fn begin_frame(&mut self, frame: u32) {
        self.frame = frame;
        self.row = 0;
    }
    fn push_row<F: FnMut(&Rec)>(&mut self, row: &[u16], sink: &mut F) {
        self.rows_seen.push((self.frame, row.to_vec()));
        let r = Rec::Row {
            frame: self.frame,
            row: self.row,
            sum: row.iter().map(|&p| u32::from(p)).sum(),
        };
        self.row += 1;
        self.emitted.push(r.clone());
        sink(&r);
    }
    fn end_frame<F: FnMut(&Rec)>(
        &mut self,
        report: &FrameReport,
        sink: &mut F,
    ) -> FrameObservation {
        self.reports.push(*report);
        if self.impact_every > 0 && report.frame.is_multiple_of(self.impact_every) {
            let r = Rec::Impact {
                frame: report.frame,
            };
            self.emitted.push(r.clone());
            sink(&r);
        }
        let s = Rec::Summary {
            frame: report.frame,
            rows: report.rows,
            faulty: report.fault.is_some(),
            drops: report.link_drops,
            total: report.link_drops_total,
        };
        self.emitted.push(s.clone());
        sink(&s);
        FrameObservation {
            frame: report.frame,
            blobs: report.rows,
            faulty: report.fault.is_some(),
            ..FrameObservation::default()
        }
    }
    fn finish<F: FnMut(&Rec)>(&mut self, sink: &mut F) {
        self.finishes += 1;
        let r = Rec::Impact { frame: u32::MAX };
        self.emitted.push(r.clone());
        sink(&r);
    }
}
