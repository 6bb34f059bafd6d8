//! Histogram and the paper's iterative threshold (Section 2.3.1, Eq. 1-3), in exact integer
//! arithmetic.
//!
//! The rule: the pixels split at a threshold T into a low class (I <= T, the paper's p_b) and a high
//! class (I > T, the paper's p_p); T(n+1) = (m_low(T(n)) + m_high(T(n))) / 2 with the class means m;
//! stop when |T(n+1) - T(n)| / T(n) < 5 %. The result is T(n+1) of the stopping step.
//!
//! Exactness: every T(n) is kept as an exact fraction (u128 numerator and denominator), the class
//! split uses floor(T) (for integer I, `I <= T` is `I <= floor(T)`), and the 5 % test is evaluated
//! exactly by cross-multiplication in 256 bits. The returned threshold is floor(T): a pixel is in
//! the low class iff `I <= threshold`. No floating point anywhere.
//!
//! The paper prints T0 = (Imax - Imin)/2 ([`InitialThreshold::HalfRange`]), which is a half *width*,
//! not a grey level: for a bright back-light (Imin = 700, Imax = 1000) it lies below every pixel.
//! Most likely the mid-range (Imax + Imin)/2 ([`InitialThreshold::MidRange`], the default) is meant.
//! Both are implemented; integer division floors. A T0 outside [Imin, Imax - 1] would leave a class
//! empty (its mean undefined), so T0 is clamped into that interval; from there on both classes stay
//! non-empty by construction (m_low >= Imin and m_high <= Imax, so Imin < T(n+1) < Imax).
//! Degenerate cases: an empty histogram or a single grey level gives `None`. When T(n) = 0 the 5 %
//! test can never hold, so the iteration also stops at a fixed point T(n+1) = T(n), and after
//! [`MAX_ITERATIONS`] steps in any case (it converges in a handful on real frames).

/// Number of histogram bins the front end keeps (10 bits, the paper's camera). Deeper pixels are
/// binned by their top 10 bits, see [`Histogram`].
pub const HIST_BINS: usize = 1024;

/// Upper bound on iterations of [`iterative_threshold`] (the 5 % rule normally stops it in < 10).
pub const MAX_ITERATIONS: usize = 64;

/// Which side of the threshold is a particle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Polarity {
    #[default]
    /// Dark particles on a bright back-light (the paper's set-up): a particle pixel has `I <= T`.
    DarkOnBright,
    /// Bright particles on a dark background: a particle pixel has `I > T`.
    BrightOnDark,
}

/// The one definition of the polarity code in records ([`crate::record::FrameRecord::polarity`]):
/// 0 = dark particles on a bright back-light, 1 = bright particles on a dark background.
impl From<Polarity> for u8 {
    fn from(p: Polarity) -> u8 {
        match p {
            Polarity::DarkOnBright => 0,
            Polarity::BrightOnDark => 1,
        }
    }
}

/// A polarity code other than 0 or 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct InvalidPolarity(pub u8);

impl core::fmt::Display for InvalidPolarity {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "invalid polarity code {}: 0 is dark on bright, 1 bright on dark",
            self.0
        )
    }
}

impl core::error::Error for InvalidPolarity {}

impl TryFrom<u8> for Polarity {
    type Error = InvalidPolarity;
    fn try_from(code: u8) -> Result<Self, InvalidPolarity> {
        match code {
            0 => Ok(Self::DarkOnBright),
            1 => Ok(Self::BrightOnDark),
            c => Err(InvalidPolarity(c)),
        }
    }
}

/// How the front end chooses the polarity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum PolarityMode {
    /// From the data: the particles are the minority side of the threshold (ties: dark on bright).
    Auto,
    Fixed(Polarity),
}

/// The initial threshold T0 of the iteration.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum InitialThreshold {
    /// T0 = (Imax + Imin) / 2, the mid-range (what the paper most likely means).
    MidRange,
    /// T0 = (Imax - Imin) / 2, as printed in the paper (clamped to [Imin, Imax - 1]).
    HalfRange,
}

/// The paper's iterative threshold on a histogram (`hist[i]` = number of pixels of grey level `i`).
///
/// Returns floor(T) of the converged threshold (low class: `I <= T`), or `None` if the histogram
/// holds fewer than two distinct grey levels. Bins beyond 65535 are ignored.
pub fn iterative_threshold(hist: &[u32], initial: InitialThreshold) -> Option<u16> {
    let hist = hist.get(..hist.len().min(1 << 16)).unwrap_or(hist);
    iterate(hist, &Totals::of(hist)?, initial)
}

/// One pass over a histogram: the lowest and highest occupied bins, the pixel count and the sum
/// of the bin indices (u64: see [`class_sums`]).
#[derive(Clone, Copy, Debug)]
struct Totals {
    imin: usize,
    imax: usize,
    n: u64,
    s: u64,
}

impl Totals {
    /// `None` for an empty histogram.
    fn of(hist: &[u32]) -> Option<Self> {
        let (mut imin, mut imax, mut n, mut s) = (usize::MAX, 0, 0u64, 0u64);
        for (i, &c) in hist.iter().enumerate() {
            if c > 0 {
                imin = imin.min(i);
                imax = i;
                n += u64::from(c);
                s += u64::from(c) * i as u64;
            }
        }
        (imin != usize::MAX).then_some(Self { imin, imax, n, s })
    }
}

/// The iteration of [`iterative_threshold`] from the histogram's totals.
fn iterate(hist: &[u32], totals: &Totals, initial: InitialThreshold) -> Option<u16> {
    let Totals { imin, imax, .. } = *totals;
    if imin == imax {
        return None;
    }
    let t0 = match initial {
        InitialThreshold::MidRange => (imin + imax) / 2,
        InitialThreshold::HalfRange => (imax - imin) / 2,
    }
    .clamp(imin, imax - 1);
    let mut t = Ratio {
        num: t0 as u128,
        den: 1,
    };
    // Class sums are kept incrementally: totals once, then only the bins the split moves over.
    let (n_all, s_all) = (u128::from(totals.n), u128::from(totals.s));
    let mut split = t.floor();
    let (mut n_low, mut s_low) = class_sums(hist, imin, split);
    for _ in 0..MAX_ITERATIONS {
        let (n_high, s_high) = (n_all - n_low, s_all - s_low);
        // Both classes are non-empty here (see module docs), so the denominators are positive.
        if n_low == 0 || n_high == 0 {
            return None;
        }
        // T' = (s_low/n_low + s_high/n_high) / 2 = (s_low n_high + s_high n_low) / (2 n_low n_high)
        let next = Ratio {
            num: s_low * n_high + s_high * n_low,
            den: 2 * n_low * n_high,
        };
        if next.same_as(t) || next.within_5_percent_of(t) {
            return u16::try_from(next.floor()).ok();
        }
        t = next;
        let new_split = t.floor();
        if new_split > split {
            let (n, s) = class_sums(hist, split + 1, new_split);
            (n_low, s_low) = (n_low + n, s_low + s);
        } else if new_split < split {
            let (n, s) = class_sums(hist, new_split + 1, split);
            (n_low, s_low) = (n_low - n, s_low - s);
        }
        split = new_split;
    }
    u16::try_from(t.floor()).ok()
}

/// Pixel count and grey-level sum of `hist[lo..=hi]` (empty if lo > hi).
fn class_sums(hist: &[u32], lo: usize, hi: usize) -> (u128, u128) {
    let bins = hist.get(lo..=hi).unwrap_or(&[]);
    // At most 2^16 bins of u32: the count stays below 2^48 and the sum of c * i below
    // 2^32 * 2^31 = 2^63, so u64 holds both; only the products of the iteration need u128.
    let (n, s) = bins
        .iter()
        .enumerate()
        .fold((0u64, 0u64), |(n, s), (i, &c)| {
            (n + u64::from(c), s + u64::from(c) * (lo + i) as u64)
        });
    (u128::from(n), u128::from(s))
}

/// A non-negative fraction; numerators < 2^113, denominators < 2^98 for u32 histograms.
#[derive(Clone, Copy, Debug)]
struct Ratio {
    num: u128,
    den: u128,
}

impl Ratio {
    fn floor(self) -> usize {
        usize::try_from(self.num / self.den).unwrap_or(usize::MAX)
    }
    fn same_as(self, other: Ratio) -> bool {
        U256::mul(self.num, other.den) == U256::mul(other.num, self.den)
    }
    /// |self - prev| / prev < 1/20, i.e. 20 |a d - c b| < c b for self = a/b, prev = c/d.
    fn within_5_percent_of(self, prev: Ratio) -> bool {
        let lhs = U256::mul(self.num, prev.den);
        let rhs = U256::mul(prev.num, self.den);
        let diff = if lhs >= rhs {
            lhs.sub(rhs)
        } else {
            rhs.sub(lhs)
        };
        diff.mul_small(20) < rhs
    }
}

/// Just enough 256-bit unsigned arithmetic for the exact 5 % test: (high, low) halves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct U256(u128, u128);

impl U256 {
    fn mul(a: u128, b: u128) -> U256 {
        const M: u128 = u64::MAX as u128;
        let (a1, a0) = (a >> 64, a & M);
        let (b1, b0) = (b >> 64, b & M);
        let (p00, p01, p10, p11) = (a0 * b0, a0 * b1, a1 * b0, a1 * b1);
        let mid = (p00 >> 64) + (p01 & M) + (p10 & M);
        let lo = (p00 & M) | (mid << 64);
        let hi = p11 + (p01 >> 64) + (p10 >> 64) + (mid >> 64);
        U256(hi, lo)
    }
    /// self - other for self >= other.
    fn sub(self, other: U256) -> U256 {
        let (lo, borrow) = self.1.overflowing_sub(other.1);
        U256(
            self.0
                .wrapping_sub(other.0)
                .wrapping_sub(u128::from(borrow)),
            lo,
        )
    }
    /// self * k; exact while the product fits (our operands are < 2^211).
    fn mul_small(self, k: u64) -> U256 {
        let lo = U256::mul(self.1, u128::from(k));
        U256(self.0.wrapping_mul(u128::from(k)).wrapping_add(lo.0), lo.1)
    }
}

/// The front end's grey-level histogram of one frame.
///
/// Pixels deeper than 10 bits are binned by their top 10 bits (`shift = bit_depth - 10`), so for
/// them the threshold has a resolution of 2^shift grey levels; up to 10 bits it is exact.
#[derive(Clone, Debug)]
pub struct Histogram {
    bins: [u32; HIST_BINS],
    shift: u8,
}

impl Histogram {
    /// A histogram for pixels of `bit_depth` bits (1..=16).
    pub fn new(bit_depth: u8) -> Self {
        Histogram {
            bins: [0; HIST_BINS],
            shift: bit_depth.saturating_sub(10),
        }
    }
    pub fn clear(&mut self) {
        self.bins = [0; HIST_BINS];
    }
    /// Replaces the bins with a histogram made elsewhere (a hardware front end's).
    pub fn set_bins(&mut self, bins: &[u32; HIST_BINS]) {
        self.bins = *bins;
    }
    /// The bins: `bins()[b]` counts pixels with `value >> shift == b`.
    pub fn bins(&self) -> &[u32; HIST_BINS] {
        &self.bins
    }
    pub fn shift(&self) -> u8 {
        self.shift
    }
    /// Adds a row. The hot loop: one load and one increment per pixel; the mask only removes the
    /// bounds check (a value above 2^bit_depth - 1 lands in the bin of its masked value, never out
    /// of bounds: the front end checks the range afterwards and takes such a row back with
    /// [`Histogram::remove_row`]), and the common case of at most 10 bits has no shift.
    #[inline(always)]
    pub fn add_row(&mut self, row: &[u16]) {
        if self.shift == 0 {
            // Unrolled by 8: the loop overhead is a third of the work otherwise.
            let mut chunks = row.chunks_exact(8);
            for c in &mut chunks {
                for &v in c {
                    let bin = &mut self.bins[usize::from(v) & (HIST_BINS - 1)];
                    *bin = bin.wrapping_add(1);
                }
            }
            for &v in chunks.remainder() {
                let bin = &mut self.bins[usize::from(v) & (HIST_BINS - 1)];
                *bin = bin.wrapping_add(1);
            }
        } else {
            let shift = u32::from(self.shift);
            for &v in row {
                let bin = &mut self.bins[usize::from(v >> shift) & (HIST_BINS - 1)];
                *bin = bin.wrapping_add(1);
            }
        }
    }

    /// Takes back a row added with [`Histogram::add_row`].
    #[cold]
    pub fn remove_row(&mut self, row: &[u16]) {
        let shift = u32::from(self.shift);
        for &v in row {
            let bin = &mut self.bins[usize::from(v >> shift) & (HIST_BINS - 1)];
            *bin = bin.wrapping_sub(1);
        }
    }

    /// Total number of pixels counted.
    pub fn total(&self) -> u64 {
        self.bins.iter().map(|&c| u64::from(c)).sum()
    }
    /// The threshold of these pixels in grey levels (`I <= T` is the low class) and the polarity
    /// under `mode`, or `None` if there are fewer than two distinct bins.
    pub fn threshold(
        &self,
        initial: InitialThreshold,
        mode: PolarityMode,
    ) -> Option<(u16, Polarity)> {
        let t_bin = iterative_threshold(&self.bins, initial)?;
        let low: u64 = self
            .bins
            .iter()
            .take(usize::from(t_bin) + 1)
            .map(|&c| u64::from(c))
            .sum();
        let high = self.total() - low;
        let polarity = match mode {
            PolarityMode::Fixed(p) => p,
            PolarityMode::Auto if low <= high => Polarity::DarkOnBright,
            PolarityMode::Auto => Polarity::BrightOnDark,
        };
        // Back from bins to grey levels: v >> shift <= t_bin  <=>  v <= ((t_bin + 1) << shift) - 1.
        let t = ((u32::from(t_bin) + 1) << self.shift) - 1;
        Some((u16::try_from(t).unwrap_or(u16::MAX), polarity))
    }

    /// [`Histogram::threshold`] if [`Histogram::separates`] holds at it, else `None`, in one pass
    /// over the bins and part of a second (what the front end runs at the end of every frame).
    pub fn separated_threshold(
        &self,
        initial: InitialThreshold,
        mode: PolarityMode,
        min_contrast: u16,
        min_minority: u32,
    ) -> Option<(u16, Polarity)> {
        let totals = Totals::of(&self.bins)?;
        let t_bin = usize::from(iterate(&self.bins, &totals, initial)?);
        let (n_low, s_low) = class_sums(&self.bins, totals.imin, t_bin);
        let (n_all, s_all) = (u128::from(totals.n), u128::from(totals.s));
        let (n_high, s_high) = (n_all - n_low, s_all - s_low);
        let polarity = match mode {
            PolarityMode::Fixed(p) => p,
            PolarityMode::Auto if n_low <= n_high => Polarity::DarkOnBright,
            PolarityMode::Auto => Polarity::BrightOnDark,
        };
        if n_low == 0 || n_high == 0 {
            return None;
        }
        // As in `split`: the difference of the class means, in grey levels.
        let diff = (s_high * n_low).saturating_sub(s_low * n_high) / (n_low * n_high);
        let contrast = u32::try_from(diff << self.shift).unwrap_or(u32::MAX);
        let separated =
            contrast >= u32::from(min_contrast) && n_low.min(n_high) >= u128::from(min_minority);
        let t = ((t_bin as u32 + 1) << self.shift) - 1;
        separated.then(|| (u16::try_from(t).unwrap_or(u16::MAX), polarity))
    }

    /// The split of these pixels at `t` (grey levels, low class `I <= t`): pixels in the low and
    /// the high class, and the difference of the class means in grey levels (rounded down; in bins
    /// of `2^shift` levels for deep pixels). `None` if a class is empty.
    pub fn split(&self, t: u16) -> Option<Split> {
        let t_bin = usize::from(t >> self.shift);
        // Sums of 1024 u32 bins times bin index stay below 2^52: u64 is exact; the products
        // below need u128.
        let sums = |bins: &[u32], first: usize| {
            bins.iter()
                .enumerate()
                .fold((0u64, 0u64), |(n, s), (i, &c)| {
                    (n + u64::from(c), s + u64::from(c) * (first + i) as u64)
                })
        };
        let cut = (t_bin + 1).min(HIST_BINS);
        let (low, high) = self.bins.split_at(cut);
        let ((n_low, s_low), (n_high, s_high)) = (sums(low, 0), sums(high, cut));
        let (n_low, s_low, n_high, s_high) = (
            u128::from(n_low),
            u128::from(s_low),
            u128::from(n_high),
            u128::from(s_high),
        );
        if n_low == 0 || n_high == 0 {
            return None;
        }
        // mean_high - mean_low = (s_high n_low - s_low n_high) / (n_low n_high), >= 0 by the split.
        let diff = (s_high * n_low).saturating_sub(s_low * n_high) / (n_low * n_high);
        Some(Split {
            low: u64::try_from(n_low).unwrap_or(u64::MAX),
            high: u64::try_from(n_high).unwrap_or(u64::MAX),
            contrast: u32::try_from(diff << self.shift).unwrap_or(u32::MAX),
        })
    }

    /// Whether the split at `t` separates two real populations: the class means differ by at least
    /// `min_contrast` grey levels and the smaller class has at least `min_minority` pixels.
    ///
    /// The iterative rule always splits, even a histogram of back-light noise alone (a frame with
    /// no particles, or a truncated frame whose rows hold none): it then cuts the noise near its
    /// middle, the class means lie about one noise half-width apart, and a frame segmented with
    /// that threshold is full of noise blobs. Real particles on the back-light are far darker
    /// than the noise is wide, so a minimum contrast tells the two cases apart.
    pub fn separates(&self, t: u16, min_contrast: u16, min_minority: u32) -> bool {
        self.split(t).is_some_and(|s| {
            s.contrast >= u32::from(min_contrast) && s.low.min(s.high) >= u64::from(min_minority)
        })
    }
}

/// Two classes of a histogram split at a threshold ([`Histogram::split`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Split {
    /// Pixels with `I <= T`.
    pub low: u64,
    /// Pixels with `I > T`.
    pub high: u64,
    /// Mean of the high class minus mean of the low class, grey levels.
    pub contrast: u32,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hist_of(values: &[usize], len: usize) -> [u32; 64] {
        let mut h = [0u32; 64];
        for &v in values {
            h[v.min(len - 1)] += 1;
        }
        h
    }

    #[test]
    fn split_measures_the_contrast_and_the_gate_holds_on_noise_alone() {
        let mut h = Histogram::new(10);
        // Back-light noise alone: uniform 776..=824.
        let noise: [u16; 49 * 4] = core::array::from_fn(|i| 776 + (i % 49) as u16);
        h.add_row(&noise);
        let (t, _) = h
            .threshold(InitialThreshold::MidRange, PolarityMode::Auto)
            .unwrap();
        assert!((790..810).contains(&t), "{t}");
        let s = h.split(t).unwrap();
        // The halves of the noise: means about a half-width (24) apart.
        assert!((20..=26).contains(&s.contrast), "{s:?}");
        assert!(!h.separates(t, 51, 3));
        assert!(h.separates(t, 20, 3));
        // Add one particle of 20 pixels at 150: a real split, kept.
        h.add_row(&[150; 20]);
        let (t, p) = h
            .threshold(InitialThreshold::MidRange, PolarityMode::Auto)
            .unwrap();
        assert_eq!(p, Polarity::DarkOnBright);
        let s = h.split(t).unwrap();
        assert_eq!((s.low, s.high), (20, 196));
        assert_eq!(s.contrast, 800 - 150);
        assert!(h.separates(t, 51, 3));
        // A minority below the limit is not a particle.
        assert!(!h.separates(t, 51, 21));
        // An empty class has no split.
        assert_eq!(h.split(1023), None);
        // Deep pixels: contrast in grey levels, at the bins' resolution.
        let mut d = Histogram::new(12);
        d.add_row(&[4 * 150, 4 * 150, 4 * 800 + 3]);
        assert_eq!(d.split(4 * 400).unwrap().contrast, 4 * 650);
    }

    proptest::proptest! {
        /// The one-pass rule of the front end is the iterative threshold and the separation test
        /// together, for any histogram, depth, polarity mode and limits.
        #[test]
        fn separated_threshold_is_threshold_then_separates(
            bins in proptest::collection::vec(
                proptest::prop_oneof![3 => proptest::strategy::Just(0u32), 1 => 0u32..50, 1 => 0u32..u32::MAX],
                HIST_BINS,
            ),
            depth in 8u8..=16,
            auto in proptest::bool::ANY,
            half in proptest::bool::ANY,
            min_contrast in 0u16..300,
            min_minority in 0u32..100,
        ) {
            let mut h = Histogram::new(depth);
            h.set_bins(&core::array::from_fn(|i| bins[i]));
            let mode = if auto {
                PolarityMode::Auto
            } else {
                PolarityMode::Fixed(Polarity::BrightOnDark)
            };
            let initial = if half { InitialThreshold::HalfRange } else { InitialThreshold::MidRange };
            let want = h
                .threshold(initial, mode)
                .filter(|&(t, _)| h.separates(t, min_contrast, min_minority));
            proptest::prop_assert_eq!(
                h.separated_threshold(initial, mode, min_contrast, min_minority),
                want
            );
        }
    }

    #[test]
    fn two_levels_split_between_them() {
        let h = hist_of(&[10, 10, 10, 50, 50], 64);
        // T0 = 30; means 10 and 50 -> T1 = 30, fixed point.
        assert_eq!(
            iterative_threshold(&h, InitialThreshold::MidRange),
            Some(30)
        );
        // T0 = 20 -> split at 20 -> same classes -> T1 = 30; |30-20|/20 = 50 % -> once more -> 30.
        assert_eq!(
            iterative_threshold(&h, InitialThreshold::HalfRange),
            Some(30)
        );
    }

    #[test]
    fn half_range_below_all_pixels_is_clamped() {
        let h = hist_of(&[40, 41, 60, 61, 62], 64);
        // (62 - 40) / 2 = 11 < Imin: clamped to 40, then iterates like any other start.
        let t = iterative_threshold(&h, InitialThreshold::HalfRange).unwrap();
        assert!((40..61).contains(&t), "{t}");
    }

    #[test]
    fn degenerate_histograms() {
        assert_eq!(
            iterative_threshold(&[0; 16], InitialThreshold::MidRange),
            None
        );
        assert_eq!(
            iterative_threshold(&hist_of(&[7, 7], 64), InitialThreshold::MidRange),
            None
        );
        assert_eq!(iterative_threshold(&[], InitialThreshold::HalfRange), None);
        // Two adjacent levels starting at 0: T0 = 0, fixed point at 0.
        assert_eq!(
            iterative_threshold(&hist_of(&[0, 1], 64), InitialThreshold::HalfRange),
            Some(0)
        );
    }

    #[test]
    fn huge_counts_do_not_overflow() {
        let mut h = [0u32; 1024];
        h[0] = u32::MAX;
        h[1023] = u32::MAX;
        h[500] = u32::MAX;
        let t = iterative_threshold(&h, InitialThreshold::MidRange).unwrap();
        assert!((250..=761).contains(&t), "{t}");
    }

    #[test]
    fn wide_arithmetic() {
        let a = U256::mul(u128::MAX, u128::MAX);
        assert_eq!(a, U256(u128::MAX - 1, 1));
        assert_eq!(U256::mul(1 << 100, 1 << 100), U256(1 << 72, 0));
        assert_eq!(U256(1, 0).sub(U256(0, 1)), U256(0, u128::MAX));
        assert_eq!(U256(0, u128::MAX).mul_small(20), U256(19, u128::MAX - 19));
    }

    #[test]
    fn histogram_bins_deep_pixels_and_picks_minority_polarity() {
        let mut h = Histogram::new(12);
        h.add_row(&[4095, 4095, 4094, 4000, 100, 101]);
        assert_eq!(h.bins()[1023], 3);
        assert_eq!(h.bins()[25], 2);
        let (t, p) = h
            .threshold(InitialThreshold::MidRange, PolarityMode::Auto)
            .unwrap();
        assert_eq!(p, Polarity::DarkOnBright);
        assert!((101..4000).contains(&t) && t % 4 == 3, "{t}");
        let mut h = Histogram::new(10);
        h.add_row(&[900, 100, 100, 101]);
        let (_, p) = h
            .threshold(InitialThreshold::MidRange, PolarityMode::Auto)
            .unwrap();
        assert_eq!(p, Polarity::BrightOnDark);
    }
}
