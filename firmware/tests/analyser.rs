//! The firmware with the shared analyser, proven against the analyser run directly: synthetic
//! frames go line by line through the station and a mock serial link, the bytes are decoded with
//! the shared `Decoder`, and the records must be exactly those `Analyser` gives on the same frames
//! (`analyse frames` runs that same `Analyser`). Then a slow link and corrupted lines.

mod support;

use rebound_firmware::deploy::{self, BoardAnalyser, BoardStation};
use rebound_firmware::link::{LinkStats, Priority};
use rebound_firmware::pattern::{PatternConfig, TestPattern};
use rebound_firmware::producer::OutgoingRecord;
use rebound_firmware::records::from_link_dropped;
use rebound_firmware::station::{FaultPolicy, StationStats};
use rebound_shared::FrameSummary;
use rebound_shared::analyser::AnalyserConfig;
use rebound_shared::record::{DecodeStats, Decoder, FrameRecord, Record};
use support::{Faulty, Inject, board_with, finish};

type Pattern = TestPattern<{ deploy::WIDTH }, 64>;

const FRAMES: u32 = 80;

fn pattern() -> Pattern {
    Pattern::new(PatternConfig::jiang2019(40, 2019), 0).unwrap()
}

fn config() -> AnalyserConfig {
    let p = pattern();
    deploy::board_config(p.config().width, p.config().height)
}

/// The analyser fed directly: frames `0..FRAMES`, then the end of the sequence.
fn reference() -> Vec<Record> {
    let mut p = pattern();
    let mut an = BoardAnalyser::new(config()).unwrap();
    let mut row = vec![0u16; usize::from(p.config().width)];
    let mut out = Vec::new();
    for _ in 0..FRAMES {
        an.begin_frame(p.frame());
        for r in 0..p.config().height {
            p.render_row(r, &mut row);
            an.push_row(&row, &mut |rec| out.push(*rec)).unwrap();
        }
        an.end_frame(&mut |rec| out.push(*rec));
        p.advance();
    }
    an.finish(&mut |rec| out.push(*rec));
    out
}

struct Run {
    records: Vec<Record>,
    decode: DecodeStats,
    station: StationStats,
    link: LinkStats,
    /// Link drops after the last frame record was made (no summary left to report them).
    unreported: [u32; 3],
}

/// The firmware: frames `0..FRAMES` acquired, frame `FRAMES` with the trigger released (which ends
/// the sequence), over a link taking `per_poll` bytes per poll.
fn firmware(policy: FaultPolicy, per_poll: usize, inject: Vec<Inject>) -> Run {
    let lines = Faulty::new(pattern(), FRAMES, inject);
    let mut levels = vec![true; FRAMES as usize];
    levels.push(false);
    let mut b = board_with(lines, per_poll, &levels, &[true, false]);
    let mut st: BoardStation = deploy::station_with(config(), policy).unwrap();
    let mut polls = 0u64;
    while !(b.lines.is_done() && st.link().queued() == 0) {
        b.serial.refill();
        st.poll(&mut b);
        polls += 1;
        assert!(polls < 10_000_000, "did not drain");
    }
    let (_, serial, feeder) = finish(b);
    assert_eq!(feeder.set, vec![60_000]);
    assert_eq!(feeder.stops, 1);
    let mut dec = Decoder::new();
    let mut records = Vec::new();
    dec.feed(&serial.bytes, &mut |r| records.push(r));
    Run {
        records,
        decode: dec.finish(),
        station: *st.stats(),
        link: *st.link().stats(),
        unreported: st.link().pending_drops().0,
    }
}

fn count(records: &[Record]) -> [u32; 3] {
    let mut c = [0u32; 3];
    records.iter().for_each(|r| c[r.priority().index()] += 1);
    c
}

fn frame_records(records: &[Record]) -> Vec<FrameRecord> {
    records
        .iter()
        .filter_map(|r| match r {
            Record::Frame(f) => Some(*f),
            _ => None,
        })
        .collect()
}

/// Track points of one frame as (frame, cx, cy, area, aspect, orientation), sorted.
fn points(records: &[Record], frame: u32) -> Vec<(i32, i32, u32, u32, i32)> {
    let mut v: Vec<_> = records
        .iter()
        .filter_map(|r| match r {
            Record::TrackPoint(t) if t.frame == frame => {
                Some((t.cx_q8, t.cy_q8, t.area, t.aspect_q16, t.orientation_mdeg))
            }
            _ => None,
        })
        .collect();
    v.sort_unstable();
    v
}

#[test]
fn firmware_records_equal_the_analyser_on_the_same_frames() {
    let want = reference();
    let got = firmware(FaultPolicy::Truncate, usize::MAX, Vec::new());
    let [points, frames, impacts] = count(&want);
    eprintln!("reference: {points} track points, {frames} frame records, {impacts} impacts");
    // The workload is not trivial: tracks, every frame, impacts.
    assert!(points > 1000, "{points} track points");
    assert_eq!(frames, FRAMES);
    assert!(impacts >= 3, "{impacts} impacts");
    assert_eq!(got.decode.dropped_frames, 0);
    assert_eq!(got.link.dropped.total(), 0);
    assert_eq!(got.station.frames_analysed, FRAMES);
    assert_eq!(got.records.len(), want.len());
    assert_eq!(got.records, want);
}

#[test]
fn slow_link_drops_whole_records_by_priority_and_counts_them() {
    let want = reference();
    // One byte per poll, i.e. per line: about 390 bytes per frame for ~40 track points (37 bytes
    // each), a frame record (63) and the odd impact (124).
    let got = firmware(FaultPolicy::Truncate, 1, Vec::new());
    let (produced, received, dropped) = (count(&want), count(&got.records), got.link.dropped.0);
    // What the decoded frame records say was lost, by kind.
    let mut reported = [0u32; 3];
    for f in frame_records(&got.records) {
        let d = from_link_dropped(&f.link_dropped);
        reported.iter_mut().zip(d.0).for_each(|(r, d)| *r += d);
    }
    eprintln!(
        "dropped {dropped:?}, reported {reported:?}, unreported {:?}",
        got.unreported
    );
    for c in Priority::ALL {
        let i = c.index();
        assert_eq!(produced[i], received[i] + dropped[i], "{c:?}");
        // Every drop is reported once, in a frame record, except those after the last one.
        assert_eq!(
            produced[i] - received[i],
            reported[i] + got.unreported[i],
            "{c:?}"
        );
    }
    assert!(reported[Priority::TrackPoint.index()] > 0);
    assert!(
        dropped[Priority::TrackPoint.index()] > produced[0] / 2,
        "{dropped:?}"
    );
    assert_eq!(dropped[Priority::Impact.index()], 0, "{dropped:?}");
    assert_eq!(dropped[Priority::FrameSummary.index()], 0, "{dropped:?}");
    // Whole records only: the decoder saw no damaged frame, and what arrived is what the analyser
    // made, in its order (frame records differ only by the link drops they carry).
    assert_eq!(got.decode.dropped_frames, 0);
    let no_link = |r: &Record| match r {
        Record::Frame(f) => Record::Frame(FrameRecord {
            link_dropped: [0; 3],
            ..*f
        }),
        other => *other,
    };
    let mut it = want.iter();
    assert!(got.records.iter().all(|g| it.any(|w| *w == no_link(g))));
}

const BROKEN: [u32; 3] = [30, 40, 50];

/// Two dropped lines and a repeated one. Frames 30 and 50 are cut below some particles; frame 40
/// is cut after its first row, so what arrived holds only back-light: the front end holds the
/// threshold (`THRESHOLD_HELD`) instead of taking one that splits the noise.
fn corrupted() -> Vec<Inject> {
    vec![
        Inject::Drop {
            frame: 30,
            row: 200,
        },
        Inject::Drop { frame: 40, row: 1 },
        Inject::Repeat {
            frame: 50,
            row: 300,
        },
    ]
}

#[test]
fn corrupted_lines_truncate_and_flag_the_frame_and_the_next_frames_recover() {
    let want = reference();
    let got = firmware(FaultPolicy::Truncate, usize::MAX, corrupted());
    assert_eq!(got.station.frames_faulty, 3);
    let (w, g) = (frame_records(&want), frame_records(&got.records));
    assert_eq!(g.len(), FRAMES as usize);
    for (w, g) in w.iter().zip(&g) {
        let truncated = g.flags & FrameSummary::TRUNCATED != 0;
        match g.frame {
            30 => assert!(truncated && g.rows == 200, "{g:?}"),
            40 => {
                assert!(truncated && g.rows == 1 && g.blobs == 0, "{g:?}");
                assert!(g.flags & FrameSummary::THRESHOLD_HELD != 0, "{g:?}");
            }
            50 => assert!(truncated && g.rows == 301, "{g:?}"),
            f => {
                assert!(!truncated && g.rows == 384, "{g:?}");
                // The front end is back to exactly the reference from the next frame on.
                assert_eq!(
                    (g.blobs, g.runs_dropped, g.polarity),
                    (w.blobs, w.runs_dropped, w.polarity)
                );
                // The threshold comes from the previous frame's histogram.
                if f.checked_sub(1).is_none_or(|p| !BROKEN.contains(&p)) {
                    assert_eq!(g.threshold, w.threshold, "frame {f}");
                }
                assert_eq!(points(&got.records, f), points(&want, f), "frame {f}");
            }
        }
    }
    // A truncated frame measures fewer particles than the full one.
    assert!(points(&got.records, 30).len() < points(&want, 30).len());
}

#[test]
fn fill_policy_keeps_the_frame_geometry_through_corrupted_lines() {
    let want = reference();
    let got = firmware(FaultPolicy::Fill, usize::MAX, corrupted());
    assert_eq!(got.station.frames_faulty, 3);
    assert_eq!(got.station.rows_filled, 2);
    assert_eq!(got.station.rows_discarded, 1 + 384);
    let g = frame_records(&got.records);
    assert!(
        g.iter()
            .all(|f| f.rows == 384 && f.flags & FrameSummary::TRUNCATED == 0)
    );
    // A repeated line is dropped, so frame 50 and everything after it is as the reference, except
    // where the filled line of frame 30 cut through a particle (frame 40's, a copy of its
    // particle-free first row, changes nothing).
    for f in 0..FRAMES {
        if f != 30 {
            assert_eq!(points(&got.records, f), points(&want, f), "frame {f}");
        }
    }
}
