//! Round trips and the corruption property of the wire format.

extern crate std;
use std::vec::Vec;

use super::*;
use proptest::prelude::*;

fn arb_velocities() -> impl Strategy<Value = Velocities> {
    (any::<i32>(), any::<i32>(), any::<i32>(), any::<i32>()).prop_map(|(a, b, c, d)| Velocities {
        v1x_q16: a,
        v1y_q16: b,
        v2x_q16: c,
        v2y_q16: d,
    })
}

fn arb_record() -> impl Strategy<Value = Record> {
    let frame = (
        any::<[u32; 5]>(),
        any::<[u16; 12]>(),
        any::<[u8; 2]>(),
        any::<[u16; 3]>(),
    )
        .prop_map(|(w, h, b, l)| {
            Record::Frame(FrameRecord {
                frame: w[0],
                threshold: h[0],
                polarity: b[0] & 1,
                flags: b[1],
                rows: h[1],
                blobs: h[2],
                runs_dropped: w[1],
                blobs_dropped: w[2],
                tracks_live: h[3],
                births: h[4],
                deaths: h[5],
                births_dropped: h[6],
                ambiguous: h[7],
                merges: h[8],
                group_overflow: h[9],
                impacts: h[10],
                blobs_unprocessed: w[3],
                bad_pixels: w[4],
                rejected_rows: h[11],
                abandoned_blobs: h[0] ^ h[1],
                link_dropped: l,
            })
        });
    let point = (any::<[u32; 4]>(), any::<[i32; 3]>(), any::<u8>()).prop_map(|(u, i, f)| {
        Record::TrackPoint(TrackPoint {
            track: u[0],
            frame: u[1],
            cx_q8: i[0],
            cy_q8: i[1],
            area: u[2],
            aspect_q16: u[3],
            orientation_mdeg: i[2],
            flags: f,
        })
    });
    let impact = (
        any::<[u32; 12]>(),
        any::<[i32; 6]>(),
        any::<[u8; 3]>(),
        any::<u16>(),
        arb_velocities(),
        arb_velocities(),
    )
        .prop_map(|(u, i, b, rej, mean, fit)| {
            Record::Impact(ImpactRecord {
                track: u[0],
                impact_frame: u[1],
                estimator: Estimator::from_u8(b[0] & 1).unwrap_or_default(),
                window: b[1],
                guard: b[2],
                reject: Reject(rej),
                substrate_y_q8: i[0],
                mean,
                fit,
                e_q16: u[2],
                en_q16: u[3],
                et_q16: u[4],
                theta1_mdeg: i[1],
                theta2_mdeg: i[2],
                dtheta_mdeg: i[3],
                omega2_q8: u[5],
                spin_pre_abs_q8: u[6],
                spin_pre_net_q8: i[4],
                area_mean_q8: u[7],
                area_cv_q16: u[8],
                aspect_mean_q16: u[9],
                aspect_cv_q16: u[10],
                samples: u[11],
                fit_points: i[5] as u32,
            })
        });
    prop_oneof![frame, point, impact]
}

fn encode_all(records: &[Record]) -> (Vec<u8>, Vec<core::ops::Range<usize>>) {
    let mut out = Vec::new();
    let mut spans = Vec::new();
    let mut buf = [0u8; MAX_ENCODED_LEN];
    for r in records {
        let n = encode(r, &mut buf).expect("buffer of MAX_ENCODED_LEN");
        spans.push(out.len()..out.len() + n);
        out.extend_from_slice(&buf[..n]);
    }
    (out, spans)
}

fn decode_all(bytes: &[u8]) -> (Vec<Record>, DecodeStats) {
    let mut d = Decoder::new();
    let mut got = Vec::new();
    d.feed(bytes, &mut |r| got.push(r));
    let stats = d.finish();
    (got, stats)
}

#[test]
fn body_lengths_match_the_documented_layout() {
    let mut buf = [0u8; 2 + MAX_BODY_LEN];
    let f = Record::Frame(FrameRecord::default()).write_payload(&mut buf);
    let t = Record::TrackPoint(TrackPoint::default()).write_payload(&mut buf);
    let i = Record::Impact(ImpactRecord::default()).write_payload(&mut buf);
    assert_eq!(
        (f, t, i),
        (
            2 + FRAME_BODY_LEN,
            2 + TRACK_POINT_BODY_LEN,
            2 + IMPACT_BODY_LEN
        )
    );
}

#[test]
fn small_buffer_is_an_error_and_mid_stream_start_is_counted() {
    let r = Record::TrackPoint(TrackPoint {
        track: 7,
        frame: 9,
        ..TrackPoint::default()
    });
    let mut small = [0u8; 10];
    assert_eq!(encode(&r, &mut small), Err(EncodeError::BufferTooSmall));
    let (bytes, spans) = encode_all(&[r, r, r]);
    // Join in the middle of the first record: it is dropped and counted, the others arrive.
    let (got, stats) = decode_all(&bytes[spans[0].start + 5..]);
    assert_eq!(got, std::vec![r, r]);
    assert_eq!(stats.dropped_frames, 1);
    assert_eq!(stats.records, 2);
    // Cut in half: the tail is counted at finish.
    let (got, stats) = decode_all(&bytes[..spans[2].start + 6]);
    assert_eq!(got.len(), 2);
    assert_eq!(stats.dropped_frames, 1);
    assert_eq!(stats.truncated, 1);
    assert!(stats.dropped_bytes >= 4);
}

/// A payload with a valid CRC, framed for the wire.
fn frame_payload(payload: &[u8]) -> Vec<u8> {
    let mut full = payload.to_vec();
    full.extend_from_slice(&super::wire::crc32_for_tests(payload).to_le_bytes());
    let mut enc = [0u8; MAX_ENCODED_LEN];
    let len = cobs::encode(&full, &mut enc[1..]);
    enc[..len + 2].to_vec()
}

#[test]
fn version_1_frame_records_decode_with_no_link_drops() {
    let r = FrameRecord {
        frame: 41,
        threshold: 500,
        polarity: 1,
        abandoned_blobs: 3,
        link_dropped: [7, 8, 9],
        ..FrameRecord::default()
    };
    let mut payload = [0u8; 2 + MAX_BODY_LEN];
    let n = Record::Frame(r).write_payload(&mut payload);
    assert_eq!(n, 2 + FRAME_BODY_LEN);
    // Version 1: the same body without the trailing link drops.
    payload[1] = 1;
    let v1 = frame_payload(&payload[..2 + FRAME_BODY_LEN_V1]);
    // A version-1 frame body of the version-2 length, and a version-2 body of the v1 length, are
    // refused.
    let v1_long = frame_payload(&payload[..n]);
    payload[1] = VERSION;
    let v2_short = frame_payload(&payload[..2 + FRAME_BODY_LEN_V1]);
    let v1_point = {
        let mut p = [0u8; 2 + MAX_BODY_LEN];
        let m = Record::TrackPoint(TrackPoint::default()).write_payload(&mut p);
        p[1] = 1;
        frame_payload(&p[..m])
    };
    let stream = [v1, v1_long, v2_short, v1_point].concat();
    let (got, stats) = decode_all(&stream);
    let want = FrameRecord {
        link_dropped: [0; 3],
        ..r
    };
    assert_eq!(
        got,
        std::vec![
            Record::Frame(want),
            Record::TrackPoint(TrackPoint::default())
        ]
    );
    assert_eq!(stats.dropped_frames, 2);
}

#[test]
fn polarity_code_has_one_definition() {
    use crate::threshold::{InvalidPolarity, Polarity};
    for p in [Polarity::DarkOnBright, Polarity::BrightOnDark] {
        assert_eq!(Polarity::try_from(u8::from(p)), Ok(p));
    }
    // The documented codes: 0 = dark on bright (the seed's), 1 = bright on dark.
    assert_eq!(u8::from(Polarity::DarkOnBright), 0);
    assert_eq!(Polarity::try_from(1), Ok(Polarity::BrightOnDark));
    assert_eq!(Polarity::try_from(2), Err(InvalidPolarity(2)));
    // Through the wire: a valid code survives, an invalid one is refused as a bad field.
    let good = FrameRecord {
        polarity: u8::from(Polarity::BrightOnDark),
        ..FrameRecord::default()
    };
    let mut payload = [0u8; 2 + MAX_BODY_LEN];
    let n = Record::Frame(good).write_payload(&mut payload);
    payload[2 + 6] = 2;
    let bad = frame_payload(&payload[..n]);
    let (ok, _) = encode_all(&[Record::Frame(good)]);
    let (got, stats) = decode_all(&[bad, ok].concat());
    assert_eq!(got, std::vec![Record::Frame(good)]);
    assert_eq!(stats.dropped_frames, 1);
    match got[0] {
        Record::Frame(f) => assert_eq!(f.polarity(), Ok(Polarity::BrightOnDark)),
        _ => unreachable!(),
    }
}

#[test]
fn wrong_version_and_long_garbage_are_counted() {
    let r = Record::Frame(FrameRecord::default());
    let mut payload = [0u8; 2 + MAX_BODY_LEN + 4];
    let n = r.write_payload(&mut payload);
    payload[1] = VERSION + 1;
    let crc = super::wire::crc32_for_tests(&payload[..n]);
    payload[n..n + 4].copy_from_slice(&crc.to_le_bytes());
    let mut enc = [0u8; MAX_ENCODED_LEN];
    let len = cobs::encode(&payload[..n + 4], &mut enc[1..]);
    let mut stream = enc[..len + 2].to_vec();
    stream.extend(std::iter::repeat_n(0x55u8, 1000));
    stream.push(0);
    let (good, _) = encode_all(&[r]);
    stream.extend_from_slice(&good);
    let (got, stats) = decode_all(&stream);
    assert_eq!(got, std::vec![r]);
    assert_eq!(stats.bad_version, 1);
    assert_eq!(stats.oversize, 1);
    assert_eq!(stats.dropped_frames, 2);
    assert_eq!(stats.dropped_bytes, (len + 1000) as u64);
}

#[derive(Clone, Debug)]
enum Damage {
    Flip { at: usize, xor: u8 },
    Insert { at: usize, byte: u8 },
    Delete { at: usize },
}

fn arb_damage() -> impl Strategy<Value = Damage> {
    prop_oneof![
        (any::<usize>(), 1u8..=255).prop_map(|(at, xor)| Damage::Flip { at, xor }),
        (any::<usize>(), any::<u8>()).prop_map(|(at, byte)| Damage::Insert { at, byte }),
        any::<usize>().prop_map(|at| Damage::Delete { at }),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn round_trip(records in proptest::collection::vec(arb_record(), 0..20)) {
        let (bytes, _) = encode_all(&records);
        let (got, stats) = decode_all(&bytes);
        prop_assert_eq!(&got, &records);
        prop_assert_eq!(stats.dropped_frames, 0);
    }

    /// Damage bytes of some records (and the gaps): every record whose own bytes are intact comes
    /// through in order, and no damaged one is accepted.
    #[test]
    fn corruption_loses_only_damaged_records(
        records in proptest::collection::vec(arb_record(), 1..16),
        damage in proptest::collection::vec(arb_damage(), 1..8),
        prefix in proptest::collection::vec(any::<u8>(), 0..8),
    ) {
        let (clean, spans) = encode_all(&records);
        let owner = |i: usize| spans.iter().position(|s| s.contains(&i));
        let mut at: std::collections::BTreeMap<usize, Vec<Damage>> = Default::default();
        for d in damage {
            let (Damage::Flip { at: p, .. } | Damage::Insert { at: p, .. } | Damage::Delete { at: p }) = d;
            at.entry(p % (clean.len() + 1)).or_default().push(d);
        }
        let mut damaged_rec = std::vec![false; records.len()];
        let mut stream: Vec<u8> = prefix.clone();
        for i in 0..=clean.len() {
            let mut byte = clean.get(i).copied();
            for d in at.get(&i).map(Vec::as_slice).unwrap_or(&[]) {
                match *d {
                    // Inserting before a record's first byte lands in the gap: harmless.
                    Damage::Insert { byte: b, .. } => {
                        stream.push(b);
                        if let Some(r) = owner(i) && spans[r].start != i {
                            damaged_rec[r] = true;
                        }
                    }
                    Damage::Flip { xor, .. } => {
                        if let Some(b) = byte.as_mut() {
                            *b ^= xor;
                        }
                        if let Some(r) = owner(i) {
                            damaged_rec[r] = true;
                        }
                    }
                    Damage::Delete { .. } => {
                        byte = None;
                        if let Some(r) = owner(i) {
                            damaged_rec[r] = true;
                        }
                    }
                }
            }
            stream.extend(byte);
        }
        let (got, stats) = decode_all(&stream);
        prop_assert!(
            in_order_with_only_damaged_missing(&records, &damaged_rec, &got),
            "records {records:?}\ndamaged {damaged_rec:?}\ngot {got:?}"
        );
        prop_assert_eq!(stats.records as usize, got.len());
    }
}

/// `got` is `records` in order with some damaged ones (and only damaged ones) left out. A damaged
/// record may still arrive if the damage missed its content (e.g. a deleted delimiter next to a
/// neighbour's); what arrives must equal an original.
fn in_order_with_only_damaged_missing(
    records: &[Record],
    damaged: &[bool],
    got: &[Record],
) -> bool {
    // ok[i][j]: records[i..] can produce got[j..].
    let (n, m) = (records.len(), got.len());
    let mut ok = std::vec![std::vec![false; m + 1]; n + 1];
    ok[n][m] = true;
    for i in (0..n).rev() {
        for j in (0..=m).rev() {
            let take = j < m && got[j] == records[i] && ok[i + 1][j + 1];
            let skip = damaged[i] && ok[i + 1][j];
            ok[i][j] = take || skip;
        }
    }
    ok[0][0]
}
