//! Calibration of the base model before any effect is blamed: the parameters a user is never sure
//! of (input COR, friction, normal-force variant; optionally the modulus and the damping mass) are
//! fitted on the calibration part by coordinate descent with common random numbers, and every
//! candidate effect is then fitted jointly with them (so an effect gets no credit for what
//! calibration does, and calibration none for what the effect does).
//!
//! Searches: a continuous parameter is first searched over its whole range (grid, then golden
//! section, as an effect's strength), then refined by local parabolic steps ([`line`]); a discrete
//! one (normal force, damping mass) tries each variant at the continuous values refitted for it.
//! Intervals ([`profile`]): the objective is evaluated on a profile of 7 points around the fit
//! (the other parameters held), and its minimum is located again on bootstrap resamples of the
//! calibration data; the spread is widened for the simulated side's noise, which the resamples
//! do not see (W1 noise scales as sqrt(1/n_resampled + 1/n_other)).

use rand::RngExt;
use serde::{Deserialize, Serialize};

use super::frame::{Frame, gap_of, rng};
use super::gap::{Cols, Target, per_observable, total};
use super::search::minimise;
use super::sims::Base;
use crate::collisions::CollisionRow;
use crate::dem::material::{ContactMaterial, DampingMass, NormalForce};
use crate::effects::{Effect, Effects};

/// A base parameter the diagnosis can calibrate (`--calibrate`), named as `analyse simulate`'s flags.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Param {
    Cor,
    Friction,
    NormalForce,
    Modulus,
    DampingMass,
}

pub const PARAMS: [Param; 5] = [
    Param::Cor,
    Param::Friction,
    Param::NormalForce,
    Param::Modulus,
    Param::DampingMass,
];

/// What `--calibrate` fits when not given.
pub const DEFAULT_CALIBRATE: [Param; 3] = [Param::Cor, Param::Friction, Param::NormalForce];

const NORMAL_FORCES: [NormalForce; 3] = [
    NormalForce::Tensile,
    NormalForce::Clamped,
    NormalForce::ClampedCorrected,
];
const DAMPING_MASSES: [DampingMass; 2] = [DampingMass::Body, DampingMass::Member];

impl Param {
    pub fn name(self) -> &'static str {
        match self {
            Param::Cor => "cor",
            Param::Friction => "friction",
            Param::NormalForce => "normal-force",
            Param::Modulus => "modulus",
            Param::DampingMass => "damping-mass",
        }
    }

    /// By name (`_` read as `-`).
    pub fn from_name(name: &str) -> Option<Self> {
        let n = name.trim().replace('_', "-");
        PARAMS.into_iter().find(|p| p.name() == n)
    }

    pub fn continuous(self) -> bool {
        matches!(self, Param::Cor | Param::Friction | Param::Modulus)
    }

    /// The search range of a continuous parameter, in its search coordinate (log10 Pa for the
    /// modulus, a decade either side of the set-up's), and the step of the local searches.
    fn range(self, own: &ContactMaterial) -> ([f64; 2], f64) {
        match self {
            Param::Cor => ([0.2, 0.98], 0.015),
            Param::Friction => ([0.0, 1.2], 0.04),
            Param::Modulus => {
                let l = own.particle.youngs.log10();
                ([l - 1.0, l + 1.0], 0.1)
            }
            Param::NormalForce | Param::DampingMass => ([0.0, 0.0], 0.0),
        }
    }

    /// The parameter's value in its search coordinate.
    pub fn get(self, m: &ContactMaterial) -> f64 {
        match self {
            Param::Cor => m.cor,
            Param::Friction => m.friction,
            Param::Modulus => m.particle.youngs.log10(),
            Param::NormalForce => m.normal_force as usize as f64,
            Param::DampingMass => m.damping_mass as usize as f64,
        }
    }

    fn set(self, m: &ContactMaterial, x: f64) -> ContactMaterial {
        let mut m = *m;
        match self {
            Param::Cor => m.cor = x,
            Param::Friction => m.friction = x,
            Param::Modulus => m.particle.youngs = 10f64.powf(x),
            Param::NormalForce => m.normal_force = NORMAL_FORCES[x as usize],
            Param::DampingMass => m.damping_mass = DAMPING_MASSES[x as usize],
        }
        m
    }

    /// The variants of a discrete parameter (as search coordinates).
    fn variants(self) -> std::ops::Range<usize> {
        match self {
            Param::NormalForce => 0..NORMAL_FORCES.len(),
            Param::DampingMass => 0..DAMPING_MASSES.len(),
            _ => 0..0,
        }
    }

    /// A value as reported: a number in SI units, or a variant's name.
    pub fn value(self, m: &ContactMaterial) -> Value {
        match self {
            Param::Cor => Value::Number(m.cor),
            Param::Friction => Value::Number(m.friction),
            Param::Modulus => Value::Number(m.particle.youngs),
            Param::NormalForce => Value::Name(m.normal_force.name().into()),
            Param::DampingMass => Value::Name(m.damping_mass.name().into()),
        }
    }
}

/// `--calibrate LIST`: comma-separated names, or `none`.
pub fn parse_list(s: &str) -> Result<Vec<Param>, String> {
    if s.trim() == "none" {
        return Ok(Vec::new());
    }
    let mut out = Vec::new();
    for n in s.split(',').filter(|n| !n.trim().is_empty()) {
        let p = Param::from_name(n).ok_or_else(|| {
            let valid: Vec<&str> = PARAMS.iter().map(|p| p.name()).collect();
            format!(
                "unknown parameter `{}` to calibrate; valid: {}, or none",
                n.trim(),
                valid.join(", ")
            )
        })?;
        if !out.contains(&p) {
            out.push(p);
        }
    }
    if out.is_empty() {
        return Err("give parameters to calibrate, or none".into());
    }
    Ok(out)
}

/// A reported value: a number or a variant's name.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Value {
    Number(f64),
    Name(String),
}

/// One calibrated parameter as reported.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Calibrated {
    pub parameter: String,
    pub value: Value,
    /// 90 % interval (continuous parameters; `null` for a variant).
    pub interval: Option<[f64; 2]>,
    pub default: Value,
    /// The fit ended on a bound of its search range: not a fit, the range is too narrow or the
    /// model cannot follow the data there.
    pub at_bound: bool,
    /// It moved significantly: the interval excludes the default, or (a variant) it beats the
    /// default in at least 95 % of the resamples.
    pub moved: bool,
    /// A variant: share of the resamples in which it beats the default variant.
    pub share: Option<f64>,
}

/// The objective of the fits: the calibration part's gap of a (base, effects) batch simulated with
/// the fitting seed.
pub(super) type Objective<'a> = dyn Fn(&Base, &Effects) -> f64 + Sync + 'a;

/// A point of the descent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Point {
    pub base: Base,
    pub fx: Effects,
    pub value: f64,
}

/// One local parabolic search of coordinate `x` (read and written through `get` and `set`) from
/// `p`: three points x0 - h, x0, x0 + h, stepping by h while the lowest is at an edge (at most four
/// steps, never past the bounds), then the parabola's vertex through the lowest and its neighbours.
pub(super) fn line(
    obj: &Objective<'_>,
    p: Point,
    get: &dyn Fn(&Point) -> f64,
    set: &dyn Fn(&Point, f64) -> Point,
    bounds: [f64; 2],
    h: f64,
) -> Point {
    let eval = |x: f64| {
        let q = set(&p, x.clamp(bounds[0], bounds[1]));
        let v = obj(&q.base, &q.fx);
        Point {
            value: if v.is_finite() { v } else { f64::INFINITY },
            ..q
        }
    };
    let mut c = get(&p);
    let mut mid = Point {
        value: if p.value.is_finite() {
            p.value
        } else {
            obj(&p.base, &p.fx)
        },
        ..p
    };
    let mut lo = eval(c - h);
    let mut hi = eval(c + h);
    for _ in 0..4 {
        if lo.value < mid.value && c - h > bounds[0] {
            (hi, mid, c) = (mid, lo, c - h);
            lo = eval(c - h);
        } else if hi.value < mid.value && c + h < bounds[1] {
            (lo, mid, c) = (mid, hi, c + h);
            hi = eval(c + h);
        } else {
            break;
        }
    }
    let (xl, xr) = ((c - h).max(bounds[0]), (c + h).min(bounds[1]));
    let best = [lo, mid, hi]
        .into_iter()
        .min_by(|a, b| a.value.total_cmp(&b.value))
        .unwrap_or(mid);
    // Vertex of the parabola through (xl, lo), (c, mid), (xr, hi).
    if !(lo.value.is_finite() && hi.value.is_finite()) {
        return best;
    }
    let v = parabola_vertex([xl, c, xr], [lo.value, mid.value, hi.value]).clamp(xl, xr);
    if (v - get(&best)).abs() < 1e-6 * h.max(1e-12) {
        return best;
    }
    let at_v = eval(v);
    if at_v.value < best.value { at_v } else { best }
}

/// Coordinate accessors of a base parameter.
fn getter(p: Param) -> impl Fn(&Point) -> f64 {
    move |q: &Point| p.get(&q.base.material)
}

fn setter(p: Param) -> impl Fn(&Point, f64) -> Point {
    move |q: &Point, x: f64| Point {
        base: Base {
            material: p.set(&q.base.material, x),
            ..q.base
        },
        value: f64::NAN,
        ..*q
    }
}

/// Grid points and golden-section steps of a base parameter's whole-range search.
const GLOBAL_GRID: usize = 4;
const GLOBAL_REFINE: usize = 4;

/// How the descent searches: full-range grid and golden-section steps, and the set-up's material
/// (for the modulus's range).
#[derive(Clone, Copy, Debug)]
pub(super) struct Search {
    pub grid: usize,
    pub refine: usize,
    pub own: ContactMaterial,
}

impl Search {
    /// A local search of base parameter `k` from `p`.
    pub fn local(&self, obj: &Objective<'_>, p: Point, k: Param) -> Point {
        let (range, h) = k.range(&self.own);
        line(obj, p, &getter(k), &setter(k), range, h)
    }

    /// A whole-range search of continuous base parameter `k` from `p` (a coarser grid than an
    /// effect's: the local searches after it refine).
    pub fn global(&self, obj: &Objective<'_>, p: Point, k: Param) -> Point {
        let (range, _) = k.range(&self.own);
        let set = setter(k);
        let mut f = |x: f64| {
            let q = set(&p, x);
            obj(&q.base, &q.fx)
        };
        let found = minimise(&mut f, range[0], range[1], GLOBAL_GRID, GLOBAL_REFINE);
        Point {
            value: found.value,
            ..set(&p, found.x)
        }
    }

    /// One round of local searches over the continuous parameters of `params`.
    pub fn round(&self, obj: &Objective<'_>, mut p: Point, params: &[Param]) -> Point {
        for &k in params.iter().filter(|k| k.continuous()) {
            p = self.local(obj, p, k);
        }
        p
    }

    /// The calibration of `params` from `start` (effects `start.fx` held): whole-range searches
    /// of the continuous ones, a local round, each variant of the discrete ones at the continuous
    /// values refitted for it, a last local round. Returns the fit and, per discrete parameter, the
    /// best point of each variant (for the share of resamples in which the chosen beats the default).
    pub fn calibrate(
        &self,
        obj: &Objective<'_>,
        start: Point,
        params: &[Param],
    ) -> (Point, Vec<(Param, Vec<Point>)>) {
        let mut p = Point {
            value: obj(&start.base, &start.fx),
            ..start
        };
        for &k in params.iter().filter(|k| k.continuous()) {
            p = self.global(obj, p, k);
        }
        p = self.round(obj, p, params);
        let mut variants = Vec::new();
        for &k in params.iter().filter(|k| !k.continuous()) {
            let here = k.get(&p.base.material) as usize;
            let pts: Vec<Point> = k
                .variants()
                .map(|v| {
                    if v == here {
                        p
                    } else {
                        let q = setter(k)(&p, v as f64);
                        let q = Point {
                            value: obj(&q.base, &q.fx),
                            ..q
                        };
                        self.round(obj, q, params)
                    }
                })
                .collect();
            if let Some(best) = pts.iter().min_by(|a, b| a.value.total_cmp(&b.value)) {
                p = *best;
            }
            variants.push((k, pts));
        }
        if !variants.is_empty() {
            p = self.round(obj, p, params);
        }
        (p, variants)
    }

    /// The joint fit of effect `e` with the continuous parameters of `params`, from the calibrated
    /// point `cal`: the strength over its whole range, a local round of the base parameters, a
    /// local search of the strength (the last two skipped when the strength fits at 0).
    pub fn joint(&self, obj: &Objective<'_>, cal: Point, e: Effect, params: &[Param]) -> Point {
        let [lo, hi] = e.spec().range;
        let set = move |q: &Point, s: f64| Point {
            fx: q.fx.with(e, s),
            value: f64::NAN,
            ..*q
        };
        let mut f = |s: f64| obj(&cal.base, &cal.fx.with(e, s));
        let found = minimise(&mut f, lo, hi, self.grid, self.refine);
        let mut p = Point {
            value: found.value,
            ..set(&cal, found.x)
        };
        // An effect fitted at 0 (or no better than the calibrated base) leaves the base as it is.
        if found.x > lo && found.value < cal.value && params.iter().any(|k| k.continuous()) {
            p = self.round(obj, p, params);
            p = line(obj, p, &|q| q.fx.get(e), &set, [lo, hi], (hi - lo) / 12.0);
        }
        p
    }
}

/// The calibration data's resampler: bootstrap resamples of the calibration part (impacts), or in
/// summary mode of the simulated batches (the same draw of indices for every batch, so the
/// comparison between profile points keeps its common random numbers).
pub(super) struct Resampler<'a> {
    pub f: &'a Frame,
    pub calib_rows: &'a [CollisionRow],
    pub boot: usize,
    pub seed: u64,
}

impl Resampler<'_> {
    /// `values[b][k]`: the calibration objective of batch `k` on resample `b`.
    pub fn objectives(&self, batches: &[&[CollisionRow]]) -> Vec<Vec<f64>> {
        let mut r = rng(self.seed, 9);
        let f = self.f;
        (0..self.boot)
            .map(|_| match &f.calib {
                Target::Impacts(_) => {
                    let t = Target::Impacts(Cols::resampled(self.calib_rows, &f.names, &mut r));
                    batches
                        .iter()
                        .map(|b| gap_of(&t, &f.scale, b, &f.names).0)
                        .collect()
                }
                Target::Summary(_) => {
                    let n = batches.iter().map(|b| b.len()).min().unwrap_or(0);
                    let pick: Vec<usize> = (0..n).map(|_| r.random_range(0..n.max(1))).collect();
                    batches
                        .iter()
                        .map(|b| {
                            let rows: Vec<CollisionRow> =
                                pick.iter().map(|&i| b[i].clone()).collect();
                            total(&per_observable(
                                &f.calib,
                                &f.scale,
                                &Cols::from_rows(&rows, &f.names),
                            ))
                        })
                        .collect()
                }
            })
            .collect()
    }

    /// The widening of a resampled spread for the side the resamples do not see.
    pub fn widening(&self, n_sim: usize) -> f64 {
        let n_cal = match &self.f.calib {
            Target::Impacts(_) => self.calib_rows.len(),
            Target::Summary(_) => self.f.n_meas,
        };
        let (seen, unseen) = match &self.f.calib {
            Target::Impacts(_) => (n_cal, n_sim),
            Target::Summary(_) => (n_sim, n_cal),
        };
        (1.0 + seen as f64 / unseen.max(1) as f64).sqrt()
    }
}

/// The 90 % interval of continuous parameter `k` at point `p` (the other parameters held), and
/// whether the fit lies on a bound of the range: the objective on x +- {1, 2, 3} steps, its minimum
/// located on each resample (parabola through the lowest and its neighbours), the percentiles
/// widened about the fit by [`Resampler::widening`].
pub(super) fn profile(
    search: &Search,
    batch: &dyn Fn(&Point) -> Option<std::sync::Arc<Vec<CollisionRow>>>,
    res: &Resampler<'_>,
    p: &Point,
    k: Param,
    n_sim: usize,
) -> ([f64; 2], bool) {
    let (range, h) = k.range(&search.own);
    let x0 = k.get(&p.base.material);
    let at_bound = x0 <= range[0] + 0.25 * h || x0 >= range[1] - 0.25 * h;
    let xs: Vec<f64> = (-3..=3)
        .map(|i| (x0 + f64::from(i) * h).clamp(range[0], range[1]))
        .collect();
    let set = setter(k);
    let rows: Vec<std::sync::Arc<Vec<CollisionRow>>> =
        match xs.iter().map(|&x| batch(&set(p, x))).collect::<Option<_>>() {
            Some(r) => r,
            None => return ([f64::NAN; 2], at_bound),
        };
    let slices: Vec<&[CollisionRow]> = rows.iter().map(|r| r.as_slice()).collect();
    let mut fits: Vec<f64> = res
        .objectives(&slices)
        .iter()
        .map(|v| vertex(&xs, v))
        .filter(|x| x.is_finite())
        .collect();
    fits.sort_by(f64::total_cmp);
    let q = |a: f64| crate::report::stats::quantile_sorted(&fits, a).unwrap_or(f64::NAN);
    let w = res.widening(n_sim);
    let (lo, hi) = (
        x0 - w * (x0 - q(0.05)).max(0.0),
        x0 + w * (q(0.95) - x0).max(0.0),
    );
    let (lo, hi) = (lo.max(range[0]), hi.min(range[1]));
    let out = if k == Param::Modulus {
        [10f64.powf(lo), 10f64.powf(hi)]
    } else {
        [lo, hi]
    };
    (out, at_bound)
}

/// The minimiser of values `v` at points `xs` (ascending): the parabola's vertex through the
/// lowest and its neighbours, kept inside them.
fn vertex(xs: &[f64], v: &[f64]) -> f64 {
    let Some(k) = (0..v.len()).min_by(|&a, &b| v[a].total_cmp(&v[b])) else {
        return f64::NAN;
    };
    if k == 0 || k + 1 == v.len() {
        return xs[k];
    }
    parabola_vertex([xs[k - 1], xs[k], xs[k + 1]], [v[k - 1], v[k], v[k + 1]])
        .clamp(xs[k - 1], xs[k + 1])
}

/// The vertex of the parabola through three points (the middle one where they are collinear).
fn parabola_vertex([a, b, c]: [f64; 3], [fa, fb, fc]: [f64; 3]) -> f64 {
    let den = (b - a) * (fb - fc) - (b - c) * (fb - fa);
    if den.abs() < 1e-300 || !den.is_finite() {
        return b;
    }
    let num = (b - a).powi(2) * (fb - fc) - (b - c).powi(2) * (fb - fa);
    b - 0.5 * num / den
}

/// The reported calibration of `params` at `p` against the set-up's `own` material: intervals of
/// the continuous ones, the share of resamples in which a discrete one's variant beats the
/// default (from `variants`, the best point of each variant, and their objective `resampled`).
pub(super) fn report(
    params: &[Param],
    p: &Point,
    own: &ContactMaterial,
    interval: &dyn Fn(Param) -> ([f64; 2], bool),
    variant_share: &dyn Fn(Param) -> Option<f64>,
) -> Vec<Calibrated> {
    params
        .iter()
        .map(|&k| {
            let m = &p.base.material;
            if k.continuous() {
                let (iv, at_bound) = interval(k);
                let d = match k.value(own) {
                    Value::Number(x) => x,
                    Value::Name(_) => f64::NAN,
                };
                Calibrated {
                    parameter: k.name().into(),
                    value: k.value(m),
                    interval: Some(iv),
                    default: k.value(own),
                    at_bound,
                    moved: !(iv[0] <= d && d <= iv[1]),
                    share: None,
                }
            } else {
                let same = k.get(m) == k.get(own);
                let share = if same { None } else { variant_share(k) };
                Calibrated {
                    parameter: k.name().into(),
                    value: k.value(m),
                    interval: None,
                    default: k.value(own),
                    at_bound: false,
                    moved: share.is_some_and(|s| s >= 0.95),
                    share,
                }
            }
        })
        .collect()
}

/// Words for calibrated parameters: "input COR 0.71 [0.69, 0.73] instead of 0.536".
pub fn words(c: &Calibrated) -> String {
    let label = match c.parameter.as_str() {
        "cor" => "input COR",
        "friction" => "friction",
        "modulus" => "Young's modulus",
        "normal-force" => "normal force",
        "damping-mass" => "damping mass",
        other => other,
    };
    let num = |v: f64| {
        if c.parameter == "modulus" {
            format!("{v:.3e} Pa")
        } else {
            format!("{v:.3}")
        }
    };
    let val = |v: &Value| match v {
        Value::Number(x) => num(*x),
        Value::Name(n) => n.clone(),
    };
    let mut s = format!("{label} {}", val(&c.value));
    if let Some([lo, hi]) = c.interval {
        s += &format!(" [{}, {}]", num(lo), num(hi));
    }
    if let Some(sh) = c.share {
        s += &format!(" (better in {:.0} % of resamples)", 100.0 * sh);
    }
    if c.value == c.default {
        s += " (the default, kept)";
    } else {
        s += &format!(" instead of {}", val(&c.default));
    }
    if c.at_bound {
        s += " (AT THE BOUND of its search range: not a fit)";
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_with_both_spellings_and_unknown_ones_list_the_valid() {
        assert_eq!(
            parse_list("cor, friction,normal_force").unwrap(),
            DEFAULT_CALIBRATE.to_vec()
        );
        assert_eq!(parse_list("none").unwrap(), Vec::new());
        let e = parse_list("cor,youngs").unwrap_err();
        assert!(e.contains("`youngs`") && e.contains("damping-mass") && e.contains("none"));
        for p in PARAMS {
            assert_eq!(Param::from_name(p.name()), Some(p));
        }
    }

    #[test]
    fn the_local_search_walks_to_an_interior_minimum_and_stops_at_a_bound() {
        let own = ContactMaterial::default();
        let search = Search {
            grid: 6,
            refine: 5,
            own,
        };
        let start = Point {
            base: Base {
                material: own,
                shape: 0,
            },
            fx: Effects::default(),
            value: f64::NAN,
        };
        let obj = |b: &Base, _: &Effects| (b.material.cor - 0.6).powi(2) + 1.0;
        let p = search.local(&obj, start, Param::Cor);
        assert!((p.base.material.cor - 0.6).abs() < 1e-3, "{p:?}");
        let obj = |b: &Base, _: &Effects| -b.material.friction;
        let p = search.local(&obj, start, Param::Friction);
        assert!((0.5..=0.5 + 5.0 * 0.04 + 1e-9).contains(&p.base.material.friction));
        let (p, _) = search.calibrate(&obj, start, &[Param::Friction]);
        assert!((p.base.material.friction - 1.2).abs() < 1e-9);
        // A variant is chosen where it is better.
        let obj = |b: &Base, _: &Effects| {
            (b.material.cor - 0.7).powi(2)
                + if b.material.normal_force == NormalForce::Clamped {
                    0.0
                } else {
                    0.1
                }
        };
        let (p, variants) = search.calibrate(&obj, start, &[Param::Cor, Param::NormalForce]);
        assert_eq!(p.base.material.normal_force, NormalForce::Clamped);
        assert!((p.base.material.cor - 0.7).abs() < 2e-3);
        assert_eq!(variants[0].1.len(), 3);
    }

    #[test]
    fn vertex_of_a_parabola_and_words_flag_a_bound() {
        let xs = [0.0, 1.0, 2.0, 3.0];
        let v: Vec<f64> = xs.iter().map(|x| (x - 1.3f64).powi(2)).collect();
        assert!((vertex(&xs, &v) - 1.3).abs() < 1e-9);
        assert_eq!(vertex(&xs, &[0.0, 1.0, 2.0, 3.0]), 0.0);
        let c = Calibrated {
            parameter: "cor".into(),
            value: Value::Number(0.98),
            interval: Some([0.97, 0.98]),
            default: Value::Number(0.536),
            at_bound: true,
            moved: true,
            share: None,
        };
        let w = words(&c);
        assert!(w.starts_with("input COR 0.980 [0.970, 0.980] instead of 0.536"));
        assert!(w.contains("AT THE BOUND"));
        // A variant the calibration kept is not reported as moved from itself.
        let kept = Calibrated {
            parameter: "normal-force".into(),
            value: Value::Name("tensile".into()),
            interval: None,
            default: Value::Name("tensile".into()),
            at_bound: false,
            moved: false,
            share: Some(0.4),
        };
        let w = words(&kept);
        assert!(!w.contains("instead of"), "{w}");
        assert!(w.ends_with("(the default, kept)"), "{w}");
    }
}
