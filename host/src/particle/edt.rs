//! Exact Euclidean distance transform (Felzenszwalb & Huttenlocher, "Distance transforms of sampled
//! functions", Theory of Computing 8, 2012): the squared distance from every cell to the nearest
//! background cell, computed separably one axis at a time (the 1-D lower envelope of parabolas), in
//! O(cells) for any number of dimensions. Used in 2-D for the inscribed circles of a silhouette and
//! in 3-D for the inscribed spheres of a voxel body (CT input).

/// Squared distance (in cells) from each cell to the nearest cell where `inside` is false.
/// `dims` lists the axis lengths, the first axis varying fastest (row-major `x, y, z`).
/// Cells of a grid without background get `f32::INFINITY`. Callers that want the region beyond the
/// grid to count as background pad the grid with one background cell on each side.
pub fn squared_edt(inside: &[bool], dims: &[usize]) -> Vec<f32> {
    let n: usize = dims.iter().product();
    assert_eq!(inside.len(), n, "grid size does not match its dimensions");
    let mut grid: Vec<f64> = inside
        .iter()
        .map(|&i| if i { f64::INFINITY } else { 0.0 })
        .collect();
    let longest = dims.iter().copied().max().unwrap_or(0);
    let mut line = vec![0.0f64; longest];
    let mut out = vec![0.0f64; longest];
    let mut v = vec![0usize; longest];
    let mut z = vec![0.0f64; longest + 1];
    let mut stride = 1usize;
    for &len in dims {
        if len == 0 {
            return Vec::new();
        }
        // Every line along this axis starts at an index whose coordinate on the axis is 0.
        let block = stride * len;
        for start in (0..n).filter(|s| s % block < stride) {
            for (t, slot) in line[..len].iter_mut().enumerate() {
                *slot = grid[start + t * stride];
            }
            dt1d(&line[..len], &mut out[..len], &mut v, &mut z);
            for (t, value) in out[..len].iter().enumerate() {
                grid[start + t * stride] = *value;
            }
        }
        stride = block;
    }
    grid.into_iter().map(|d| d as f32).collect()
}

/// The 1-D transform d(q) = min_p ((q - p)^2 + f(p)) by the lower envelope of parabolas.
fn dt1d(f: &[f64], d: &mut [f64], v: &mut [usize], z: &mut [f64]) {
    let n = f.len();
    // Parabolas rooted at infinite values do not take part; a line without any finite value stays
    // infinite.
    let mut k: usize = 0;
    let mut have = false;
    for q in 0..n {
        if !f[q].is_finite() {
            continue;
        }
        if !have {
            v[0] = q;
            z[0] = f64::NEG_INFINITY;
            z[1] = f64::INFINITY;
            have = true;
            continue;
        }
        // z[0] is -inf, so the envelope never pops below its first parabola.
        let mut s;
        loop {
            let p = v[k];
            s = ((f[q] + (q * q) as f64) - (f[p] + (p * p) as f64)) / (2.0 * (q - p) as f64);
            if s <= z[k] {
                k -= 1;
            } else {
                break;
            }
        }
        k += 1;
        v[k] = q;
        z[k] = s;
        z[k + 1] = f64::INFINITY;
    }
    if !have {
        d.fill(f64::INFINITY);
        return;
    }
    let mut k = 0;
    for (q, out) in d.iter_mut().enumerate() {
        while z[k + 1] < q as f64 {
            k += 1;
        }
        let p = v[k];
        let dq = q as f64 - p as f64;
        *out = dq * dq + f[p];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn brute(inside: &[bool], dims: &[usize]) -> Vec<f32> {
        let coords = |idx: usize| {
            let mut c = Vec::with_capacity(dims.len());
            let mut rest = idx;
            for &len in dims {
                c.push((rest % len) as i64);
                rest /= len;
            }
            c
        };
        (0..inside.len())
            .map(|i| {
                let ci = coords(i);
                (0..inside.len())
                    .filter(|&j| !inside[j])
                    .map(|j| {
                        let cj = coords(j);
                        ci.iter()
                            .zip(&cj)
                            .map(|(a, b)| ((a - b) * (a - b)) as f32)
                            .sum::<f32>()
                    })
                    .fold(f32::INFINITY, f32::min)
            })
            .collect()
    }

    proptest! {
        #[test]
        fn edt_2d_matches_brute_force(w in 1usize..12, h in 1usize..12, bits in proptest::collection::vec(0u8..4, 144)) {
            let inside: Vec<bool> = bits[..w * h].iter().map(|&b| b != 0).collect();
            prop_assert_eq!(squared_edt(&inside, &[w, h]), brute(&inside, &[w, h]));
        }

        #[test]
        fn edt_3d_matches_brute_force(w in 1usize..7, h in 1usize..7, d in 1usize..7, bits in proptest::collection::vec(0u8..5, 216)) {
            let inside: Vec<bool> = bits[..w * h * d].iter().map(|&b| b != 0).collect();
            prop_assert_eq!(squared_edt(&inside, &[w, h, d]), brute(&inside, &[w, h, d]));
        }
    }

    #[test]
    fn single_background_cell_gives_squared_distances() {
        let mut inside = vec![true; 25];
        inside[12] = false;
        let d = squared_edt(&inside, &[5, 5]);
        assert_eq!(d[0], 8.0);
        assert_eq!(d[12], 0.0);
        assert_eq!(d[14], 4.0);
    }
}
