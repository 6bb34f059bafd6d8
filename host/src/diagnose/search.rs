//! Bounded 1-D search of an effect's strength: a grid over [lo, hi] (0 included), then golden
//! section inside the bracket around the best grid point. The objective is evaluated with common
//! random numbers (the caller simulates every strength with the same seed), so differences between
//! strengths are the effect's, not the noise's.

/// The minimiser found and its objective value; every evaluation is kept in `trace`.
#[derive(Clone, Debug, PartialEq)]
pub struct Found {
    pub x: f64,
    pub value: f64,
    pub trace: Vec<(f64, f64)>,
}

pub fn minimise(
    f: &mut dyn FnMut(f64) -> f64,
    lo: f64,
    hi: f64,
    grid: usize,
    refine: usize,
) -> Found {
    let grid = grid.max(2);
    let mut trace: Vec<(f64, f64)> = Vec::new();
    let mut eval = |x: f64, trace: &mut Vec<(f64, f64)>| {
        let v = f(x);
        let v = if v.is_finite() { v } else { f64::INFINITY };
        trace.push((x, v));
        v
    };
    let xs: Vec<f64> = (0..=grid)
        .map(|k| lo + (hi - lo) * k as f64 / grid as f64)
        .collect();
    let vs: Vec<f64> = xs.iter().map(|&x| eval(x, &mut trace)).collect();
    let k = (0..vs.len())
        .min_by(|&a, &b| vs[a].total_cmp(&vs[b]))
        .unwrap_or(0);
    let (mut a, mut b) = (xs[k.saturating_sub(1)], xs[(k + 1).min(grid)]);
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (eval(c, &mut trace), eval(d, &mut trace));
    for _ in 0..refine.saturating_sub(2) {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = eval(c, &mut trace);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = eval(d, &mut trace);
        }
    }
    let best = trace
        .iter()
        .copied()
        .min_by(|p, q| p.1.total_cmp(&q.1))
        .unwrap_or((lo, f64::INFINITY));
    Found {
        x: best.0,
        value: best.1,
        trace,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_interior_and_boundary_minima_within_the_bounds() {
        let mut f = |x: f64| (x - 0.37).powi(2);
        let r = minimise(&mut f, 0.0, 1.0, 6, 8);
        assert!((r.x - 0.37).abs() < 0.03, "{}", r.x);
        assert_eq!(r.trace.len(), 7 + 8);
        let mut g = |x: f64| x;
        assert_eq!(minimise(&mut g, 0.0, 2.0, 6, 5).x, 0.0);
        let mut h = |x: f64| if x > 1.9 { -1.0 } else { f64::NAN };
        let r = minimise(&mut h, 0.0, 2.0, 6, 5);
        assert!(r.x > 1.9 && r.x <= 2.0);
    }
}
