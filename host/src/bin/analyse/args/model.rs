//! The model flags `analyse diagnose` shares with `analyse simulate`, and the effect setup they
//! describe.

use anyhow::bail;
use rebound_host::camera::Observation;
use rebound_host::dem::drop::{Spread, VN_DEFAULT, VT_DEFAULT};
use rebound_host::dem::material::{ContactMaterial, NormalForce};
use rebound_host::dem::shape::{ClumpMass, Model};
use rebound_host::effects::{Effect, Effects, parse_effect};
use rebound_host::particle::resolve::resolve_shape;
use rebound_host::simulation::effects::Setup;

use crate::commands::simulate::parse_spread;

#[derive(Debug, Clone, clap::Args)]
pub struct ModelArgs {
    /// Shape representation: multi-sphere or superquadric.
    #[arg(long, value_enum, default_value_t = ModelArg::Ms)]
    pub model: ModelArg,
    /// P1, P2, P3 (Figure 3) or a clump CSV file `x,y,z,r` in metres (multi-sphere).
    #[arg(long, default_value = "P1")]
    pub shape: String,
    /// Normal impact velocity MEAN,SD in m/s [default: Table 4, 0.635,0.0211]
    #[arg(long, value_parser = parse_spread)]
    pub vn: Option<Spread>,
    /// Tangential impact velocity MEAN,SD in m/s [default: Table 4, 0.078,0.0975]
    #[arg(long, value_parser = parse_spread)]
    pub vt: Option<Spread>,
    /// Input coefficient of restitution of the contact law [default: Table 1, 0.536]
    #[arg(long)]
    pub cor: Option<f64>,
    /// Particle-wall friction coefficient [default: Table 1, 0.5]
    #[arg(long)]
    pub friction: Option<f64>,
    /// Effects already in the model, NAME=VALUE (repeatable; `--list-effects` names them).
    #[arg(long = "effect", value_parser = parse_effect)]
    pub effects: Vec<(Effect, f64)>,
    /// How the simulated impacts are observed: `lens` (the statistical stand-in for the camera:
    /// 25-frame windows under gravity, jitter, qualification; the default, fast enough for the
    /// strength search), `camera` (the stand-in for the search, then the baseline and the best
    /// expressible candidate rendered through the camera and the shared analyser for the held-out
    /// check) or `none` (ideal camera-plane records).
    #[arg(long, value_enum, default_value_t = ObserveArg::Lens)]
    pub observe: ObserveArg,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum ModelArg {
    Ms,
    Sq,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ObserveArg {
    None,
    Lens,
    /// The rendered camera and the shared analyser.
    Camera,
}

impl ModelArgs {
    pub fn setup(&self) -> anyhow::Result<(Setup, Effects)> {
        let model = match self.model {
            ModelArg::Ms => Model::MultiSphere,
            ModelArg::Sq => Model::Superquadric,
        };
        let (shape, note) = resolve_shape(&self.shape, model, ClumpMass::SumOfSpheres)?;
        if let Some(n) = note {
            eprintln!("note: {n}");
        }
        let d = ContactMaterial::default();
        let material = ContactMaterial {
            cor: self.cor.unwrap_or(d.cor),
            friction: self.friction.unwrap_or(d.friction),
            normal_force: NormalForce::Tensile,
            ..d
        };
        if let Err(e) = material.validate() {
            bail!("{e}");
        }
        let mut fx = Effects::default();
        for (e, v) in &self.effects {
            fx.set(*e, *v);
        }
        Ok((
            Setup {
                shape,
                material,
                vn: self.vn.unwrap_or(VN_DEFAULT),
                vt: self.vt.unwrap_or(VT_DEFAULT),
                observation: match self.observe {
                    ObserveArg::None => Observation::Ideal,
                    ObserveArg::Lens => Observation::StandIn,
                    ObserveArg::Camera => Observation::Rendered(Box::default()),
                },
            },
            fx,
        ))
    }
}
