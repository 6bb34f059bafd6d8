//! Thresholding a row into runs of particle pixels, branch-light: per 32 pixels a few lane-wise
//! min/max vector operations decide whether the chunk holds a particle pixel at all; only then do
//! its 32 compares become a bit mask, and runs are read off the mask with trailing-zero counts.
//! An empty stretch of background costs a fraction of an instruction per pixel and one
//! well-predicted branch per 32 pixels.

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
/// runs that did not fit). `DARK`: particle pixels are `v <= t`, else `v > t`. The plain
/// mask-every-chunk version, for the tests of the run reading.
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

/// Lane-wise minimum and maximum of a 32-pixel chunk over its four 8-lane quarters: a few vector
/// operations, no horizontal reduction.
#[inline(always)]
fn lanes(c: &[u16; CHUNK]) -> ([u16; 8], [u16; 8]) {
    let lo = core::array::from_fn(|j| c[j].min(c[j + 8]).min(c[j + 16].min(c[j + 24])));
    let hi = core::array::from_fn(|j| c[j].max(c[j + 8]).max(c[j + 16].max(c[j + 24])));
    (lo, hi)
}

/// The per-pixel work of the front end, in two tight passes over the row: the histogram (one
/// load and one increment per pixel), then, with the row in L1, lane-wise extremes per 32 pixels,
/// which both check the range and tell whether the chunk holds a particle pixel; only such chunks
/// (or chunks that continue a run) become bit masks and runs. A row with pixels above
/// `max_value` = 2^bits - 1 is taken back from the histogram and redone on a slow path that counts
/// them and treats them as `max_value`. `segment = false` only histograms (bootstrap frame).
pub(crate) fn scan_row<const DARK: bool>(
    row: &[u16],
    t: u16,
    segment: bool,
    max_value: u16,
    hist: &mut Histogram,
    out: &mut [Run],
) -> RowScan {
    hist.add_row(row);
    let mut w = RunWriter {
        out,
        n: 0,
        dropped: 0,
        open: None,
    };
    let mut row_hi = [0u16; 8];
    let mut chunks = row.chunks_exact(CHUNK);
    let mut base = 0u32;
    for c in &mut chunks {
        let Ok(c) = <&[u16; CHUNK]>::try_from(c) else {
            continue;
        };
        let (lo, hi) = lanes(c);
        for (r, h) in row_hi.iter_mut().zip(hi) {
            *r = (*r).max(h);
        }
        if segment {
            let any = if DARK {
                lo.iter().any(|&v| v <= t)
            } else {
                hi.iter().any(|&v| v > t)
            };
            if any {
                w.chunk(mask::<DARK>(c, t), CHUNK as u32, base);
            } else if w.open.is_some() {
                w.chunk(0, CHUNK as u32, base);
            }
        }
        base += CHUNK as u32;
    }
    let rem = chunks.remainder();
    let rem_hi = rem.iter().copied().max().unwrap_or(0);
    if row_hi.iter().any(|&h| h > max_value) || rem_hi > max_value {
        hist.remove_row(row);
        let RunWriter { out, .. } = w;
        return scan_row_clamped::<DARK>(row, t, segment, max_value, hist, out);
    }
    if segment {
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
    out: &mut [Run],
) -> RowScan {
    let mut w = RunWriter {
        out,
        n: 0,
        dropped: 0,
        open: None,
    };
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
