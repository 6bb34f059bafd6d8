//! Thresholding a row into runs of foreground pixels, branch-light: 32 pixels at a time become a
//! bit mask (a vectorisable compare-and-pack), and runs are read off the mask with
//! trailing-zero counts, so an empty stretch of background costs one compare per pixel and one
//! test per 32 pixels.

use crate::labeller::Run;
use crate::threshold::Histogram;

const CHUNK: usize = 32;

/// Foreground mask of up to 64 pixels: bit i set iff pixel i is a particle pixel.
#[inline(always)]
fn mask<const DARK: bool>(px: &[u16], t: u16) -> u64 {
    let mut m = 0u64;
    for (i, &v) in px.iter().enumerate() {
        let fg = if DARK { v <= t } else { v > t };
        m |= u64::from(fg) << i;
    }
    m
}

/// Collects runs into a caller buffer; counts what does not fit.
struct RunWriter<'a> {
    out: &'a mut [Run],
    n: usize,
    dropped: u32,
    open: Option<u32>,
}

impl RunWriter<'_> {
    #[inline]
    fn push(&mut self, x0: u32, x1: u32) {
        match self.out.get_mut(self.n) {
            Some(r) => {
                *r = Run {
                    x0: x0 as u16,
                    x1: x1 as u16,
                    label: 0,
                };
                self.n += 1;
            }
            None => self.dropped += 1,
        }
    }

    /// Consumes the mask `m` of `len` pixels starting at column `base` (bits >= len are zero).
    #[inline(always)]
    fn chunk(&mut self, m: u64, len: u32, base: u32) {
        if m == 0 && self.open.is_none() {
            return;
        }
        let mut pos = 0u32;
        loop {
            if let Some(start) = self.open {
                let ones = (!(m >> pos)).trailing_zeros();
                if pos + ones >= len {
                    return;
                }
                self.push(start, base + pos + ones - 1);
                self.open = None;
                pos += ones;
            }
            let rest = m >> pos;
            if rest == 0 {
                return;
            }
            pos += rest.trailing_zeros();
            self.open = Some(base + pos);
        }
    }
}

/// Writes the runs of `row` (width <= 65535) into `out` in increasing x; returns (runs written,
/// runs that did not fit). `DARK`: particle pixels are `v <= t`, else `v > t`.
#[cfg(test)]
pub(crate) fn extract_runs<const DARK: bool>(row: &[u16], t: u16, out: &mut [Run]) -> (usize, u32) {
    let mut w = RunWriter {
        out,
        n: 0,
        dropped: 0,
        open: None,
    };
    let mut chunks = row.chunks_exact(CHUNK);
    let mut base = 0u32;
    for c in &mut chunks {
        w.chunk(mask::<DARK>(c, t), CHUNK as u32, base);
        base += CHUNK as u32;
    }
    let rem = chunks.remainder();
    w.chunk(mask::<DARK>(rem, t), rem.len() as u32, base);
    if let Some(start) = w.open {
        w.push(start, row.len() as u32 - 1);
    }
    (w.n, w.dropped)
}

/// What [`scan_row`] found in a row.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct RowScan {
    pub runs: usize,
    pub runs_dropped: u32,
    pub bad_pixels: u32,
}

/// Whether a 32-pixel chunk holds a particle pixel: lane-wise min (max) over its four 8-lane
/// quarters, then one compare per lane, so no horizontal reduction per chunk.
#[inline(always)]
fn any_particle<const DARK: bool>(c: &[u16; CHUNK], t: u16) -> bool {
    let pick = |a: u16, b: u16| if DARK { a.min(b) } else { a.max(b) };
    let acc: [u16; 8] =
        core::array::from_fn(|j| pick(pick(c[j], c[j + 8]), pick(c[j + 16], c[j + 24])));
    acc.iter().fold(0u16, |any, &a| {
        any | u16::from(if DARK { a <= t } else { a > t })
    }) != 0
}

/// The per-pixel work of the front end, in three tight passes over the row while it is in L1:
/// a bitwise OR checks the range (pixels above `max_value` = 2^bits - 1 are counted and treated
/// as `max_value`, on a slow path), the histogram (one load and one increment per pixel), and the
/// segmentation: a cheap "any particle pixel?" test per 32 pixels, and only for chunks that have
/// one (or continue a run) the bit mask and its runs. Separate passes keep each loop free of the
/// others' work. `segment = false` only histograms (bootstrap frame).
pub(crate) fn scan_row<const DARK: bool>(
    row: &[u16],
    t: u16,
    segment: bool,
    max_value: u16,
    hist: &mut Histogram,
    out: &mut [Run],
) -> RowScan {
    let mut w = RunWriter {
        out,
        n: 0,
        dropped: 0,
        open: None,
    };
    if row.iter().fold(0u16, |a, &v| a | v) > max_value {
        return scan_row_clamped::<DARK>(row, t, segment, max_value, hist, w);
    }
    hist.add_row(row);
    if segment {
        let mut chunks = row.chunks_exact(CHUNK);
        let mut base = 0u32;
        for c in &mut chunks {
            let Ok(c) = <&[u16; CHUNK]>::try_from(c) else {
                continue;
            };
            if any_particle::<DARK>(c, t) {
                w.chunk(mask::<DARK>(c, t), CHUNK as u32, base);
            } else if w.open.is_some() {
                w.chunk(0, CHUNK as u32, base);
            }
            base += CHUNK as u32;
        }
        let rem = chunks.remainder();
        w.chunk(mask::<DARK>(rem, t), rem.len() as u32, base);
        if let Some(start) = w.open {
            w.push(start, row.len() as u32 - 1);
        }
    }
    RowScan {
        runs: w.n,
        runs_dropped: w.dropped,
        bad_pixels: 0,
    }
}

/// The rare row with out-of-range pixels: clamp chunk by chunk, count them.
#[cold]
fn scan_row_clamped<const DARK: bool>(
    row: &[u16],
    t: u16,
    segment: bool,
    max_value: u16,
    hist: &mut Histogram,
    mut w: RunWriter<'_>,
) -> RowScan {
    let mut bad = 0;
    let mut base = 0u32;
    for c in row.chunks(CHUNK) {
        let mut clamped = [0u16; CHUNK];
        for (d, &v) in clamped.iter_mut().zip(c) {
            bad += u32::from(v > max_value);
            *d = v.min(max_value);
        }
        let c = clamped.get(..c.len()).unwrap_or(&[]);
        hist.add_row(c);
        if segment {
            w.chunk(mask::<DARK>(c, t), c.len() as u32, base);
        }
        base += CHUNK as u32;
    }
    if let Some(start) = w.open {
        w.push(start, row.len() as u32 - 1);
    }
    RowScan {
        runs: w.n,
        runs_dropped: w.dropped,
        bad_pixels: bad,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn runs_of(row: &[u16], t: u16, dark: bool) -> ([Run; 64], usize) {
        let mut out = [Run::default(); 64];
        let (n, d) = if dark {
            extract_runs::<true>(row, t, &mut out)
        } else {
            extract_runs::<false>(row, t, &mut out)
        };
        assert_eq!(d, 0);
        (out, n)
    }

    fn naive(row: &[u16], t: u16, dark: bool) -> [(u16, u16); 64] {
        let mut v = [(0, 0); 64];
        let mut n = 0;
        let mut start = None;
        for (x, &p) in row.iter().enumerate() {
            let fg = if dark { p <= t } else { p > t };
            match (fg, start) {
                (true, None) => start = Some(x),
                (false, Some(s)) => {
                    v[n] = (s as u16, x as u16 - 1);
                    n += 1;
                    start = None;
                }
                _ => {}
            }
        }
        if let Some(s) = start {
            v[n] = (s as u16, row.len() as u16 - 1);
        }
        v
    }

    #[test]
    fn runs_across_chunk_borders_and_row_ends() {
        let mut row = [900u16; 100];
        for x in [0, 1, 30, 31, 32, 33, 63, 64, 95, 96, 97, 98, 99] {
            row[x] = 100;
        }
        for dark in [true, false] {
            let r: [u16; 100] = if dark { row } else { row.map(|v| 1000 - v) };
            let (out, n) = runs_of(&r, 500, dark);
            let want = naive(&r, 500, dark);
            for i in 0..64 {
                let got = if i < n {
                    (out[i].x0, out[i].x1)
                } else {
                    (0, 0)
                };
                assert_eq!(got, want[i], "run {i}");
            }
            assert_eq!(n, 4);
        }
    }

    #[test]
    fn full_row_is_one_run_and_overflow_is_counted() {
        let (out, n) = runs_of(&[0u16; 70], 0, true);
        assert_eq!((n, out[0].x0, out[0].x1), (1, 0, 69));
        let alternating: [u16; 40] = core::array::from_fn(|i| (i as u16 % 2) * 1000);
        let mut small = [Run::default(); 3];
        assert_eq!(extract_runs::<true>(&alternating, 10, &mut small), (3, 17));
    }
}
