//! Sums over one velocity window (before or after an impact) and its two estimators.
//!
//! Time `t` is in frames relative to the impact frame; positions are 1/256 px. The window covers
//! the positions at `t_start ..= t_end` (W velocity segments between W + 1 frames).
//!
//! * Mean estimator (the paper's): the mean of the W frame-to-frame velocities, which telescopes
//!   to `(p(t_end) - p(t_start)) / W`; both end points must be measured.
//! * Fit estimator: least squares of `p(t) = a + b t + c t^2` (constant acceleration: gravity plus
//!   a mean drag) over the measured points, extrapolated to the impact frame: `v(0) = b`. Solved
//!   exactly in integers by Cramer's rule on the normal equations.
//!
//! Spin by Eq. 15: for consecutive measured frames, `|d| = min(180 deg - |dtheta|, |dtheta|)`;
//! the signed version wraps `dtheta` into (-90, 90] deg so that its sum is the unwrapped rotation.

/// Per-frame entry flags.
pub const MEASURED: u8 = 1 << 0;
/// The blob touched the border or was cut by an overflow.
pub const BORDER: u8 = 1 << 1;
/// The match was ambiguous or part of a merge.
pub const AMBIGUOUS: u8 = 1 << 2;

const HALF_TURN_MDEG: i32 = 180_000;

/// Orientation step of the ring: 25 mdeg (0.025 deg; 0.35 rev/s of spin at 5000 fps).
const ORIENT_STEP_MDEG: i32 = 25;

/// One frame of a track as the ring keeps it: 10 bytes, so that 64 rings of 32 frames take 20 KiB.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[repr(C, packed(2))]
pub struct Entry {
    x_q8: i32,
    y_q8: i32,
    /// Orientation in steps of [`ORIENT_STEP_MDEG`] in the high 13 bits, flags in the low 3.
    packed: i16,
}

impl Entry {
    pub fn new(x_q8: i32, y_q8: i32, orientation_mdeg: i32, flags: u8) -> Self {
        let half = ORIENT_STEP_MDEG / 2;
        let steps =
            (orientation_mdeg.clamp(-90_000, 90_000) + 90_000 + half) / ORIENT_STEP_MDEG - 3600;
        Self {
            x_q8,
            y_q8,
            packed: ((steps << 3) | i32::from(flags & 0x7)) as i16,
        }
    }
    pub const fn missing() -> Self {
        Self {
            x_q8: 0,
            y_q8: 0,
            packed: 0,
        }
    }
    pub fn x_q8(&self) -> i32 {
        self.x_q8
    }
    pub fn y_q8(&self) -> i32 {
        self.y_q8
    }
    pub fn orientation_mdeg(&self) -> i32 {
        i32::from(self.packed >> 3) * ORIENT_STEP_MDEG
    }
    pub fn flags(&self) -> u8 {
        (self.packed & 0x7) as u8
    }
    pub fn measured(&self) -> bool {
        self.flags() & MEASURED != 0
    }
}

/// Shortest signed orientation change in (-90000, 90000] mdeg (orientations are axial).
pub fn axial_delta_mdeg(from: i32, to: i32) -> i32 {
    let mut d = (to - from) % HALF_TURN_MDEG;
    if d > HALF_TURN_MDEG / 2 {
        d -= HALF_TURN_MDEG;
    } else if d <= -HALF_TURN_MDEG / 2 {
        d += HALF_TURN_MDEG;
    }
    d
}

/// Accumulated sums of one window.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WindowSums {
    pub t_start: i32,
    pub t_end: i32,
    /// sum of t^k over measured points, k = 0..4 (|t| <= RING, so i32 holds it).
    s: [i32; 5],
    /// sum of t^k x and t^k y, k = 0..2.
    sx: [i64; 3],
    sy: [i64; 3],
    start: Option<(i32, i32)>,
    end: Option<(i32, i32)>,
    prev: Option<(i32, i32)>,
    pub spin_abs_sum: i32,
    pub spin_net_sum: i32,
    pub pairs: u16,
    /// OR of the flags of every frame in the window.
    pub flags: u8,
    /// Frames added (measured or not).
    pub frames: u16,
    last_t: Option<i32>,
}

/// Velocity in 1/65536 px per frame, or why none.
pub type Vel = Result<(i32, i32), VelError>;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VelError {
    /// An end point (mean) or too few points (fit, < 3) missing.
    Gap,
    /// Singular normal equations.
    Singular,
}

impl core::fmt::Display for VelError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Self::Gap => {
                "no velocity: an end point of the window is missing (mean) or fewer than 3 \
                 points were measured (fit)"
            }
            Self::Singular => "no velocity: the normal equations of the fit are singular",
        })
    }
}

impl core::error::Error for VelError {}

impl WindowSums {
    pub fn new(t_start: i32, t_end: i32) -> Self {
        Self {
            t_start,
            t_end,
            ..Self::default()
        }
    }

    pub fn points(&self) -> u32 {
        self.s[0] as u32
    }

    /// Add the frame at time `t` (frames must come in increasing `t`; outside the window ignored).
    pub fn add(&mut self, t: i32, e: &Entry) {
        if t < self.t_start || t > self.t_end || self.last_t.is_some_and(|l| t <= l) {
            return;
        }
        self.last_t = Some(t);
        self.frames = self.frames.saturating_add(1);
        self.flags |= e.flags();
        if !e.measured() {
            self.prev = None;
            return;
        }
        let tt = i64::from(t);
        let mut p = 1i64;
        for k in 0..5 {
            self.s[k] = self.s[k].saturating_add(i32::try_from(p).unwrap_or(i32::MAX));
            if k < 3 {
                self.sx[k] += p * i64::from(e.x_q8());
                self.sy[k] += p * i64::from(e.y_q8());
            }
            p = p.saturating_mul(tt);
        }
        if t == self.t_start {
            self.start = Some((e.x_q8(), e.y_q8()));
        }
        if t == self.t_end {
            self.end = Some((e.x_q8(), e.y_q8()));
        }
        let o = e.orientation_mdeg();
        if let Some((pt, po)) = self.prev
            && pt == t - 1
        {
            let d = axial_delta_mdeg(po, o);
            self.spin_abs_sum = self.spin_abs_sum.saturating_add(d.abs());
            self.spin_net_sum = self.spin_net_sum.saturating_add(d);
            self.pairs = self.pairs.saturating_add(1);
        }
        self.prev = Some((t, o));
    }

    /// Whether the last frame of the window has been added.
    pub fn complete(&self, last_t: i32) -> bool {
        last_t >= self.t_end
    }

    /// The paper's mean velocity over the window.
    pub fn mean_velocity(&self) -> Vel {
        let (Some(a), Some(b)) = (self.start, self.end) else {
            return Err(VelError::Gap);
        };
        let w = i64::from(self.t_end - self.t_start).max(1);
        let v = |p0: i32, p1: i32| clamp((i64::from(p1) - i64::from(p0)) * 256 / w);
        Ok((v(a.0, b.0), v(a.1, b.1)))
    }

    /// Quadratic least squares extrapolated to t = 0.
    pub fn fit_velocity(&self) -> Vel {
        if self.s[0] < 3 {
            return Err(VelError::Gap);
        }
        let s: [i128; 5] = self.s.map(i128::from);
        let det = s[0] * (s[2] * s[4] - s[3] * s[3]) - s[1] * (s[1] * s[4] - s[2] * s[3])
            + s[2] * (s[1] * s[3] - s[2] * s[2]);
        if det == 0 {
            return Err(VelError::Singular);
        }
        let b = |y: &[i64; 3]| {
            let y = y.map(i128::from);
            let num = s[0] * (y[1] * s[4] - s[3] * y[2]) - y[0] * (s[1] * s[4] - s[3] * s[2])
                + s[2] * (s[1] * y[2] - y[1] * s[2]);
            // b in q8 per frame -> q16, rounded to nearest.
            let (n, d) = (num * 256 * det.signum(), det.abs());
            let q = (2 * n + n.signum() * d) / (2 * d);
            clamp(q.clamp(i128::from(i64::MIN), i128::from(i64::MAX)) as i64)
        };
        Ok((b(&self.sx), b(&self.sy)))
    }

    /// Mean |Eq. 15| over the window, 1/256 mdeg per frame.
    pub fn spin_abs_q8(&self) -> u32 {
        if self.pairs == 0 {
            return 0;
        }
        (i64::from(self.spin_abs_sum) * 256 / i64::from(self.pairs)).clamp(0, i64::from(u32::MAX))
            as u32
    }

    /// Net signed rotation rate over the window, 1/256 mdeg per frame.
    pub fn spin_net_q8(&self) -> i32 {
        if self.pairs == 0 {
            return 0;
        }
        clamp(i64::from(self.spin_net_sum) * 256 / i64::from(self.pairs))
    }
}

fn clamp(v: i64) -> i32 {
    v.clamp(i64::from(i32::MIN), i64::from(i32::MAX)) as i32
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entry(x: f64, y: f64, o: i32) -> Entry {
        Entry::new(
            (x * 256.0).round() as i32,
            (y * 256.0).round() as i32,
            o,
            MEASURED,
        )
    }

    #[test]
    fn fit_recovers_constant_acceleration_and_mean_is_the_midpoint_velocity() {
        // y(t) = 100 + 3 t + 0.05 t^2 over t = -26..-1: v(0) = 3, mean = v(-13.5) = 1.65.
        let mut w = WindowSums::new(-26, -1);
        for t in -26..=-1 {
            let tf = f64::from(t);
            w.add(
                t,
                &entry(10.0 - 0.5 * tf, 100.0 + 3.0 * tf + 0.05 * tf * tf, 0),
            );
        }
        let (vx, vy) = w.fit_velocity().unwrap();
        assert!((f64::from(vy) / 65536.0 - 3.0).abs() < 2e-3, "{vy}");
        assert!((f64::from(vx) / 65536.0 + 0.5).abs() < 2e-3, "{vx}");
        let (_, my) = w.mean_velocity().unwrap();
        assert!((f64::from(my) / 65536.0 - 1.65).abs() < 1e-3, "{my}");
    }

    #[test]
    fn gaps_and_spin() {
        let mut w = WindowSums::new(1, 5);
        w.add(1, &entry(0.0, 0.0, 89_000));
        w.add(2, &entry(0.0, 1.0, -89_000)); // +2 deg across the wrap
        w.add(3, &Entry::missing());
        w.add(4, &entry(0.0, 3.0, -87_000));
        w.add(5, &entry(0.0, 4.0, -85_000));
        assert_eq!(w.pairs, 2);
        assert_eq!(w.spin_abs_q8(), 2000 * 256);
        assert_eq!(w.spin_net_q8(), 2000 * 256);
        assert!(w.mean_velocity().is_ok());
        let mut short = WindowSums::new(1, 5);
        short.add(2, &entry(0.0, 0.0, 0));
        short.add(3, &entry(0.0, 1.0, 0));
        assert_eq!(short.mean_velocity(), Err(VelError::Gap));
        assert_eq!(short.fit_velocity(), Err(VelError::Gap));
        assert_eq!(axial_delta_mdeg(-90_000 + 1, 90_000), -1);
    }
}
