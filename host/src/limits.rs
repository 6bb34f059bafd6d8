//! The size limits of every input, in one place: image headers, counts of the command line and of
//! the scenario files. Each is checked before anything of that size is allocated, so a hostile or
//! mistyped size is a clear error naming the limit, never an allocation abort or an endless run.
//! docs/limits.md lists the same figures (the README points there); change both together.

use thiserror::Error;

/// Longest side of an image (PGM, PNG, TIFF page), px.
pub const MAX_IMAGE_SIDE: u64 = 1 << 16;
/// Most pixels in one image (64 Mpx: 128 MB as 16-bit samples; a frame of the paper is 0.15 Mpx).
pub const MAX_IMAGE_PIXELS: u64 = 1 << 26;
/// Impacts of one `simulate` batch (`--n`, summed over all shards; what `merge` holds).
pub const MAX_IMPACTS: u64 = 1_000_000;
/// Member spheres of one clump (a clump CSV, `shape --max-spheres`; the built-ins have ~50).
pub const MAX_CLUMP_SPHERES: u64 = 100_000;
/// Clump files of one shape set (`simulate --shape-set DIR`).
pub const MAX_SHAPE_SET: u64 = 10_000;
/// Voxels of one CT stack (`shape --ct`), slices x width x height.
pub const MAX_STACK_VOXELS: u64 = 1 << 28;
/// Mean or SD of an impact velocity (`--vn`, `--vt`), m/s: a hundred times the contact law's
/// validity (about 8 m/s for the seed's material), which only warns.
pub const MAX_IMPACT_SPEED: f64 = 1000.0;
/// Camera frame rate (`--frame-rate`), frames per second.
pub const MAX_FRAME_RATE: f64 = 1e7;
/// Image scale (`--scale`), px per mm.
pub const MAX_SCALE: f64 = 1e6;
/// Impacts of one diagnosis batch or measurement: `diagnose --n-sim`, `--n-meas`, `--camera-n`
/// and the `n` of a measured summary (the diagnosis keeps several such batches at once).
pub const MAX_DIAGNOSIS_IMPACTS: u64 = 100_000;
/// Permutations and bootstrap resamples (`diagnose --perms`, `--boot`).
pub const MAX_RESAMPLES: u64 = 100_000;
/// Self-check trials (`diagnose --trials`).
pub const MAX_TRIALS: u64 = 1_000;
/// Trend bins (`frames`/`records --bins`, `--min-bin-count`).
pub const MAX_BINS: u64 = 1_000;
/// Rendered frames (`render --frames`, a scenario's `frames`): 20 s of the paper's camera.
pub const MAX_RENDER_FRAMES: u64 = 100_000;
/// Particles released over a rendered scenario (`release_rate_hz` x its duration).
pub const MAX_RENDER_PARTICLES: u64 = 100_000;
/// Release rate of a feeder, particles per second (`[feeder] release_rate_hz` of a render
/// scenario, `[release] saturation_per_s` of a feeder scenario; the paper's view holds at most 50).
pub const MAX_RELEASE_RATE_PER_S: f64 = 10_000.0;
/// Runs of the feeder's step response (`feeder --step-runs`).
pub const MAX_STEP_RUNS: u64 = 10_000;
/// Fixed frequencies of the feeder's sweep (`(max_hz - min_hz) / --sweep-step + 1`).
pub const MAX_SWEEP_POINTS: u64 = 1_000;
/// Frames of a benchmark's synthetic sequence (`bench frontend --frames`, `bench frames --frames`
/// and `--dense`): `bench frames` writes them to disk, `bench frontend` holds them in memory.
pub const MAX_BENCH_FRAMES: u64 = 10_000;
/// Pixels a benchmark holds in memory at once (`bench frontend`: frames x width x height; 512 MB
/// as 16-bit samples).
pub const MAX_BENCH_PIXELS: u64 = 1 << 28;
/// Blobs drawn per synthetic frame (`bench frontend --blobs`).
pub const MAX_BENCH_BLOBS: u64 = 100_000;
/// Timed repeats of a benchmark (`--repeats`).
pub const MAX_BENCH_REPEATS: u64 = 1_000;

/// A size or count above its limit (or one that is not a number).
#[derive(Clone, Debug, PartialEq, Error)]
#[error("{what} = {value} is above the limit of {limit}")]
pub struct LimitError {
    pub what: String,
    pub value: String,
    pub limit: String,
}

/// `Ok` when `value <= limit`; otherwise the error names `what` and the limit.
pub fn check(what: &str, value: u64, limit: u64) -> Result<(), LimitError> {
    if value <= limit {
        Ok(())
    } else {
        Err(LimitError {
            what: what.to_string(),
            value: value.to_string(),
            limit: limit.to_string(),
        })
    }
}

/// [`check`] for a rate or other real: also refuses NaN and infinities.
pub fn check_f64(what: &str, value: f64, limit: f64) -> Result<(), LimitError> {
    if value.is_finite() && value <= limit {
        Ok(())
    } else {
        Err(LimitError {
            what: what.to_string(),
            value: if value.abs() >= 1e6 {
                format!("{value:e}")
            } else {
                value.to_string()
            },
            limit: limit.to_string(),
        })
    }
}

/// An image header's size: each side 1..=[`MAX_IMAGE_SIDE`], at most [`MAX_IMAGE_PIXELS`].
pub fn check_image(width: u64, height: u64) -> Result<(), LimitError> {
    check("image width", width, MAX_IMAGE_SIDE)?;
    check("image height", height, MAX_IMAGE_SIDE)?;
    check(
        &format!("image pixels ({width}x{height})"),
        width.saturating_mul(height),
        MAX_IMAGE_PIXELS,
    )
}

/// The dotted name of the first float in `v` that is NaN or infinite (scenario files: a NaN
/// passes no comparison, so range checks alone would let it by).
pub fn first_non_finite(v: &toml::Value) -> Option<String> {
    fn at(v: &toml::Value, path: &str) -> Option<String> {
        let join = |k: &str| {
            if path.is_empty() {
                k.to_string()
            } else {
                format!("{path}.{k}")
            }
        };
        match v {
            toml::Value::Float(x) if !x.is_finite() => Some(path.to_string()),
            toml::Value::Table(t) => t.iter().find_map(|(k, v)| at(v, &join(k))),
            toml::Value::Array(a) => a
                .iter()
                .enumerate()
                .find_map(|(i, v)| at(v, &format!("{path}[{i}]"))),
            _ => None,
        }
    }
    at(v, "")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_name_what_and_the_limit() {
        assert!(check("--n", MAX_IMPACTS, MAX_IMPACTS).is_ok());
        let e = check("--n", u64::MAX, MAX_IMPACTS).unwrap_err().to_string();
        assert!(e.contains("--n") && e.contains("1000000"), "{e}");
        assert!(check_f64("rate", f64::NAN, 1.0).is_err());
        assert!(check_f64("rate", f64::INFINITY, 1.0).is_err());
        assert!(check_image(384, 384).is_ok());
        assert!(check_image(100_000, 1).is_err());
        assert!(check_image(65_536, 65_536).is_err());
        let e = check_image(30_000, 30_000).unwrap_err().to_string();
        assert!(e.contains("30000x30000"), "{e}");
        let v: toml::Value = toml::from_str("a = 1.0\n[b]\nc = [0.5, nan]\n").unwrap();
        assert_eq!(first_non_finite(&v).as_deref(), Some("b.c[1]"));
    }
}
