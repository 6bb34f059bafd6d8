//! The model flags `analyse simulate` and `analyse diagnose` share, declared once: the particle
//! (`--model`, `--shape`), its impact velocities (`--vn`, `--vt`), the contact law
//! (`--normal-force`, `--cor`, `--friction`, `--clump-mass`), and the effects and the observation
//! (`--effect`, `--observe`). Four groups, so that each command keeps its own flags between them.
//!
//! `--model`, `--shape` and `--observe` have no default here: each command sets its own with
//! `#[command(mut_arg(..))]` and says why they differ.

use std::path::PathBuf;

use rebound_host::camera::lens::LensConfig;
use rebound_host::camera::{Observation, Scenario};
use rebound_host::dem::drop::{Spread, VN_DEFAULT, VT_DEFAULT};
use rebound_host::dem::material::{
    ContactMaterial, DampingMass, Elastic, MaterialError, NormalForce,
};
use rebound_host::dem::shape::{ClumpMass, Model};
use rebound_host::effects::{Effect, Effects, parse_effect};

/// The particle.
#[derive(Debug, Clone, clap::Args)]
pub struct ParticleArgs {
    /// Shape representation: multi-sphere or superquadric.
    #[arg(long, value_enum)]
    pub model: ModelArg,
    /// P1, P2, P3 (Figure 3) or a clump CSV file `x_m,y_m,z_m,r_m` (sphere centres and radii in
    /// metres; multi-sphere).
    #[arg(long)]
    pub shape: Option<String>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ModelArg {
    Ms,
    Sq,
}

impl ModelArg {
    pub fn model(self) -> Model {
        match self {
            ModelArg::Ms => Model::MultiSphere,
            ModelArg::Sq => Model::Superquadric,
        }
    }
}

/// The impact velocities.
#[derive(Debug, Clone, clap::Args)]
pub struct VelocityArgs {
    /// Normal impact velocity MEAN,SD in m/s (default: Table 4's)
    #[arg(long, value_parser = parse_spread, default_value_t = VN_DEFAULT)]
    pub vn: Spread,
    /// Tangential impact velocity (along x, signed) MEAN,SD in m/s (default: Table 4's)
    #[arg(long, value_parser = parse_spread, default_value_t = VT_DEFAULT)]
    pub vt: Spread,
}

impl VelocityArgs {
    /// `--vn` and `--vt`.
    pub fn spreads(&self) -> (Spread, Spread) {
        (self.vn, self.vt)
    }

    /// A warning on stderr when the impact speeds (means + 3 SD) pass the contact law's
    /// validity for `material` ([`ContactMaterial::max_valid_speed`]).
    pub fn warn_beyond_validity(&self, material: &ContactMaterial) {
        let (vn, vt) = self.spreads();
        let fastest = vn.mean.abs().hypot(vt.mean.abs()) + 3.0 * vn.sd.hypot(vt.sd);
        let valid = material.max_valid_speed();
        if fastest > valid {
            eprintln!(
                "warning: impact speeds up to {fastest:.1} m/s (means + 3 SD) are beyond the \
                 contact law's validity, {valid:.3} m/s (a tenth of the particle's sound speed \
                 sqrt(E / rho)): e from these impacts is not physical"
            );
        }
    }
}

/// `MEAN,SD` in m/s.
pub fn parse_spread(s: &str) -> Result<Spread, String> {
    let (m, sd) = s
        .split_once(',')
        .ok_or_else(|| format!("expected MEAN,SD in m/s, got `{s}`"))?;
    let mean: f64 = m.trim().parse().map_err(|_| format!("bad mean `{m}`"))?;
    let sd: f64 = sd.trim().parse().map_err(|_| format!("bad SD `{sd}`"))?;
    if !(mean.is_finite() && sd >= 0.0 && sd.is_finite()) {
        return Err(format!("MEAN must be finite and SD >= 0, got `{s}`"));
    }
    let max = rebound_host::limits::MAX_IMPACT_SPEED;
    if mean.abs() > max || sd > max {
        return Err(format!(
            "MEAN and SD must be at most {max} m/s (the limit), got `{s}`"
        ));
    }
    Ok(Spread { mean, sd })
}

/// The contact law and the clump's mass properties.
#[derive(Debug, Clone, clap::Args)]
pub struct ContactArgs {
    /// Normal force where the dashpot pulls: tensile (LIGGGHTS default, sphere e = input e),
    /// clamped (Eq. A.3 as printed), clamped-corrected (clamped, damping remapped to the input e).
    #[arg(long, value_enum, default_value_t = NormalForceArg::Tensile)]
    pub normal_force: NormalForceArg,
    /// Input coefficient of restitution of the contact law, dimensionless (default: Table 1's)
    #[arg(long, default_value_t = ContactMaterial::default().cor)]
    pub cor: f64,
    /// Particle-wall friction coefficient, dimensionless (default: Table 1's)
    #[arg(long, default_value_t = ContactMaterial::default().friction)]
    pub friction: f64,
    /// Clump mass properties: `spheres` (Eq. 20-22, overlaps counted twice, as the paper writes
    /// them) or `voxel` (the union of the spheres, integrated on a 200-voxel grid).
    #[arg(long, value_enum, default_value_t = ClumpMassArg::Spheres)]
    pub clump_mass: ClumpMassArg,
    /// Particle Young's modulus in Pa [default: Table 1, 1e7]
    #[arg(long)]
    pub modulus: Option<f64>,
    /// The dashpot's mass: `body` (the whole body's, as LIGGGHTS damps a clump) or `member` (a
    /// solid sphere of the contact radius: each member sphere damps as if it impacted alone).
    #[arg(long, value_enum, default_value_t = DampingMassArg::Body)]
    pub damping_mass: DampingMassArg,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DampingMassArg {
    Body,
    Member,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ClumpMassArg {
    Spheres,
    Voxel,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum NormalForceArg {
    Tensile,
    Clamped,
    ClampedCorrected,
}

impl ContactArgs {
    /// The paper's material (Table 1) with the given contact law, validated.
    pub fn material(&self) -> Result<ContactMaterial, MaterialError> {
        let d = ContactMaterial::default();
        let material = ContactMaterial {
            normal_force: match self.normal_force {
                NormalForceArg::Tensile => NormalForce::Tensile,
                NormalForceArg::Clamped => NormalForce::Clamped,
                NormalForceArg::ClampedCorrected => NormalForce::ClampedCorrected,
            },
            cor: self.cor,
            friction: self.friction,
            particle: Elastic {
                youngs: self.modulus.unwrap_or(d.particle.youngs),
                ..d.particle
            },
            damping_mass: match self.damping_mass {
                DampingMassArg::Body => DampingMass::Body,
                DampingMassArg::Member => DampingMass::Member,
            },
            ..d
        };
        material.validate()?;
        Ok(material)
    }

    pub fn clump_mass(&self) -> ClumpMass {
        match self.clump_mass {
            ClumpMassArg::Spheres => ClumpMass::SumOfSpheres,
            ClumpMassArg::Voxel => ClumpMass::Voxel(200),
        }
    }
}

/// The effects and how the impacts are observed.
#[derive(Debug, Clone, clap::Args)]
pub struct EffectArgs {
    /// Switch on an unmodelled effect, NAME=VALUE (repeatable; `analyse diagnose --list-effects`).
    #[arg(long = "effect", value_parser = parse_effect)]
    pub effects: Vec<(Effect, f64)>,
    /// none: ideal camera-plane records; lens: the statistical stand-in of the camera
    /// (25-frame windows under gravity, jitter, qualification filters); camera: each impact seen
    /// through the simulated camera and the shared analyser (collisions.csv measured, the ideal
    /// table moved to collisions_ideal.csv).
    #[arg(long, value_enum)]
    pub observe: ObserveArg,
    /// The rendered camera's scenario (TOML, as `analyse render --scenario`): its [camera] and
    /// [air] set the camera of `--observe camera`, e.g. `[camera] depth_of_field_mm = 0.1`
    /// [default: the paper's set-up; `analyse render --print-default` prints it]
    #[arg(long)]
    pub camera_scenario: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ObserveArg {
    None,
    Lens,
    /// The rendered camera and the shared analyser.
    Camera,
}

impl EffectArgs {
    /// The effects switched on.
    pub fn effects(&self) -> Effects {
        Effects::from_list(&self.effects)
    }

    /// What `--observe` maps to; the rendered camera's lens has the default settings but for
    /// the camera and air of `--camera-scenario`.
    pub fn observation(&self) -> anyhow::Result<Observation> {
        if self.camera_scenario.is_some() && self.observe != ObserveArg::Camera {
            anyhow::bail!("--camera-scenario sets the camera of --observe camera");
        }
        Ok(match self.observe {
            ObserveArg::None => Observation::Ideal,
            ObserveArg::Lens => Observation::StandIn,
            ObserveArg::Camera => {
                let mut lens = LensConfig::default();
                if let Some(path) = &self.camera_scenario {
                    let sc = Scenario::read(path)?;
                    lens.camera = sc.camera;
                    lens.air = sc.air;
                }
                Observation::Rendered(Box::new(lens))
            }
        })
    }
}
