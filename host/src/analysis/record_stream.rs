//! Reading a record stream (a capture of the firmware's serial output, a file written by
//! `analyse frames --records`, or stdin) with the shared streaming decoder: every intact record is
//! kept, every damaged frame of bytes is counted by reason.

use std::collections::BTreeMap;
use std::io::{ErrorKind, Read, Write};

use rebound_shared::record::{DecodeStats, Decoder, MAX_ENCODED_LEN, Record, encode};
use thiserror::Error;

use crate::analysis::rows::RecordRows;

#[derive(Debug, Error)]
pub enum StreamError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: cannot encode record: {what}")]
    Encode { path: String, what: String },
}

/// The decoded records and what the decoder dropped.
#[derive(Clone, Debug, Default)]
pub struct Decoded {
    pub rows: RecordRows,
    pub stats: DecodeStats,
    /// Bytes read.
    pub bytes: u64,
}

/// Decode the whole of `input`; `name` is used in error messages. A read error is an error (the
/// records before it are lost with the result: a stream that cannot be read to its end is not
/// silently half-analysed); corrupt bytes are counted, never an error.
pub fn decode_stream(mut input: impl Read, name: &str) -> Result<Decoded, StreamError> {
    let mut decoder = Decoder::new();
    let mut rows = RecordRows::default();
    let mut buf = vec![0u8; 1 << 16];
    let mut bytes = 0u64;
    loop {
        let n = match input.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) if e.kind() == ErrorKind::Interrupted => continue,
            Err(source) => {
                return Err(StreamError::Io {
                    path: name.to_string(),
                    source,
                });
            }
        };
        bytes += n as u64;
        decoder.feed(buf.get(..n).unwrap_or(&[]), &mut |r| rows.push(&r));
    }
    let stats = decoder.finish();
    Ok(Decoded { rows, stats, bytes })
}

/// The decoder's drops as `summary.json` counts (only the non-zero ones), prefixed `stream_`.
pub fn stream_drops(s: &DecodeStats) -> BTreeMap<String, u64> {
    [
        ("stream_frames", s.dropped_frames),
        ("stream_bytes", s.dropped_bytes),
        ("stream_oversize", s.oversize),
        ("stream_cobs", s.cobs_errors),
        ("stream_crc", s.crc_errors),
        ("stream_unknown_tag", s.unknown_tag),
        ("stream_bad_version", s.bad_version),
        ("stream_bad_layout", s.bad_layout),
        ("stream_truncated", s.truncated),
    ]
    .into_iter()
    .filter(|(_, v)| *v > 0)
    .map(|(k, v)| (k.to_string(), v))
    .collect()
}

/// One line for people: records kept and what was dropped.
pub fn describe_stats(s: &DecodeStats, bytes: u64) -> String {
    let mut text = format!("{} records from {bytes} bytes", s.records);
    if s.truncated > 0 {
        text += &format!(
            "; the last {} frame is cut (no closing delimiter)",
            s.truncated
        );
    }
    if s.dropped_frames > 0 {
        text += &format!(
            "; dropped {} damaged frames ({} bytes: oversize {}, cobs {}, crc {}, unknown tag {}, bad version {}, bad layout {})",
            s.dropped_frames,
            s.dropped_bytes,
            s.oversize,
            s.cobs_errors,
            s.crc_errors,
            s.unknown_tag,
            s.bad_version,
            s.bad_layout
        );
    }
    text
}

/// Writes records as a stream (what the firmware sends), for `analyse frames --records`.
#[derive(Debug)]
pub struct StreamWriter<W: Write> {
    out: W,
    name: String,
    buf: [u8; MAX_ENCODED_LEN],
}

impl<W: Write> StreamWriter<W> {
    pub fn new(out: W, name: &str) -> Self {
        Self {
            out,
            name: name.to_string(),
            buf: [0; MAX_ENCODED_LEN],
        }
    }

    pub fn write(&mut self, r: &Record) -> Result<(), StreamError> {
        let n = encode(r, &mut self.buf).map_err(|e| StreamError::Encode {
            path: self.name.clone(),
            what: e.to_string(),
        })?;
        self.out
            .write_all(self.buf.get(..n).unwrap_or(&[]))
            .map_err(|source| StreamError::Io {
                path: self.name.clone(),
                source,
            })
    }

    pub fn finish(mut self) -> Result<W, StreamError> {
        self.out.flush().map_err(|source| StreamError::Io {
            path: self.name.clone(),
            source,
        })?;
        Ok(self.out)
    }
}

#[cfg(test)]
mod tests {
    use rebound_shared::record::{FrameRecord, ImpactRecord, TrackPoint};

    use super::*;

    fn records() -> Vec<Record> {
        let mut v = Vec::new();
        for f in 0..40u32 {
            v.push(Record::Frame(FrameRecord {
                frame: f,
                threshold: 500,
                blobs: 1,
                rows: 384,
                ..FrameRecord::default()
            }));
            v.push(Record::TrackPoint(TrackPoint {
                track: 1,
                frame: f,
                cx_q8: 100 * 256,
                cy_q8: (10 + 3 * f as i32) * 256,
                area: 53,
                aspect_q16: 90_000,
                ..TrackPoint::default()
            }));
            if f % 10 == 9 {
                v.push(Record::Impact(ImpactRecord {
                    track: f,
                    impact_frame: f,
                    window: 25,
                    guard: 1,
                    e_q16: 30_000,
                    en_q16: 25_000,
                    ..ImpactRecord::default()
                }));
            }
        }
        v
    }

    /// The stream and the byte range of each record in it.
    fn stream(recs: &[Record]) -> (Vec<u8>, Vec<std::ops::Range<usize>>) {
        let mut w = StreamWriter::new(Vec::new(), "mem");
        let mut ranges = Vec::new();
        let mut at = 0;
        for r in recs {
            w.write(r).unwrap();
            let len = w.out.len();
            ranges.push(at..len);
            at = len;
        }
        (w.finish().unwrap(), ranges)
    }

    fn decoded_records(bytes: &[u8]) -> (Vec<Record>, DecodeStats) {
        let mut d = Decoder::new();
        let mut out = Vec::new();
        d.feed(bytes, &mut |r| out.push(r));
        (out, d.finish())
    }

    #[test]
    fn clean_stream_round_trips_into_rows() {
        let recs = records();
        let (bytes, _) = stream(&recs);
        let d = decode_stream(&bytes[..], "clean.bin").unwrap();
        assert_eq!(d.stats.records, recs.len() as u64);
        assert_eq!(d.stats.dropped_frames, 0);
        assert_eq!(d.rows.frames.len(), 40);
        assert_eq!(d.rows.tracks.len(), 40);
        assert_eq!(d.rows.impacts.len(), 4);
        assert_eq!(d.bytes, bytes.len() as u64);
        assert!(stream_drops(&d.stats).is_empty());
    }

    #[test]
    fn flipped_bytes_lose_only_the_records_they_hit() {
        let recs = records();
        let (mut bytes, ranges) = stream(&recs);
        let hit = [5usize, 17, 60];
        for &k in &hit {
            let r = &ranges[k];
            bytes[r.start + (r.end - r.start) / 2] ^= 0x5a;
        }
        let (got, stats) = decoded_records(&bytes);
        let want: Vec<Record> = recs
            .iter()
            .enumerate()
            .filter(|(i, _)| !hit.contains(i))
            .map(|(_, r)| *r)
            .collect();
        assert_eq!(got, want);
        assert!(stats.dropped_frames >= hit.len() as u64, "{stats:?}");
        let d = decode_stream(&bytes[..], "flipped.bin").unwrap();
        let drops = stream_drops(&d.stats);
        assert!(drops["stream_frames"] >= 3, "{drops:?}");
        assert!(describe_stats(&d.stats, d.bytes).contains("dropped"));
    }

    #[test]
    fn stream_cut_in_half_keeps_every_whole_record() {
        let recs = records();
        let (bytes, ranges) = stream(&recs);
        let cut = bytes.len() / 2 + 7;
        for (part, keep) in [(&bytes[..cut], true), (&bytes[cut..], false)] {
            let d = decode_stream(part, "half.bin").unwrap();
            let whole = ranges
                .iter()
                .filter(|r| if keep { r.end <= cut } else { r.start >= cut })
                .count() as u64;
            assert_eq!(d.stats.records, whole);
            // The record cut in two is counted as dropped in each half.
            assert_eq!(d.stats.dropped_frames, 1, "{:?}", d.stats);
        }
    }

    #[test]
    fn read_errors_name_the_input() {
        struct Broken;
        impl Read for Broken {
            fn read(&mut self, _: &mut [u8]) -> std::io::Result<usize> {
                Err(std::io::Error::other("device gone"))
            }
        }
        let err = decode_stream(Broken, "/dev/ttyACM0").unwrap_err();
        assert!(
            err.to_string().contains("/dev/ttyACM0") && err.to_string().contains("device gone")
        );
    }

    #[test]
    fn garbage_is_counted_not_fatal() {
        let text = b"hello\0this is not a record stream\0\0\x01\x02\x03";
        let d = decode_stream(&text[..], "notes.txt").unwrap();
        assert_eq!(d.stats.records, 0);
        assert_eq!(d.stats.dropped_frames, 3);
    }
}
