//! COBS framing with CRC-32 and the streaming decoder (layout in the parent module's docs).

use super::{MAX_BODY_LEN, PayloadError, Record};
use crc::{CRC_32_ISO_HDLC, Crc};

static CRC32: Crc<u32> = Crc::<u32>::new(&CRC_32_ISO_HDLC);

/// Longest payload: tag, version, body, CRC.
const MAX_PAYLOAD_LEN: usize = 2 + MAX_BODY_LEN + 4;
/// Longest COBS encoding of a payload, without delimiters.
const MAX_COBS_LEN: usize = cobs::max_encoding_length(MAX_PAYLOAD_LEN);
/// Longest encoded record including both 0x00 delimiters; a buffer this long always suffices.
pub const MAX_ENCODED_LEN: usize = MAX_COBS_LEN + 2;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum EncodeError {
    /// The output buffer is shorter than the encoded record (use [`MAX_ENCODED_LEN`]).
    BufferTooSmall,
}

impl core::fmt::Display for EncodeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::BufferTooSmall => write!(
                f,
                "the output buffer is shorter than the encoded record; {MAX_ENCODED_LEN} bytes \
                 (MAX_ENCODED_LEN) always suffice"
            ),
        }
    }
}

impl core::error::Error for EncodeError {}

/// Encode one record into `out` (0x00, COBS bytes, 0x00); returns the number of bytes written.
pub fn encode(record: &Record, out: &mut [u8]) -> Result<usize, EncodeError> {
    let mut payload = [0u8; MAX_PAYLOAD_LEN];
    let n = record.write_payload(&mut payload);
    let crc = CRC32.checksum(payload.get(..n).unwrap_or(&[]));
    let total = n + 4;
    if let Some(dst) = payload.get_mut(n..total) {
        dst.copy_from_slice(&crc.to_le_bytes());
    }
    let src = payload.get(..total).unwrap_or(&[]);
    let (first, rest) = out.split_first_mut().ok_or(EncodeError::BufferTooSmall)?;
    *first = 0;
    let len = cobs_encode(src, rest).ok_or(EncodeError::BufferTooSmall)?;
    let last = rest.get_mut(len).ok_or(EncodeError::BufferTooSmall)?;
    *last = 0;
    Ok(len + 2)
}

/// COBS encoding of `src` into `dst`, without delimiters: the bytes `cobs::try_encode` writes (a
/// test holds it), in one tight pass. Encoding runs for every record the firmware sends, and the
/// crate's byte-wise state machine was a fifth of the firmware's work per frame; the crate still
/// decodes. `None` if `dst` is shorter than the longest encoding.
fn cobs_encode(src: &[u8], dst: &mut [u8]) -> Option<usize> {
    if dst.len() < cobs::max_encoding_length(src.len()) {
        return None;
    }
    let (mut code_at, mut out, mut code) = (0usize, 1usize, 1u8);
    for (i, &b) in src.iter().enumerate() {
        if b == 0 {
            *dst.get_mut(code_at)? = code;
            (code_at, out, code) = (out, out + 1, 1);
        } else {
            *dst.get_mut(out)? = b;
            out += 1;
            code += 1;
            if code == 0xFF {
                *dst.get_mut(code_at)? = code;
                if i + 1 == src.len() {
                    // A full block at the very end needs no further code byte.
                    return Some(out);
                }
                (code_at, out, code) = (out, out + 1, 1);
            }
        }
    }
    *dst.get_mut(code_at)? = code;
    Some(out)
}

/// What a [`Decoder`] saw. A "frame" is the bytes between two 0x00 delimiters; every non-empty
/// frame is either a record or counted in `dropped_frames` (and exactly one of the reasons).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct DecodeStats {
    pub records: u64,
    pub dropped_frames: u64,
    /// Bytes of the dropped frames (delimiters not counted).
    pub dropped_bytes: u64,
    /// Frames longer than any record (no delimiter in time).
    pub oversize: u64,
    /// Invalid COBS.
    pub cobs_errors: u64,
    pub crc_errors: u64,
    pub unknown_tag: u64,
    pub bad_version: u64,
    /// Wrong body length for the tag, or an invalid field value.
    pub bad_layout: u64,
    /// A last frame without its closing delimiter at [`Decoder::finish`] (stream cut).
    pub truncated: u64,
}

/// Streaming decoder: feed it bytes from anywhere in a stream; it yields every intact record and
/// counts everything else. Allocation-free; its buffer holds one encoded record.
#[derive(Clone, Debug)]
pub struct Decoder {
    buf: [u8; MAX_COBS_LEN],
    len: usize,
    /// Bytes of the current frame (can exceed the buffer when the frame is oversize).
    frame_bytes: u64,
    stats: DecodeStats,
}

impl Default for Decoder {
    fn default() -> Self {
        Self::new()
    }
}

impl Decoder {
    pub const fn new() -> Self {
        Self {
            buf: [0; MAX_COBS_LEN],
            len: 0,
            frame_bytes: 0,
            stats: DecodeStats {
                records: 0,
                dropped_frames: 0,
                dropped_bytes: 0,
                oversize: 0,
                cobs_errors: 0,
                crc_errors: 0,
                unknown_tag: 0,
                bad_version: 0,
                bad_layout: 0,
                truncated: 0,
            },
        }
    }

    pub fn stats(&self) -> DecodeStats {
        self.stats
    }

    /// Feed one byte; returns a record when this byte completed one.
    pub fn push(&mut self, byte: u8) -> Option<Record> {
        if byte != 0 {
            if let Some(slot) = self.buf.get_mut(self.len) {
                *slot = byte;
                self.len += 1;
            }
            self.frame_bytes += 1;
            return None;
        }
        let bytes = self.frame_bytes;
        let len = self.len;
        self.len = 0;
        self.frame_bytes = 0;
        if bytes == 0 {
            return None; // back-to-back delimiters
        }
        if bytes > len as u64 {
            self.drop_frame(bytes);
            self.stats.oversize += 1;
            return None;
        }
        match self.decode_frame(len) {
            Ok(r) => {
                self.stats.records += 1;
                Some(r)
            }
            Err(reason) => {
                self.drop_frame(bytes);
                match reason {
                    FrameError::Cobs => self.stats.cobs_errors += 1,
                    FrameError::Crc => self.stats.crc_errors += 1,
                    FrameError::Payload(PayloadError::Tag) => self.stats.unknown_tag += 1,
                    FrameError::Payload(PayloadError::Version) => self.stats.bad_version += 1,
                    FrameError::Payload(_) => self.stats.bad_layout += 1,
                }
                None
            }
        }
    }

    /// Feed many bytes, handing each record to `sink`.
    pub fn feed(&mut self, bytes: &[u8], sink: &mut impl FnMut(Record)) {
        for &b in bytes {
            if let Some(r) = self.push(b) {
                sink(r);
            }
        }
    }

    /// End of stream: a frame without its closing delimiter is counted as dropped.
    pub fn finish(&mut self) -> DecodeStats {
        if self.frame_bytes > 0 {
            let bytes = self.frame_bytes;
            self.drop_frame(bytes);
            if bytes > self.len as u64 {
                self.stats.oversize += 1;
            } else {
                self.stats.truncated += 1;
            }
            self.len = 0;
            self.frame_bytes = 0;
        }
        self.stats
    }

    fn drop_frame(&mut self, bytes: u64) {
        self.stats.dropped_frames += 1;
        self.stats.dropped_bytes += bytes;
    }

    fn decode_frame(&mut self, len: usize) -> Result<Record, FrameError> {
        let frame = self.buf.get_mut(..len).ok_or(FrameError::Cobs)?;
        let n = cobs::decode_in_place(frame).map_err(|_| FrameError::Cobs)?;
        let payload = frame.get(..n).ok_or(FrameError::Cobs)?;
        let split = n.checked_sub(4).ok_or(FrameError::Crc)?;
        let (data, crc) = payload.split_at(split);
        let mut c = [0u8; 4];
        c.copy_from_slice(crc);
        if CRC32.checksum(data) != u32::from_le_bytes(c) {
            return Err(FrameError::Crc);
        }
        Record::read_payload(data).map_err(FrameError::Payload)
    }
}

enum FrameError {
    Cobs,
    Crc,
    Payload(PayloadError),
}

#[cfg(test)]
pub(crate) fn crc32_for_tests(data: &[u8]) -> u32 {
    CRC32.checksum(data)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The same bytes as the crate's encoder, for payloads with zeros, long runs without, and
        /// blocks ending at the very end.
        #[test]
        fn cobs_encode_is_the_crates(
            src in proptest::collection::vec(prop_oneof![1 => Just(0u8), 6 => 1u8..=255], 0..700),
        ) {
            let (mut a, mut b) = (std::vec![0u8; 800], std::vec![0u8; 800]);
            let n = cobs_encode(&src, &mut a).unwrap();
            let m = cobs::try_encode(&src, &mut b).unwrap();
            prop_assert_eq!(&a[..n], &b[..m]);
            let short = cobs::max_encoding_length(src.len()) - 1;
            prop_assert_eq!(cobs_encode(&src, &mut a[..short]), None);
        }
    }

    #[test]
    fn full_blocks_at_the_end() {
        for len in [253usize, 254, 255, 508, 509] {
            let src = std::vec![7u8; len];
            let (mut a, mut b) = ([0u8; 600], [0u8; 600]);
            let n = cobs_encode(&src, &mut a).unwrap();
            let m = cobs::try_encode(&src, &mut b).unwrap();
            assert_eq!(&a[..n], &b[..m], "{len}");
        }
    }
}
