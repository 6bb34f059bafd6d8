//! The `scenario` file (TOML): feeder, particles, substrate, camera, air, duration and seed. Every
//! field has the paper's default (`Scenario::jiang2019()`); a file gives only what it changes.
//! Lengths in the file are in mm where the name says so, everything else SI.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::thin_lens::{Optics, OpticsError};
use crate::dem::air::{Air, AirError};
use crate::dem::material::{
    ContactMaterial, Elastic, FRICTION, INPUT_COR, MALTODEXTRIN, MaterialError,
};
use crate::dem::shape::Model;
use crate::experiment::JIANG2019;
use crate::particle::ParticleError;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Feeder {
    /// Tip of the feeder channel (mm, world: x across, y up from the substrate, z along the optical
    /// axis, 0 = focal plane). The paper: 150 mm above the substrate, above the view's centre.
    pub tip_mm: [f64; 3],
    /// Mean release rate (particles/s, Poisson). Not given by the paper; ~10 particles in view.
    pub release_rate_hz: f64,
    /// Standard deviation of the release position across the optical axis (x, mm).
    pub spread_across_mm: f64,
    /// Standard deviation of the release position along the optical axis (z, mm).
    pub spread_along_mm: f64,
    /// Standard deviation of each component of the release velocity (m/s).
    pub velocity_sd_m_s: f64,
    /// Standard deviation of each component of the initial spin (rev/s).
    pub spin_sd_rev_s: f64,
}

impl Default for Feeder {
    fn default() -> Self {
        Self {
            tip_mm: [0.0, JIANG2019.drop_height_m * 1e3, 0.0],
            release_rate_hz: 200.0,
            spread_across_mm: 1.5,
            spread_along_mm: 0.1,
            velocity_sd_m_s: 0.002,
            spin_sd_rev_s: 20.0,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Particles {
    pub model: Model,
    /// Shapes drawn with equal probability: P1, P2, P3 or clump CSV files.
    pub shapes: Vec<String>,
    pub youngs_pa: f64,
    pub poisson: f64,
    /// Solid density (kg/m^3) of every sphere / of the superquadric (Table 1).
    pub density: f64,
}

impl Default for Particles {
    fn default() -> Self {
        let m = ContactMaterial::default();
        Self {
            model: Model::MultiSphere,
            shapes: vec!["P1".into(), "P2".into(), "P3".into()],
            youngs_pa: MALTODEXTRIN.youngs,
            poisson: MALTODEXTRIN.poisson,
            density: m.density,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Substrate {
    pub youngs_pa: f64,
    pub poisson: f64,
    pub friction: f64,
    /// The contact law's input COR (Table 1: 0.536 on the tablet).
    pub cor: f64,
}

impl Default for Substrate {
    fn default() -> Self {
        Self {
            youngs_pa: MALTODEXTRIN.youngs,
            poisson: MALTODEXTRIN.poisson,
            friction: FRICTION,
            cor: INPUT_COR,
        }
    }
}

/// A scenario that cannot be read or flown, with what was wrong.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    // The inner errors are printed in the text, not as a source: the CLI would print them twice.
    #[error("{0}")]
    Io(std::io::Error),
    #[error("{0}")]
    Toml(Box<toml::de::Error>),
    #[error("{0}")]
    Invalid(String),
    #[error(transparent)]
    Optics(#[from] OpticsError),
    #[error(transparent)]
    Air(#[from] AirError),
    #[error(transparent)]
    Material(#[from] MaterialError),
    #[error(transparent)]
    Shape(#[from] ParticleError),
    #[error("{path}: {inner}")]
    File {
        path: String,
        inner: Box<ScenarioError>,
    },
}

/// Sensor pixel pitch (um) assumed for Table 1's camera (`camera::thin_lens`).
pub const PIXEL_PITCH_UM: f64 = 20.0;

/// The camera (Table 1) and its optics/noise model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Camera {
    pub width: u32,
    pub height: u32,
    pub frame_rate_hz: f64,
    pub exposure_s: f64,
    pub scale_px_per_mm: f64,
    pub bit_depth: u8,
    /// The lens (Table 1): focal length (mm) and f-number.
    pub focal_length_mm: f64,
    pub f_number: f64,
    /// Sensor pixel pitch (um): not in the paper; 20 um, the pixel of the 1024 x 1024 high-speed
    /// CMOS sensors of its time (`camera::thin_lens`). With the scale it gives the magnification.
    pub pixel_pitch_um: f64,
    /// Depth of field override (mm): the blur circle is then one pixel at +-dof/2 from the focal
    /// plane, growing linearly with the distance. Unset (the default): the thin lens's blur from
    /// focal length, f-number, pitch and scale (`render --print-default` prints it, 0.54 mm).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub depth_of_field_mm: Option<f64>,
    /// z of the focal plane (mm).
    pub focus_z_mm: f64,
    /// World (x, y) of the image centre (mm). Default: the substrate 0.8 mm above the bottom edge.
    pub view_centre_mm: [f64; 2],
    /// Back-light at the image centre (grey value) and its fall-off to the corners (fraction).
    pub background: f64,
    pub background_gradient: f64,
    /// Fraction of the back-light that still reaches the sensor through a particle's shadow.
    pub shadow_transmission: f64,
    /// Shot noise: variance = gain * grey value (grey values per electron); read noise sd (grey).
    pub gain: f64,
    pub read_noise: f64,
}

impl Default for Camera {
    fn default() -> Self {
        Self {
            width: u32::from(JIANG2019.width_px),
            height: u32::from(JIANG2019.height_px),
            frame_rate_hz: JIANG2019.frame_rate_hz,
            exposure_s: 1e-4,
            scale_px_per_mm: JIANG2019.scale_px_per_mm,
            bit_depth: JIANG2019.bit_depth,
            focal_length_mm: JIANG2019.focal_length_m * 1e3,
            f_number: JIANG2019.f_number,
            pixel_pitch_um: PIXEL_PITCH_UM,
            depth_of_field_mm: None,
            focus_z_mm: 0.0,
            view_centre_mm: [0.0, 5.96],
            background: 800.0,
            background_gradient: 0.08,
            shadow_transmission: 0.12,
            gain: 0.05,
            read_noise: 1.5,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Scenario {
    pub feeder: Feeder,
    pub particles: Particles,
    pub substrate: Substrate,
    pub camera: Camera,
    pub air: Air,
    /// Frames to render (0.2 s at 5000 fps by default).
    pub frames: u32,
    pub seed: u64,
    /// How the frames were rendered: set by `analyse render` in the `scenario.toml` it writes
    /// (options without a value are left out: TOML has no null); read back with the scenario,
    /// it is replaced by the next render's and ignored otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub provenance: Option<crate::report::provenance::Provenance>,
}

impl Default for Scenario {
    fn default() -> Self {
        Self::jiang2019()
    }
}

impl Scenario {
    /// The paper's set-up (Table 1, Section 2.2) with the assumptions the paper does not state.
    pub fn jiang2019() -> Self {
        Self {
            feeder: Feeder::default(),
            particles: Particles::default(),
            substrate: Substrate::default(),
            camera: Camera::default(),
            air: Air::default(),
            frames: 1000,
            seed: 1,
            provenance: None,
        }
    }

    pub fn from_toml(text: &str) -> Result<Self, ScenarioError> {
        let s: Self = toml::from_str(text).map_err(|e| ScenarioError::Toml(Box::new(e)))?;
        s.validate()?;
        Ok(s)
    }

    pub fn read(path: &Path) -> Result<Self, ScenarioError> {
        let in_file = |inner| ScenarioError::File {
            path: path.display().to_string(),
            inner: Box::new(inner),
        };
        let text = std::fs::read_to_string(path).map_err(|e| in_file(ScenarioError::Io(e)))?;
        Self::from_toml(&text).map_err(in_file)
    }

    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }

    pub fn material(&self) -> ContactMaterial {
        ContactMaterial {
            particle: Elastic {
                youngs: self.particles.youngs_pa,
                poisson: self.particles.poisson,
            },
            wall: Elastic {
                youngs: self.substrate.youngs_pa,
                poisson: self.substrate.poisson,
            },
            friction: self.substrate.friction,
            cor: self.substrate.cor,
            density: self.particles.density,
            ..ContactMaterial::default()
        }
    }

    pub fn validate(&self) -> Result<(), ScenarioError> {
        let c = &self.camera;
        let pos = |v: f64| v.is_finite() && v > 0.0;
        let nonneg = |v: f64| v.is_finite() && v >= 0.0;
        if c.width == 0 || c.height == 0 || c.width > 16384 || c.height > 16384 {
            return Err(ScenarioError::Invalid(format!(
                "camera: bad size {}x{}",
                c.width, c.height
            )));
        }
        crate::limits::check_image(u64::from(c.width), u64::from(c.height))
            .map_err(|e| ScenarioError::Invalid(format!("camera: {e}")))?;
        // Every number must be one: NaN passes no comparison, so range checks alone let it by.
        if let Some(field) = toml::Value::try_from(self)
            .ok()
            .and_then(|v| crate::limits::first_non_finite(&v))
        {
            return Err(ScenarioError::Invalid(format!(
                "{field} is not a finite number"
            )));
        }
        if !(1..=16).contains(&c.bit_depth) {
            return Err(ScenarioError::Invalid(format!(
                "camera: bit_depth {} not in 1..=16",
                c.bit_depth
            )));
        }
        for (name, v) in [
            ("frame_rate_hz", c.frame_rate_hz),
            ("exposure_s", c.exposure_s),
            ("scale_px_per_mm", c.scale_px_per_mm),
            ("background", c.background),
        ] {
            if !pos(v) {
                return Err(ScenarioError::Invalid(format!(
                    "camera: {name} must be > 0, got {v}"
                )));
            }
        }
        Optics::of(c)?;
        if c.exposure_s > 1.0 / c.frame_rate_hz {
            return Err(ScenarioError::Invalid(
                "camera: exposure longer than the frame interval".into(),
            ));
        }
        for (name, v) in [
            ("background_gradient", c.background_gradient),
            ("shadow_transmission", c.shadow_transmission),
            ("gain", c.gain),
            ("read_noise", c.read_noise),
        ] {
            if !nonneg(v) {
                return Err(ScenarioError::Invalid(format!(
                    "camera: {name} must be >= 0, got {v}"
                )));
            }
        }
        if c.background_gradient >= 1.0 || c.shadow_transmission > 1.0 {
            return Err(ScenarioError::Invalid(
                "camera: background_gradient < 1 and shadow_transmission <= 1".into(),
            ));
        }
        let f = &self.feeder;
        if !(nonneg(f.release_rate_hz)
            && nonneg(f.spread_across_mm)
            && nonneg(f.spread_along_mm)
            && nonneg(f.velocity_sd_m_s)
            && nonneg(f.spin_sd_rev_s)
            && f.tip_mm.iter().all(|v| v.is_finite())
            && f.tip_mm[1] > 0.0)
        {
            return Err(ScenarioError::Invalid(
                "feeder: rates and spreads must be >= 0, the tip above the substrate".into(),
            ));
        }
        if self.particles.shapes.is_empty() {
            return Err(ScenarioError::Invalid(
                "particles: at least one shape".into(),
            ));
        }
        if self.frames == 0 {
            return Err(ScenarioError::Invalid("frames must be at least 1".into()));
        }
        // Counts and rates against the limits before anything is sized by them.
        let limit = |e: crate::limits::LimitError| ScenarioError::Invalid(e.to_string());
        crate::limits::check(
            "frames",
            u64::from(self.frames),
            crate::limits::MAX_RENDER_FRAMES,
        )
        .map_err(limit)?;
        crate::limits::check_f64(
            "feeder.release_rate_hz",
            f.release_rate_hz,
            crate::limits::MAX_RELEASE_RATE_PER_S,
        )
        .map_err(limit)?;
        let released = f.release_rate_hz * f64::from(self.frames) / c.frame_rate_hz;
        crate::limits::check_f64(
            "particles released (feeder.release_rate_hz x frames / camera.frame_rate_hz)",
            released.ceil(),
            crate::limits::MAX_RENDER_PARTICLES as f64,
        )
        .map_err(limit)?;
        self.air.validate()?;
        Ok(self.material().validate()?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_seeds_and_round_trip() {
        let s = Scenario::jiang2019();
        assert_eq!((s.camera.width, s.camera.height), (384, 384));
        assert_eq!(s.camera.frame_rate_hz, 5000.0);
        assert_eq!(s.camera.exposure_s, 1e-4);
        assert_eq!(s.camera.scale_px_per_mm, 28.4);
        assert_eq!(s.camera.bit_depth, 10);
        assert_eq!(s.camera.depth_of_field_mm, None);
        assert_eq!((s.camera.focal_length_mm, s.camera.f_number), (60.0, 2.8));
        assert_eq!(s.feeder.tip_mm[1], 150.0);
        assert_eq!(Scenario::from_toml(&s.to_toml()).unwrap(), s);
        assert_eq!(Scenario::from_toml("").unwrap(), s);
    }

    #[test]
    fn partial_files_and_bad_values() {
        let s = Scenario::from_toml("frames = 50\n[camera]\nexposure_s = 5e-5\n").unwrap();
        assert_eq!((s.frames, s.camera.exposure_s), (50, 5e-5));
        assert_eq!(s.camera.width, 384);
        assert!(Scenario::from_toml("[camera]\nbit_depth = 20\n").is_err());
        assert!(Scenario::from_toml("[camera]\nexposure_s = 1e-3\n").is_err());
        assert!(Scenario::from_toml("[feeder]\ntypo = 1\n").is_err());
        assert!(Scenario::from_toml("[particles]\nshapes = []\n").is_err());
        assert!(Scenario::from_toml("[air]\ndrag = \"stokes\"\n").is_ok());
        let dof = Scenario::from_toml("[camera]\ndepth_of_field_mm = 0.1\n").unwrap();
        assert_eq!(dof.camera.depth_of_field_mm, Some(0.1));
        assert_eq!(Scenario::from_toml(&dof.to_toml()).unwrap(), dof);
        for (text, field) in [
            ("[camera]\nf_number = 0\n", "f_number"),
            ("[camera]\npixel_pitch_um = -1\n", "pixel_pitch_um"),
            ("[camera]\nfocal_length_mm = 0\n", "focal_length_mm"),
        ] {
            let e = Scenario::from_toml(text).unwrap_err().to_string();
            assert!(e.contains(field), "{e}");
        }
    }
}
