//! The station's main-loop step with a small producer of its own: line checks, trigger gating, fill of
//! dropped lines, and the link's prioritised drops, all seen through the bytes on the serial line.

mod support;

use rebound_firmware::line::LineFault;
use rebound_firmware::producer::OutgoingRecord;
use rebound_firmware::station::{Activity, FaultPolicy, Station};
use support::probe::{Probe, Rec, decode};
use support::{Ev, MockBoard, board, finish, script};

type St = Station<Probe, 8, 16, 64>;

fn frame_rows(f: u32, h: u16) -> Vec<Vec<u16>> {
    (0..h)
        .map(|r| {
            (0..4)
                .map(|x| (f * 100 + u32::from(r) * 10 + x) as u16)
                .collect()
        })
        .collect()
}

/// Polls until the script is played and the link is empty; refills the serial budget every poll.
fn run(st: &mut St, b: &mut MockBoard) -> Vec<Activity> {
    let mut done = Vec::new();
    for _ in 0..100_000 {
        b.serial.refill();
        let a = st.poll(b);
        if matches!(a, Activity::FrameDone { .. }) {
            done.push(a);
        }
        if b.lines.is_empty() && st.link().queued() == 0 {
            return done;
        }
    }
    panic!("did not drain");
}

#[test]
fn clean_frames_reach_the_wire_exactly_and_drive_feeder_and_led() {
    let frames: Vec<_> = (10..13).map(|f| (f, frame_rows(f, 3))).collect();
    let mut b = board(script(&frames), usize::MAX, &[true; 3], &[true]);
    b.lines.stall = 3;
    let mut st = St::new(
        Probe {
            impact_every: 2,
            ..Probe::default()
        },
        4,
        3,
        FaultPolicy::Truncate,
    )
    .unwrap();
    let done = run(&mut st, &mut b);
    assert_eq!(done.len(), 3);
    assert!(
        done.iter()
            .all(|a| matches!(a, Activity::FrameDone { fault: None, .. }))
    );
    let (_, serial, feeder) = finish(b);
    assert_eq!(decode(&serial.bytes), st.producer().emitted);
    let seen: Vec<_> = st
        .producer()
        .rows_seen
        .iter()
        .map(|(_, r)| r.clone())
        .collect();
    let sent: Vec<_> = frames.iter().flat_map(|(_, rows)| rows.clone()).collect();
    assert_eq!(seen, sent);
    assert_eq!(feeder.set, vec![60_000]);
    assert_eq!(st.stats().frames_analysed, 3);
    assert_eq!(st.stats().rows_analysed, 9);
}

#[test]
fn trigger_gates_whole_frames_and_stops_the_feeder() {
    let frames: Vec<_> = (0..5).map(|f| (f, frame_rows(f, 2))).collect();
    let mut b = board(
        script(&frames),
        usize::MAX,
        &[false, true, true, false, false],
        &[true, false],
    );
    let mut st = St::new(Probe::default(), 4, 2, FaultPolicy::Truncate).unwrap();
    run(&mut st, &mut b);
    let frames_seen: Vec<u32> = st.producer().reports.iter().map(|r| r.frame).collect();
    assert_eq!(frames_seen, vec![1, 2]);
    assert_eq!(st.stats().frames_idle, 3);
    assert_eq!(st.stats().rows_discarded, 6);
    let (_, _, feeder) = finish(b);
    assert_eq!(feeder.set, vec![60_000]);
    assert_eq!(feeder.stops, 1);
    // Stopping ends the producer's sequence once.
    assert_eq!(st.producer().finishes, 1);
    assert_eq!(
        st.producer().emitted.last(),
        Some(&Rec::Impact { frame: u32::MAX })
    );
}

#[test]
fn fill_policy_fills_dropped_lines_and_flags_the_frame() {
    let mut ev = script(&[(1, frame_rows(1, 4))]);
    let lost = ev.remove(2); // row 1 of frame 1
    assert!(matches!(lost, Ev::Row(1, 1, _)));
    ev.extend(script(&[(2, frame_rows(2, 4))]));
    let mut b = board(ev, usize::MAX, &[true; 2], &[true]);
    let mut st = St::new(Probe::default(), 4, 4, FaultPolicy::Fill).unwrap();
    let done = run(&mut st, &mut b);
    assert_eq!(
        done,
        vec![
            Activity::FrameDone {
                frame: 1,
                fault: Some(LineFault::Dropped {
                    expected: 1,
                    got: 2
                })
            },
            Activity::FrameDone {
                frame: 2,
                fault: None
            },
        ]
    );
    let rows = frame_rows(1, 4);
    let seen: Vec<_> = st
        .producer()
        .rows_seen
        .iter()
        .filter(|(f, _)| *f == 1)
        .map(|(_, r)| r.clone())
        .collect();
    assert_eq!(
        seen,
        vec![
            rows[0].clone(),
            rows[0].clone(),
            rows[2].clone(),
            rows[3].clone()
        ]
    );
    assert_eq!(st.stats().rows_filled, 1);
    finish(b);
    let r = &st.producer().reports;
    assert_eq!((r[0].rows, r[1].rows), (4, 4));
}

#[test]
fn fill_policy_flags_repeats_missing_frame_end_and_overrun() {
    let mut ev = script(&[(1, frame_rows(1, 3))]);
    let dup = ev[2].clone();
    ev.insert(3, dup); // row 1 twice
    let mut f2 = script(&[(2, frame_rows(2, 3))]);
    f2.pop(); // frame 2 never ends
    ev.extend(f2);
    let mut f3 = script(&[(3, frame_rows(3, 3))]);
    f3.insert(2, Ev::Overrun);
    ev.extend(f3);
    ev.extend(script(&[(4, frame_rows(4, 3))]));
    let mut b = board(ev, usize::MAX, &[true; 4], &[true]);
    let mut st = St::new(Probe::default(), 4, 3, FaultPolicy::Fill).unwrap();
    let faults: Vec<_> = run(&mut st, &mut b)
        .into_iter()
        .map(|a| match a {
            Activity::FrameDone { fault, .. } => fault,
            _ => unreachable!(),
        })
        .collect();
    assert_eq!(
        faults,
        vec![
            Some(LineFault::Repeated { row: 1, last: 1 }),
            Some(LineFault::MissingFrameEnd),
            Some(LineFault::Source),
            None
        ]
    );
    finish(b);
    assert_eq!(st.stats().frames_faulty, 3);
    assert_eq!(st.stats().rows_discarded, 1);
    assert_eq!(st.producer().rows_seen.len(), 12);
}

#[test]
fn slow_link_drops_by_priority_and_every_drop_is_reported() {
    // 40 frames of 12 rows: 12 track points (11 bytes), one impact (47 bytes) and a summary (33
    // bytes) per frame, over a link that takes 4 bytes per line time: about a third gets through.
    let frames: Vec<_> = (0..40).map(|f| (f, frame_rows(f, 12))).collect();
    let mut b = board(script(&frames), 4, &[true; 40], &[true]);
    let mut st = St::new(
        Probe {
            impact_every: 1,
            ..Probe::default()
        },
        4,
        12,
        FaultPolicy::Truncate,
    )
    .unwrap();
    run(&mut st, &mut b);
    let (_, serial, _) = finish(b);
    let got = decode(&serial.bytes);
    let emitted = &st.producer().emitted;
    let class = |r: &Rec| r.priority().index();
    let mut produced = [0u32; 3];
    let mut received = [0u32; 3];
    emitted.iter().for_each(|r| produced[class(r)] += 1);
    got.iter().for_each(|r| received[class(r)] += 1);
    let dropped = st.link().stats().dropped.0;
    for c in 0..3 {
        assert_eq!(produced[c], received[c] + dropped[c], "class {c}");
    }
    // Priorities: track points went first; impacts were never dropped while anything lower was queued.
    assert!(dropped[0] > 100, "{dropped:?}");
    assert_eq!(dropped[2], 0, "{dropped:?}");
    // Every received record was produced, in order (the received list is a subsequence).
    let mut it = emitted.iter();
    assert!(got.iter().all(|g| it.any(|e| e == g)));
    // The per-summary counts add up to all drops reported so far, and the running total agrees.
    let reports = &st.producer().reports;
    let mut sum = [0u32; 3];
    for r in reports {
        for (s, d) in sum.iter_mut().zip(r.link_drops.0) {
            *s += d;
        }
        assert_eq!(sum, r.link_drops_total.0);
    }
    let last_summary = got.iter().rev().find_map(|r| match r {
        Rec::Summary { total, .. } => Some(*total),
        _ => None,
    });
    assert!(last_summary.unwrap().total() > 0);
}

#[test]
fn truncate_policy_ends_the_frame_at_the_fault_and_recovers() {
    // Frame 1 loses row 2, frame 2 repeats row 1, frame 3 has an overrun after row 0, frame 4 is clean.
    let mut ev = script(&[(1, frame_rows(1, 4))]);
    ev.remove(3);
    let mut f2 = script(&[(2, frame_rows(2, 4))]);
    let dup = f2[2].clone();
    f2.insert(3, dup);
    let mut f3 = script(&[(3, frame_rows(3, 4))]);
    f3.insert(2, Ev::Overrun);
    ev.extend(f2);
    ev.extend(f3);
    ev.extend(script(&[(4, frame_rows(4, 4))]));
    let mut b = board(ev, usize::MAX, &[true; 4], &[true]);
    let mut st = St::new(Probe::default(), 4, 4, FaultPolicy::Truncate).unwrap();
    let done = run(&mut st, &mut b);
    finish(b);
    assert_eq!(
        done,
        vec![
            Activity::FrameDone {
                frame: 1,
                fault: Some(LineFault::Dropped {
                    expected: 2,
                    got: 3
                })
            },
            Activity::FrameDone {
                frame: 2,
                fault: Some(LineFault::Repeated { row: 1, last: 1 })
            },
            Activity::FrameDone {
                frame: 3,
                fault: Some(LineFault::Source)
            },
            Activity::FrameDone {
                frame: 4,
                fault: None
            },
        ]
    );
    let rows: Vec<(u32, u16)> = st
        .producer()
        .reports
        .iter()
        .map(|r| (r.frame, r.rows))
        .collect();
    assert_eq!(rows, vec![(1, 2), (2, 2), (3, 1), (4, 4)]);
    // What was analysed is exactly the good prefix of each frame.
    let seen: Vec<_> = st
        .producer()
        .rows_seen
        .iter()
        .map(|(f, r)| (*f, r.clone()))
        .collect();
    let mut want = Vec::new();
    for (f, n) in [(1, 2), (2, 2), (3, 1), (4, 4)] {
        want.extend(frame_rows(f, 4).into_iter().take(n).map(|r| (f, r)));
    }
    assert_eq!(seen, want);
    // Discarded: frame 1 its row 3 (row 2 never came), frame 2 the repeat and rows 2 and 3,
    // frame 3 rows 1 to 3.
    assert_eq!(st.stats().rows_discarded, 1 + 3 + 3);
    assert_eq!(st.stats().frames_faulty, 3);
}
