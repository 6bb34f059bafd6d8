//! Writing and reading the fixed little-endian bodies (offsets in the parent module's docs).

use super::{
    Estimator, FRAME_BODY_LEN, FRAME_BODY_LEN_V1, FrameRecord, IMPACT_BODY_LEN, ImpactRecord,
    Polarity, Record, Reject, TAG_FRAME, TAG_IMPACT, TAG_TRACK_POINT, TRACK_POINT_BODY_LEN,
    TrackPoint, VERSION, VERSION_MIN, Velocities,
};

pub(crate) struct Put<'a> {
    buf: &'a mut [u8],
    pos: usize,
}

impl<'a> Put<'a> {
    pub(crate) fn new(buf: &'a mut [u8]) -> Self {
        Self { buf, pos: 0 }
    }
    fn bytes<const N: usize>(&mut self, b: [u8; N]) {
        if let Some(dst) = self.buf.get_mut(self.pos..self.pos + N) {
            dst.copy_from_slice(&b);
        }
        self.pos += N;
    }
    pub(crate) fn u8(&mut self, v: u8) {
        self.bytes([v]);
    }
    fn u16(&mut self, v: u16) {
        self.bytes(v.to_le_bytes());
    }
    fn u32(&mut self, v: u32) {
        self.bytes(v.to_le_bytes());
    }
    fn i32(&mut self, v: i32) {
        self.bytes(v.to_le_bytes());
    }
    pub(crate) fn len(&self) -> usize {
        self.pos
    }
}

struct Get<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl<'a> Get<'a> {
    fn bytes<const N: usize>(&mut self) -> [u8; N] {
        let mut out = [0u8; N];
        if let Some(src) = self.buf.get(self.pos..self.pos + N) {
            out.copy_from_slice(src);
        }
        self.pos += N;
        out
    }
    fn u8(&mut self) -> u8 {
        self.bytes::<1>()[0]
    }
    fn u16(&mut self) -> u16 {
        u16::from_le_bytes(self.bytes())
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.bytes())
    }
    fn i32(&mut self) -> i32 {
        i32::from_le_bytes(self.bytes())
    }
}

impl Record {
    pub const fn tag(&self) -> u8 {
        match self {
            Self::Frame(_) => TAG_FRAME,
            Self::TrackPoint(_) => TAG_TRACK_POINT,
            Self::Impact(_) => TAG_IMPACT,
        }
    }

    /// Write tag, version and body; returns the length (the buffer must hold
    /// `2 + MAX_BODY_LEN` bytes).
    pub(crate) fn write_payload(&self, buf: &mut [u8]) -> usize {
        let mut p = Put::new(buf);
        p.u8(self.tag());
        p.u8(VERSION);
        match self {
            Self::Frame(f) => {
                p.u32(f.frame);
                p.u16(f.threshold);
                p.u8(f.polarity);
                p.u8(f.flags);
                p.u16(f.rows);
                p.u16(f.blobs);
                p.u32(f.runs_dropped);
                p.u32(f.blobs_dropped);
                for v in [
                    f.tracks_live,
                    f.births,
                    f.deaths,
                    f.births_dropped,
                    f.ambiguous,
                    f.merges,
                    f.group_overflow,
                    f.impacts,
                ] {
                    p.u16(v);
                }
                p.u32(f.blobs_unprocessed);
                p.u32(f.bad_pixels);
                p.u16(f.rejected_rows);
                p.u16(f.abandoned_blobs);
                for v in f.link_dropped {
                    p.u16(v);
                }
            }
            Self::TrackPoint(t) => {
                p.u32(t.track);
                p.u32(t.frame);
                p.i32(t.cx_q8);
                p.i32(t.cy_q8);
                p.u32(t.area);
                p.u32(t.aspect_q16);
                p.i32(t.orientation_mdeg);
                p.u8(t.flags);
            }
            Self::Impact(r) => {
                p.u32(r.track);
                p.u32(r.impact_frame);
                p.u8(r.estimator as u8);
                p.u8(r.window);
                p.u16(r.reject.0);
                p.i32(r.substrate_y_q8);
                for v in [r.mean, r.fit] {
                    p.i32(v.v1x_q16);
                    p.i32(v.v1y_q16);
                    p.i32(v.v2x_q16);
                    p.i32(v.v2y_q16);
                }
                p.u32(r.e_q16);
                p.u32(r.en_q16);
                p.u32(r.et_q16);
                p.i32(r.theta1_mdeg);
                p.i32(r.theta2_mdeg);
                p.i32(r.dtheta_mdeg);
                p.u32(r.omega2_q8);
                p.u32(r.spin_pre_abs_q8);
                p.i32(r.spin_pre_net_q8);
                p.u32(r.area_mean_q8);
                p.u32(r.area_cv_q16);
                p.u32(r.aspect_mean_q16);
                p.u32(r.aspect_cv_q16);
                p.u32(r.samples);
                p.u8(r.guard);
                p.bytes([0u8; 3]);
                p.u32(r.fit_points);
            }
        }
        p.len()
    }

    /// Parse tag, version and body (CRC already checked and removed).
    pub(crate) fn read_payload(payload: &[u8]) -> Result<Self, PayloadError> {
        let (&tag, rest) = payload.split_first().ok_or(PayloadError::Length)?;
        let (&version, body) = rest.split_first().ok_or(PayloadError::Length)?;
        if !(VERSION_MIN..=VERSION).contains(&version) {
            return Err(PayloadError::Version);
        }
        let want = match tag {
            TAG_FRAME if version == 1 => FRAME_BODY_LEN_V1,
            TAG_FRAME => FRAME_BODY_LEN,
            TAG_TRACK_POINT => TRACK_POINT_BODY_LEN,
            TAG_IMPACT => IMPACT_BODY_LEN,
            _ => return Err(PayloadError::Tag),
        };
        if body.len() != want {
            return Err(PayloadError::Length);
        }
        let mut g = Get { buf: body, pos: 0 };
        Ok(match tag {
            TAG_FRAME => Self::Frame(FrameRecord {
                frame: g.u32(),
                threshold: g.u16(),
                polarity: {
                    let code = g.u8();
                    Polarity::try_from(code).map_err(|_| PayloadError::Field)?;
                    code
                },
                flags: g.u8(),
                rows: g.u16(),
                blobs: g.u16(),
                runs_dropped: g.u32(),
                blobs_dropped: g.u32(),
                tracks_live: g.u16(),
                births: g.u16(),
                deaths: g.u16(),
                births_dropped: g.u16(),
                ambiguous: g.u16(),
                merges: g.u16(),
                group_overflow: g.u16(),
                impacts: g.u16(),
                blobs_unprocessed: g.u32(),
                bad_pixels: g.u32(),
                rejected_rows: g.u16(),
                abandoned_blobs: g.u16(),
                // Version 1 ends here: it carried no link drops.
                link_dropped: if version == 1 {
                    [0; 3]
                } else {
                    [g.u16(), g.u16(), g.u16()]
                },
            }),
            TAG_TRACK_POINT => Self::TrackPoint(TrackPoint {
                track: g.u32(),
                frame: g.u32(),
                cx_q8: g.i32(),
                cy_q8: g.i32(),
                area: g.u32(),
                aspect_q16: g.u32(),
                orientation_mdeg: g.i32(),
                flags: g.u8(),
            }),
            _ => {
                let track = g.u32();
                let impact_frame = g.u32();
                let estimator = Estimator::from_u8(g.u8()).ok_or(PayloadError::Field)?;
                let window = g.u8();
                let reject = Reject(g.u16());
                let substrate_y_q8 = g.i32();
                let mut vel = || Velocities {
                    v1x_q16: g.i32(),
                    v1y_q16: g.i32(),
                    v2x_q16: g.i32(),
                    v2y_q16: g.i32(),
                };
                let mean = vel();
                let fit = vel();
                let mut r = ImpactRecord {
                    track,
                    impact_frame,
                    estimator,
                    window,
                    reject,
                    substrate_y_q8,
                    mean,
                    fit,
                    ..ImpactRecord::default()
                };
                r.e_q16 = g.u32();
                r.en_q16 = g.u32();
                r.et_q16 = g.u32();
                r.theta1_mdeg = g.i32();
                r.theta2_mdeg = g.i32();
                r.dtheta_mdeg = g.i32();
                r.omega2_q8 = g.u32();
                r.spin_pre_abs_q8 = g.u32();
                r.spin_pre_net_q8 = g.i32();
                r.area_mean_q8 = g.u32();
                r.area_cv_q16 = g.u32();
                r.aspect_mean_q16 = g.u32();
                r.aspect_cv_q16 = g.u32();
                r.samples = g.u32();
                r.guard = g.u8();
                if g.bytes::<3>() != [0; 3] {
                    return Err(PayloadError::Field);
                }
                r.fit_points = g.u32();
                Self::Impact(r)
            }
        })
    }
}

/// Why a CRC-valid payload was still refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub(crate) enum PayloadError {
    Tag,
    Version,
    Length,
    Field,
}
