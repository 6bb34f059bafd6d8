//! The feeder scenario: every parameter with its documented default (the paper's set-up where the
//! seed gives one: 50-80 Hz feeder, 150 mm drop, 13.5 mm view, 5000 fps, at most 50 in view).

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::experiment::JIANG2019;

#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("cannot read feeder scenario {path}: {source}")]
    Read {
        path: String,
        source: std::io::Error,
    },
    #[error("feeder scenario {path}: {source}")]
    Parse {
        path: String,
        source: toml::de::Error,
    },
    #[error("feeder scenario: {0}")]
    Invalid(String),
}

/// Release of particles by the vibratory feeder (rates in particles per second).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct Release {
    /// No release below this frequency (Hz).
    pub threshold_hz: f64,
    /// Slope of the release rate just above the threshold (particles/s per Hz).
    pub gain_per_hz: f64,
    /// Saturation: rate = sat * (1 - exp(-gain (f - th) / sat)).
    pub saturation_per_s: f64,
    /// First-order lag of the feeder's mechanics (s).
    pub lag_s: f64,
    /// Mean particles per release event (1 + Poisson(mean - 1)): clumps released together.
    pub burst_mean: f64,
    /// Relative change of the release rate per second as the feeder empties (fill level).
    pub fill_drift_per_s: f64,
    /// Moisture: relative amplitude and period of a slow sinusoidal change of the release rate.
    pub moisture_amplitude: f64,
    pub moisture_period_s: f64,
}

impl Default for Release {
    fn default() -> Self {
        Self {
            threshold_hz: 52.0,
            gain_per_hz: 16.0,
            saturation_per_s: 600.0,
            lag_s: 0.08,
            burst_mean: 1.3,
            fill_drift_per_s: -0.001,
            moisture_amplitude: 0.05,
            moisture_period_s: 40.0,
        }
    }
}

/// A new powder poured in at `at_s`: the release curve changes at once.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct Step {
    /// Time of the step (s); negative or beyond the run: no step.
    pub at_s: f64,
    /// Factor on the release gain and saturation.
    pub gain_factor: f64,
    /// Change of the threshold (Hz).
    pub threshold_shift_hz: f64,
    /// Mean burst size after the step.
    pub burst_mean: f64,
}

impl Default for Step {
    fn default() -> Self {
        Self {
            at_s: 60.0,
            gain_factor: 0.75,
            threshold_shift_hz: 1.0,
            burst_mean: 1.4,
        }
    }
}

/// The flight from the channel tip into the view (SI).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct Flight {
    /// Fall from the channel tip to the top of the view (m); Section 2.1: 150 mm.
    pub drop_height_m: f64,
    /// Volume-equivalent diameter (m) and density (kg/m3, the solid density of Table 1) of the
    /// particles; 148 um (P1's minor axis) gives the paper's 0.64 m/s at impact.
    pub diameter_m: f64,
    pub density_kg_m3: f64,
    /// Spread of the fall time (s, standard deviation): release position along the channel.
    pub fall_time_sd_s: f64,
    /// Height of the view (m; 384 px at 28.4 px/mm) and depth of the substrate below its top.
    pub view_height_m: f64,
    pub substrate_depth_m: f64,
    /// Normal restitution used for the rebound flight inside the view (Table 4: 0.536).
    pub restitution: f64,
    /// Relative spread of the dwell in view (lognormal sigma).
    pub dwell_sigma: f64,
}

impl Default for Flight {
    fn default() -> Self {
        Self {
            drop_height_m: JIANG2019.drop_height_m,
            diameter_m: 148e-6,
            density_kg_m3: 1500.0,
            fall_time_sd_s: 0.005,
            view_height_m: f64::from(JIANG2019.height_px) / JIANG2019.px_per_m(),
            substrate_depth_m: 0.8 * f64::from(JIANG2019.height_px) / JIANG2019.px_per_m(),
            restitution: 0.536,
            dwell_sigma: 0.2,
        }
    }
}

/// What the analyser makes of the particles in view.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct View {
    /// Probability per particle already in view that a new track gets merged or mismatched.
    pub ambiguity_per_particle: f64,
    /// Extra probability per sibling of the same burst (released together, they fly close).
    pub ambiguity_per_sibling: f64,
    /// Share of ambiguity events that are merges (the others are ambiguous matches).
    pub merge_share: f64,
    /// Probability that an unambiguous track's impact qualifies (depth of field, tumbling, ...).
    pub qualify_probability: f64,
    /// Relative weights of the other reject reasons: area_cv, aspect_cv, pre_rotation, border,
    /// short_after.
    pub reject_weights: [f64; 5],
}

impl Default for View {
    fn default() -> Self {
        Self {
            ambiguity_per_particle: 0.001,
            ambiguity_per_sibling: 0.005,
            merge_share: 0.3,
            qualify_probability: 0.12,
            reject_weights: [0.5, 0.2, 0.1, 0.1, 0.1],
        }
    }
}

/// The whole scenario.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct FeederScenario {
    pub seed: u64,
    pub frame_rate_hz: f64,
    /// The feeder's allowed range (Hz), Table 1: 50-80.
    pub min_hz: f64,
    pub max_hz: f64,
    /// The limits the controller works to: ambiguity per track and particles in view.
    pub ambiguity_ceiling: f64,
    pub max_in_view: u32,
    pub release: Release,
    pub step: Step,
    pub flight: Flight,
    pub view: View,
}

impl Default for FeederScenario {
    fn default() -> Self {
        Self::jiang2019()
    }
}

impl FeederScenario {
    /// The paper's set-up with the default feeder model.
    pub fn jiang2019() -> Self {
        Self {
            seed: 1,
            frame_rate_hz: JIANG2019.frame_rate_hz,
            min_hz: 50.0,
            max_hz: 80.0,
            ambiguity_ceiling: 0.02,
            max_in_view: 50,
            release: Release::default(),
            step: Step::default(),
            flight: Flight::default(),
            view: View::default(),
        }
    }

    /// The same scenario without drifts and without the step.
    pub fn stationary(&self) -> Self {
        let mut s = self.clone();
        s.release.fill_drift_per_s = 0.0;
        s.release.moisture_amplitude = 0.0;
        s.step.at_s = -1.0;
        s
    }

    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let p = path.display().to_string();
        Self::load_inner(path).map_err(|e| match e {
            ScenarioError::Invalid(m) => ScenarioError::Invalid(format!("{p}: {m}")),
            other => other,
        })
    }

    fn load_inner(path: &Path) -> Result<Self, ScenarioError> {
        let p = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
            path: p.clone(),
            source,
        })?;
        let s: Self =
            toml::from_str(&text).map_err(|source| ScenarioError::Parse { path: p, source })?;
        s.validate()?;
        Ok(s)
    }

    pub fn validate(&self) -> Result<(), ScenarioError> {
        let bad = |m: &str| Err(ScenarioError::Invalid(m.to_string()));
        let r = &self.release;
        // Every number must be a number: a NaN passes no comparison, so it would slip through
        // the range checks below as "not out of range".
        if let Some(field) = toml::Value::try_from(self)
            .ok()
            .and_then(|v| crate::limits::first_non_finite(&v))
        {
            return Err(ScenarioError::Invalid(format!(
                "{field} is not a finite number"
            )));
        }
        let rate_limit = crate::limits::MAX_RELEASE_RATE_PER_S;
        let peak = r.saturation_per_s * self.step.gain_factor.max(1.0);
        if let Err(e) = crate::limits::check_f64(
            "release.saturation_per_s (x step.gain_factor when above 1)",
            peak,
            rate_limit,
        ) {
            return Err(ScenarioError::Invalid(e.to_string()));
        }
        if !(self.frame_rate_hz >= 100.0 && self.frame_rate_hz <= 1e6) {
            return bad("frame_rate_hz must be in 100..1e6");
        }
        if !(self.min_hz > 0.0 && self.min_hz < self.max_hz && self.max_hz < 1000.0) {
            return bad("need 0 < min_hz < max_hz < 1000");
        }
        if !(self.ambiguity_ceiling > 0.0 && self.ambiguity_ceiling < 1.0) {
            return bad("ambiguity_ceiling must be in (0, 1)");
        }
        if !(r.gain_per_hz >= 0.0 && r.saturation_per_s > 0.0 && r.lag_s >= 0.0) {
            return bad("release: gain >= 0, saturation > 0, lag >= 0");
        }
        if !(r.burst_mean >= 1.0 && self.step.burst_mean >= 1.0) {
            return bad("burst_mean must be >= 1");
        }
        if self.step.gain_factor.is_nan()
            || self.step.gain_factor < 0.0
            || !(r.moisture_period_s.is_finite() && r.moisture_period_s > 0.0)
        {
            return bad("step.gain_factor >= 0 and a finite, positive moisture period");
        }
        let f = &self.flight;
        if !(f.drop_height_m > 0.0 && f.diameter_m > 0.0 && f.density_kg_m3 > 1.2) {
            return bad("flight: positive drop height and diameter, density above air");
        }
        if !(f.substrate_depth_m > 0.0 && f.substrate_depth_m <= f.view_height_m) {
            return bad("flight: substrate inside the view");
        }
        if !(f.restitution > 0.0 && f.restitution < 1.0) || f.fall_time_sd_s < 0.0 {
            return bad("flight: restitution in (0, 1), fall_time_sd_s >= 0");
        }
        // The simulation keeps an event wheel as long as the slowest fall and dwell (6 SD, in
        // frames): these bounds keep it within memory (at most ~1e8 frames at 1e6 fps).
        if f.fall_time_sd_s > 10.0 || !(0.0..=3.0).contains(&f.dwell_sigma) {
            return bad("flight: fall_time_sd_s at most 10 s and dwell_sigma in [0, 3]");
        }
        let v = &self.view;
        let probs = [
            v.ambiguity_per_particle,
            v.ambiguity_per_sibling,
            v.merge_share,
            v.qualify_probability,
        ];
        if probs.iter().any(|p| !(0.0..=1.0).contains(p)) {
            return bad("view: probabilities in [0, 1]");
        }
        if v.reject_weights.iter().any(|w| w.is_nan() || *w < 0.0)
            || v.reject_weights.iter().sum::<f64>() <= 0.0
        {
            return bad("view: reject weights >= 0, not all 0");
        }
        Ok(())
    }

    /// Release rate (particles/s) at the feeder's effective frequency `f_hz`, time `t_s`.
    pub fn release_rate(&self, f_hz: f64, t_s: f64) -> f64 {
        let r = &self.release;
        let stepped = self.step.at_s >= 0.0 && t_s >= self.step.at_s;
        let (k, th) = if stepped {
            (
                self.step.gain_factor,
                r.threshold_hz + self.step.threshold_shift_hz,
            )
        } else {
            (1.0, r.threshold_hz)
        };
        let x = f_hz - th;
        if x <= 0.0 {
            return 0.0;
        }
        let sat = r.saturation_per_s * k;
        let base = sat * (1.0 - (-(r.gain_per_hz * k) * x / sat).exp());
        let fill = (1.0 + r.fill_drift_per_s * t_s).max(0.0);
        let moist =
            1.0 + r.moisture_amplitude * (std::f64::consts::TAU * t_s / r.moisture_period_s).sin();
        base * fill * moist.max(0.0)
    }

    pub fn burst_mean(&self, t_s: f64) -> f64 {
        if self.step.at_s >= 0.0 && t_s >= self.step.at_s {
            self.step.burst_mean
        } else {
            self.release.burst_mean
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_numbers_and_huge_rates_are_refused_by_name() {
        let nan = "[release]\nthreshold_hz = nan\n";
        let s: FeederScenario = toml::from_str(nan).unwrap();
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("release.threshold_hz"), "{e}");
        let inf = "[flight]\ndrop_height_m = inf\n";
        let s: FeederScenario = toml::from_str(inf).unwrap();
        assert!(
            s.validate()
                .unwrap_err()
                .to_string()
                .contains("drop_height_m")
        );
        let huge = "[release]\nsaturation_per_s = 1e12\n";
        let s: FeederScenario = toml::from_str(huge).unwrap();
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("saturation_per_s") && e.contains("limit"), "{e}");
        assert!(FeederScenario::jiang2019().validate().is_ok());
    }
}
