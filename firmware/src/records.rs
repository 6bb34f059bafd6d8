//! The shared record format on the link: priorities of the record kinds and their wire encoding.

use rebound_shared::record::{
    self, LINK_FRAMES, LINK_IMPACTS, LINK_TRACK_POINTS, MAX_ENCODED_LEN, Record,
};

use crate::link::{DropCounts, Priority};
use crate::producer::OutgoingRecord;

/// Link drops as a frame record holds them (`FrameRecord::link_dropped`, saturating).
pub fn to_link_dropped(d: &DropCounts) -> [u16; 3] {
    let sat = |p: Priority| u16::try_from(d.get(p)).unwrap_or(u16::MAX);
    let mut out = [0u16; 3];
    out[LINK_TRACK_POINTS] = sat(Priority::TrackPoint);
    out[LINK_IMPACTS] = sat(Priority::Impact);
    out[LINK_FRAMES] = sat(Priority::FrameSummary);
    out
}

/// The link drops a frame record reports, by link priority class.
pub fn from_link_dropped(l: &[u16; 3]) -> DropCounts {
    let mut d = DropCounts::default();
    d.0[Priority::TrackPoint.index()] = u32::from(l[LINK_TRACK_POINTS]);
    d.0[Priority::Impact.index()] = u32::from(l[LINK_IMPACTS]);
    d.0[Priority::FrameSummary.index()] = u32::from(l[LINK_FRAMES]);
    d
}

/// Bytes of one link slot: the longest encoded record, delimiters included.
pub const SLOT_LEN: usize = MAX_ENCODED_LEN;

impl OutgoingRecord for Record {
    fn priority(&self) -> Priority {
        match self {
            Record::TrackPoint(_) => Priority::TrackPoint,
            Record::Frame(_) => Priority::FrameSummary,
            Record::Impact(_) => Priority::Impact,
        }
    }

    fn encode_into(&self, out: &mut [u8]) -> Option<usize> {
        record::encode(self, out).ok()
    }

    fn carried_drops(&self) -> DropCounts {
        match self {
            Record::Frame(f) => from_link_dropped(&f.link_dropped),
            _ => DropCounts::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::link::RecordLink;
    use rebound_shared::record::{Decoder, FrameRecord, ImpactRecord, TrackPoint};

    struct Sink(heapless::Vec<u8, 2048>);
    impl embedded_hal_nb::serial::ErrorType for Sink {
        type Error = core::convert::Infallible;
    }
    impl embedded_hal_nb::serial::Write<u8> for Sink {
        fn write(&mut self, b: u8) -> embedded_hal_nb::nb::Result<(), Self::Error> {
            self.0
                .push(b)
                .map_err(|_| embedded_hal_nb::nb::Error::WouldBlock)
        }
        fn flush(&mut self) -> embedded_hal_nb::nb::Result<(), Self::Error> {
            Ok(())
        }
    }

    #[test]
    fn every_record_kind_fits_a_slot_and_decodes() {
        let recs = [
            Record::Frame(FrameRecord {
                frame: 3,
                rows: 384,
                ..FrameRecord::default()
            }),
            Record::TrackPoint(TrackPoint {
                track: 1,
                frame: 3,
                cx_q8: -5,
                ..TrackPoint::default()
            }),
            Record::Impact(ImpactRecord {
                track: 1,
                e_q16: u32::MAX,
                ..ImpactRecord::default()
            }),
        ];
        let mut link = RecordLink::<4, SLOT_LEN>::new();
        let mut buf = [0u8; SLOT_LEN];
        for r in &recs {
            let n = r.encode_into(&mut buf).unwrap();
            link.enqueue(r.priority(), &buf[..n]);
        }
        let mut w = Sink(heapless::Vec::new());
        link.pump(&mut w).unwrap();
        let mut dec = Decoder::new();
        let mut got: heapless::Vec<Record, 4> = heapless::Vec::new();
        dec.feed(&w.0, &mut |r| {
            let _ = got.push(r);
        });
        assert_eq!(&got[..], &recs[..]);
        assert_eq!(dec.stats().dropped_frames, 0);
    }
}
