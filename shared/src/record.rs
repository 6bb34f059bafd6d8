//! Records: what the analyser reports, in a versioned little-endian fixed layout.
//!
//! Every record travels as one frame on the wire (see [`wire`]):
//!
//! ```text
//! 0x00 | COBS( tag:u8 | version:u8 | body (fixed length per tag, little-endian) | crc32:u32 LE ) | 0x00
//! ```
//!
//! The CRC is CRC-32/ISO-HDLC over tag, version and body. Both delimiters belong to the record, so
//! damage inside one record's bytes never costs a neighbour. A decoder accepts a frame only if the
//! COBS decoding, the CRC, the tag, the version and the body length for that tag all check.
//!
//! Versions: 2 (written) added `link_dropped` to the frame record; the decoder still accepts
//! version 1 (frame body 48 bytes, read with `link_dropped` = 0; the other bodies are unchanged).
//!
//! Body layouts (offsets in bytes, all little-endian; `q8` = 1/256, `q16` = 1/65536):
//!
//! * tag 1, [`FrameRecord`], 54 bytes: frame u32 @0, threshold u16 @4, polarity u8 @6 (0 = dark on
//!   bright, 1 = bright on dark: `u8::from(Polarity)`), flags u8 @7,
//!   rows u16 @8, blobs u16 @10, runs_dropped u32 @12, blobs_dropped u32 @16, tracks_live u16 @20,
//!   births u16 @22, deaths u16 @24, births_dropped u16 @26, ambiguous u16 @28, merges u16 @30,
//!   group_overflow u16 @32, impacts u16 @34, blobs_unprocessed u32 @36, bad_pixels u32 @40,
//!   rejected_rows u16 @44, abandoned_blobs u16 @46, link_dropped 3 x u16 @48 (track points,
//!   impacts, frame records; new in version 2).
//! * tag 2, [`TrackPoint`], 29 bytes: track u32 @0, frame u32 @4, cx_q8 i32 @8, cy_q8 i32 @12,
//!   area u32 @16, aspect_q16 u32 @20, orientation_mdeg i32 @24, flags u8 @28.
//! * tag 3, [`ImpactRecord`], 112 bytes: track u32 @0, impact_frame u32 @4, estimator u8 @8,
//!   window u8 @9, reject u16 @10, substrate_y_q8 i32 @12, mean velocities 4 x i32 @16,
//!   fit velocities 4 x i32 @32, e_q16 u32 @48, en_q16 u32 @52, et_q16 u32 @56,
//!   theta1_mdeg i32 @60, theta2_mdeg i32 @64, dtheta_mdeg i32 @68, omega2_q8 u32 @72,
//!   spin_pre_abs_q8 u32 @76, spin_pre_net_q8 i32 @80, area_mean_q8 u32 @84, area_cv_q16 u32 @88,
//!   aspect_mean_q16 u32 @92, aspect_cv_q16 u32 @96, samples u32 @100, guard u8 @104,
//!   pad 3 x u8 @105 (zero), fit_points u32 @108 (before in the low u16, after in the high u16).

use crate::threshold::{InvalidPolarity, Polarity};

mod layout;
pub mod wire;

pub(crate) use layout::PayloadError;

pub use wire::{DecodeStats, Decoder, EncodeError, MAX_ENCODED_LEN, encode};

/// Layout version of every record type (bumped on any change of a body).
pub const VERSION: u8 = 2;
/// Oldest version the decoder accepts.
pub const VERSION_MIN: u8 = 1;

/// Type tags.
pub const TAG_FRAME: u8 = 1;
pub const TAG_TRACK_POINT: u8 = 2;
pub const TAG_IMPACT: u8 = 3;

pub const FRAME_BODY_LEN: usize = 54;
/// Frame body of version 1 (without `link_dropped`).
pub const FRAME_BODY_LEN_V1: usize = 48;
pub const TRACK_POINT_BODY_LEN: usize = 29;
pub const IMPACT_BODY_LEN: usize = 112;
/// Largest body of any record.
pub const MAX_BODY_LEN: usize = IMPACT_BODY_LEN;

/// One record of the stream.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Record {
    Frame(FrameRecord),
    TrackPoint(TrackPoint),
    Impact(ImpactRecord),
}

/// Per-frame summary: front end (threshold, blob count, overflow counters) and tracker counters.
/// Counters are per frame (not cumulative), so a dropped record loses only its own frame's counts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct FrameRecord {
    pub frame: u32,
    /// Threshold applied to this frame (raw grey level).
    pub threshold: u16,
    /// [`Polarity`] code: `u8::from(polarity)`, read back with [`FrameRecord::polarity`]
    /// (0 = dark particles on a bright back-light, the paper's; 1 = bright on dark).
    pub polarity: u8,
    /// Front-end flags of the frame ([`crate::frontend::FrameSummary`]`::TRUNCATED` etc.).
    pub flags: u8,
    pub rows: u16,
    /// Blobs the front end finished in this frame.
    pub blobs: u16,
    pub runs_dropped: u32,
    pub blobs_dropped: u32,
    /// Tracks alive after this frame (matched or coasting).
    pub tracks_live: u16,
    pub births: u16,
    pub deaths: u16,
    /// Unmatched blobs that found no free track slot.
    pub births_dropped: u16,
    /// Connected candidate groups with more than one track or more than one blob.
    pub ambiguous: u16,
    /// Tracks that lost their blob to another track whose blob looks like the union of both.
    pub merges: u16,
    /// Groups too large for the exact assignment, matched greedily instead.
    pub group_overflow: u16,
    /// Impact records emitted in this frame.
    pub impacts: u16,
    /// Blobs the analyser could not hand to the tracker (its per-frame blob table was full).
    pub blobs_unprocessed: u32,
    /// Pixels above the bit depth.
    pub bad_pixels: u32,
    /// Rows refused (wrong width, too many rows).
    pub rejected_rows: u16,
    /// Blobs of an unfinished previous frame discarded.
    pub abandoned_blobs: u16,
    /// Records the sender dropped (link too slow) since its previous frame record, by kind
    /// (index [`LINK_TRACK_POINTS`], [`LINK_IMPACTS`], [`LINK_FRAMES`]); saturating. Zero for
    /// an analyser without a link and for version-1 records.
    pub link_dropped: [u16; 3],
}

/// Indices of [`FrameRecord::link_dropped`].
pub const LINK_TRACK_POINTS: usize = 0;
pub const LINK_IMPACTS: usize = 1;
pub const LINK_FRAMES: usize = 2;

impl FrameRecord {
    /// The decoded polarity code (the decoder accepts only valid codes).
    pub fn polarity(&self) -> Result<Polarity, InvalidPolarity> {
        Polarity::try_from(self.polarity)
    }
}

/// One measured point of a track (coasted frames have none).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct TrackPoint {
    pub track: u32,
    pub frame: u32,
    pub cx_q8: i32,
    pub cy_q8: i32,
    pub area: u32,
    pub aspect_q16: u32,
    pub orientation_mdeg: i32,
    /// The blob's [`crate::blob::BlobFlags`].
    pub flags: u8,
}

/// Which velocity estimator gave the derived values of an [`ImpactRecord`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Estimator {
    /// The paper's: mean velocity over the window before and after impact.
    #[default]
    WindowMean = 0,
    /// Least-squares fit of position with constant acceleration (gravity + drag) in each window,
    /// extrapolated to the impact frame.
    Fit = 1,
}

impl Estimator {
    pub const fn from_u8(v: u8) -> Option<Self> {
        match v {
            0 => Some(Self::WindowMean),
            1 => Some(Self::Fit),
            _ => None,
        }
    }
}

/// Impact and rebound velocity in image axes (x right, y down), q16 pixel per frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Velocities {
    pub v1x_q16: i32,
    pub v1y_q16: i32,
    pub v2x_q16: i32,
    pub v2y_q16: i32,
}

/// Reasons an impact is not qualified (bits of [`ImpactRecord::reject`]; 0 = qualified).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Reject(pub u16);

impl Reject {
    /// cv(area) over the track at or above the limit (out-of-plane motion).
    pub const AREA_CV: u16 = 1 << 0;
    /// cv(aspect ratio) over the track at or above the limit (rotation about x or y).
    pub const ASPECT_CV: u16 = 1 << 1;
    /// Net rotation before impact above the limit.
    pub const PRE_ROTATION: u16 = 1 << 2;
    /// Not enough measured frames before the impact (track too young or ring overwritten).
    pub const SHORT_BEFORE: u16 = 1 << 3;
    /// The track ended before the window after the impact was complete.
    pub const SHORT_AFTER: u16 = 1 << 4;
    /// A window end point was coasted (no measurement).
    pub const GAP: u16 = 1 << 5;
    /// A blob in a window touched the image border or was cut by an overflow.
    pub const BORDER: u16 = 1 << 6;
    /// The track was part of a merge or an ambiguous assignment inside a window.
    pub const AMBIGUOUS: u16 = 1 << 7;
    /// Turning point too far above the substrate line (a collision in the air).
    pub const ABOVE_SUBSTRATE: u16 = 1 << 8;
    /// Velocities undefined (zero impact velocity) or the fit was singular.
    pub const DEGENERATE: u16 = 1 << 9;

    /// Names of the bits, in bit order (used by host tables).
    pub const NAMES: [&'static str; 10] = [
        "area_cv",
        "aspect_cv",
        "pre_rotation",
        "short_before",
        "short_after",
        "gap",
        "border",
        "ambiguous",
        "above_substrate",
        "degenerate",
    ];

    pub const fn is_qualified(self) -> bool {
        self.0 == 0
    }
    pub const fn contains(self, bit: u16) -> bool {
        self.0 & bit != 0
    }
}

/// Result of one impact, emitted when its track ends (so cv covers the whole track) or when the
/// same track impacts again.
///
/// `e_q16`, `en_q16`, `et_q16` are ratios in 1/65536 (`u32::MAX` = undefined, e.g. et with
/// v1t = 0, or all three when the window after impact gave no velocity: the rebound faded or left
/// the view; the velocities after impact then read 0 and `reject` says why); angles in milli-degrees; spin rates (`*_q8`) in 1/256 milli-degree per frame: rev/s
/// = q8 / 256 / 1000 * frame_rate / 360. `spin_pre_net_q8` is signed (the unwrapped orientation
/// change over the window before impact divided by its length), the others are means of the
/// magnitudes of Eq. 15.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ImpactRecord {
    pub track: u32,
    /// Frame of the turning point (largest y, i.e. lowest in the image).
    pub impact_frame: u32,
    /// Estimator of the derived values (e .. dtheta).
    pub estimator: Estimator,
    /// Window length in frames (velocity segments) before and after.
    pub window: u8,
    /// Segments next to the impact frame left out on each side (>= 1).
    pub guard: u8,
    pub reject: Reject,
    /// Substrate line used for the near-substrate test (q8 px, image y).
    pub substrate_y_q8: i32,
    pub mean: Velocities,
    pub fit: Velocities,
    pub e_q16: u32,
    pub en_q16: u32,
    pub et_q16: u32,
    pub theta1_mdeg: i32,
    pub theta2_mdeg: i32,
    pub dtheta_mdeg: i32,
    /// Mean |Eq. 15| over the window after impact.
    pub omega2_q8: u32,
    /// Mean |Eq. 15| over the window before impact (includes orientation jitter).
    pub spin_pre_abs_q8: u32,
    /// Net (signed, unwrapped) rotation rate over the window before impact.
    pub spin_pre_net_q8: i32,
    pub area_mean_q8: u32,
    pub area_cv_q16: u32,
    pub aspect_mean_q16: u32,
    pub aspect_cv_q16: u32,
    /// Track points in the area/aspect sums (border-touching points excluded).
    pub samples: u32,
    /// Points used by the fits before (low u16) and after (high u16) impact.
    pub fit_points: u32,
}

/// Undefined ratio marker.
pub const RATIO_UNDEFINED: u32 = u32::MAX;

#[cfg(test)]
mod tests {
    //! Round trips and the corruption property of the wire format.

    use std::vec::Vec;

    use super::*;
    use proptest::prelude::*;

    fn arb_velocities() -> impl Strategy<Value = Velocities> {
        (any::<i32>(), any::<i32>(), any::<i32>(), any::<i32>()).prop_map(|(a, b, c, d)| {
            Velocities {
                v1x_q16: a,
                v1y_q16: b,
                v2x_q16: c,
                v2y_q16: d,
            }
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
        // The documented codes: 0 = dark on bright (the paper's), 1 = bright on dark.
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
}
