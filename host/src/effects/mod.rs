//! Unmodelled effects as switchable models for the sim-to-real diagnosis: each has one strength
//! parameter (0 = off), a physical meaning and a plausible range. Four act on the impact itself
//! (contact forces, start state, velocity-dependent COR), one on the shape drawn per particle, and
//! two on what the camera reports (flight drag in the 25-frame windows, the measurement lens).

pub mod start;

use serde::Serialize;

/// The candidate effects, in the order `--list-effects` prints them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Effect {
    Drag,
    RollingResistance,
    Adhesion,
    SubstrateRoughness,
    Plasticity,
    ShapePopulation,
    InitialSpin,
    Lens,
}

/// What `--list-effects` prints of an effect.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EffectSpec {
    pub name: &'static str,
    pub parameter: &'static str,
    pub unit: &'static str,
    pub range: [f64; 2],
    pub meaning: &'static str,
    /// How `--observe camera` renders it (`simulation::rendered`).
    pub camera: &'static str,
}

pub const ALL: [Effect; 8] = [
    Effect::Drag,
    Effect::RollingResistance,
    Effect::Adhesion,
    Effect::SubstrateRoughness,
    Effect::Plasticity,
    Effect::ShapePopulation,
    Effect::InitialSpin,
    Effect::Lens,
];

impl Effect {
    pub fn spec(self) -> EffectSpec {
        let (name, parameter, unit, range, meaning) = match self {
            Effect::Drag => (
                "drag",
                "k_drag",
                "1 (multiple of Schiller-Naumann)",
                [0.0, 3.0],
                "air drag on the flight inside the 25-frame windows before and after the impact \
                 (Schiller-Naumann on the volume-equivalent sphere, air at 20 C, times k_drag): \
                 the windowed means see a decelerated particle; lowers the measured v2 and en",
            ),
            Effect::RollingResistance => (
                "rolling_resistance",
                "mu_r",
                "1",
                [0.0, 0.3],
                "constant directional rolling-resistance torque mu_r R* |F_n| against the rolling \
                 spin at every contact (EPSD type A): lowers the rebound spin omega2",
            ),
            Effect::Adhesion => (
                "adhesion",
                "w",
                "J/m^2",
                [0.0, 0.5],
                "DMT pull-off force 2 pi w R* resisting separation on the unloading branch of every \
                 contact (adhesion hysteresis): dissipates ~F_ad d_max, lowers en most at low \
                 impact speed",
            ),
            Effect::SubstrateRoughness => (
                "substrate_roughness",
                "sigma_tilt",
                "deg",
                [0.0, 15.0],
                "random local tilt of the wall normal per impact (isotropic, RMS tilt angle): the \
                 rebound direction scatters, widens dtheta and theta2",
            ),
            Effect::Plasticity => (
                "plasticity",
                "1/v_y",
                "s/m",
                [0.0, 20.0],
                "elastic-plastic yield (Thornton-Ning 1998): above the yield velocity v_y the \
                 contact's COR is multiplied by e_TN(v_n/v_y) ~ (v_n/v_y)^(-1/4); 0 = never yields",
            ),
            Effect::ShapePopulation => (
                "shape_population",
                "sigma_ln_aspect",
                "1",
                [0.0, 0.4],
                "shapes drawn per particle from a set: the chosen shape stretched along its axis of \
                 least inertia by a lognormal factor (SD of its log), volume kept; widens e and en",
            ),
            Effect::InitialSpin => (
                "initial_spin",
                "omega_rms",
                "rev/s",
                [0.0, 60.0],
                "spin when leaving the feeder: isotropic random spin at the impact with this RMS \
                 rotational frequency; friction resets most of it, the tumbling filter sees it",
            ),
            Effect::Lens => (
                "lens",
                "jitter",
                "1 (multiple of nominal noise)",
                [0.0, 3.0],
                "the measurement: camera-plane projection, 25-frame windowed means under gravity, \
                 the focus and tumbling qualification filters, and segmentation jitter (at 1: \
                 centroid 0.15 px, spin 100 rev/s RMS on 3-7 px blobs) scaled by this factor",
            ),
        };
        let camera = match self {
            Effect::Drag => {
                "the rendered flight flies in real air (k_drag = 1 of the stand-in); k_drag adds \
                 k_drag times its drag"
            }
            Effect::RollingResistance | Effect::Adhesion | Effect::Plasticity => {
                "in the rendered flight's contact"
            }
            Effect::SubstrateRoughness => {
                "the wall's facet at the contact tilted (the same tilt per particle), the rendered \
                 rebound leaving in the turned direction"
            }
            Effect::ShapePopulation => "the rendered body is the particle's drawn shape",
            Effect::InitialSpin => "the rendered flight starts with the spin",
            Effect::Lens => "the rendered sensor's noise (shot and read) times 1 + jitter",
        };
        EffectSpec {
            name,
            parameter,
            unit,
            range,
            meaning,
            camera,
        }
    }

    pub fn name(self) -> &'static str {
        self.spec().name
    }

    pub fn from_name(name: &str) -> Option<Self> {
        ALL.into_iter().find(|e| e.name() == name.trim())
    }
}

/// The strength of every effect (0 = off); the default is the plain model.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Effects {
    pub drag: f64,
    pub rolling_resistance: f64,
    pub adhesion: f64,
    pub substrate_roughness: f64,
    pub plasticity: f64,
    pub shape_population: f64,
    pub initial_spin: f64,
    pub lens: f64,
}

impl Effects {
    pub fn get(&self, e: Effect) -> f64 {
        match e {
            Effect::Drag => self.drag,
            Effect::RollingResistance => self.rolling_resistance,
            Effect::Adhesion => self.adhesion,
            Effect::SubstrateRoughness => self.substrate_roughness,
            Effect::Plasticity => self.plasticity,
            Effect::ShapePopulation => self.shape_population,
            Effect::InitialSpin => self.initial_spin,
            Effect::Lens => self.lens,
        }
    }

    pub fn set(&mut self, e: Effect, v: f64) {
        let slot = match e {
            Effect::Drag => &mut self.drag,
            Effect::RollingResistance => &mut self.rolling_resistance,
            Effect::Adhesion => &mut self.adhesion,
            Effect::SubstrateRoughness => &mut self.substrate_roughness,
            Effect::Plasticity => &mut self.plasticity,
            Effect::ShapePopulation => &mut self.shape_population,
            Effect::InitialSpin => &mut self.initial_spin,
            Effect::Lens => &mut self.lens,
        };
        *slot = v;
    }

    /// The set of `--effect NAME=VALUE` pairs, all else off (the last value of a name counts).
    pub fn from_list(list: &[(Effect, f64)]) -> Self {
        let mut fx = Self::default();
        for (e, v) in list {
            fx.set(*e, *v);
        }
        fx
    }

    /// This set with effect `e` at strength `v`.
    pub fn with(mut self, e: Effect, v: f64) -> Self {
        self.set(e, v);
        self
    }

    /// The strengths' bits in `ALL` order (a hashable key of the set).
    pub fn bits(&self) -> [u64; 8] {
        ALL.map(|e| self.get(e).to_bits())
    }

    /// The effects that are on, with their strengths.
    pub fn active(&self) -> Vec<(Effect, f64)> {
        ALL.into_iter()
            .map(|e| (e, self.get(e)))
            .filter(|(_, v)| *v != 0.0)
            .collect()
    }
}

/// Why an `--effect NAME=VALUE` was refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EffectError {
    #[error("expected NAME=VALUE, got `{0}`")]
    Syntax(String),
    #[error("unknown effect `{0}` (one of {names})", names = ALL.map(Effect::name).join(", "))]
    Unknown(String),
    #[error("bad value `{value}` for {name}")]
    Value { name: String, value: String },
    #[error(
        "{name}={value}: strength must be >= 0 and at most twice the plausible range [{lo}, {hi}]"
    )]
    OutOfRange {
        name: String,
        value: f64,
        lo: f64,
        hi: f64,
    },
}

/// Parse `NAME=VALUE` (the `--effect` flag); the value must lie in the effect's range.
pub fn parse_effect(s: &str) -> Result<(Effect, f64), EffectError> {
    let (n, v) = s
        .split_once('=')
        .ok_or_else(|| EffectError::Syntax(s.to_string()))?;
    let e = Effect::from_name(n).ok_or_else(|| EffectError::Unknown(n.to_string()))?;
    let value: f64 = v.trim().parse().map_err(|_| EffectError::Value {
        name: n.to_string(),
        value: v.to_string(),
    })?;
    let [lo, hi] = e.spec().range;
    if !(value.is_finite() && value >= 0.0 && value <= 2.0 * hi.max(lo)) {
        return Err(EffectError::OutOfRange {
            name: n.to_string(),
            value,
            lo,
            hi,
        });
    }
    Ok((e, value))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_ranges_are_valid() {
        for e in ALL {
            assert_eq!(Effect::from_name(e.name()), Some(e));
            let [lo, hi] = e.spec().range;
            assert!(lo == 0.0 && hi > lo, "{:?}", e);
        }
        assert_eq!(parse_effect("adhesion=0.1"), Ok((Effect::Adhesion, 0.1)));
        assert!(parse_effect("adhesion").is_err());
        assert!(
            parse_effect("glue=1")
                .unwrap_err()
                .to_string()
                .contains("unknown")
        );
        assert!(parse_effect("drag=-1").is_err());
        let fx = Effects::default().with(Effect::Lens, 1.0);
        assert_eq!(fx.active(), vec![(Effect::Lens, 1.0)]);
    }
}
