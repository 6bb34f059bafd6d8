//! Material and contact parameters: the paper's Table 1 defaults, defined once, and the
//! particle-wall equivalent properties as LIGGGHTS defines them.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// A parameter the contact law cannot use, with what was wrong.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("invalid material: {0}")]
pub struct MaterialError(pub String);

/// Elastic solid: Young's modulus (Pa) and Poisson ratio. `youngs = f64::INFINITY` is a rigid wall.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Elastic {
    pub youngs: f64,
    pub poisson: f64,
}

/// Table 1 of the paper (maltodextrin DE 6): E = 1e7 Pa, nu = 0.21.
pub const MALTODEXTRIN: Elastic = Elastic {
    youngs: 1.0e7,
    poisson: 0.21,
};

/// Solid density of every member sphere and of the superquadric body (Table 1), kg/m^3.
pub const SOLID_DENSITY: f64 = 1500.0;
/// Particle-wall sliding friction coefficient (Table 1, tilted-tablet test).
pub const FRICTION: f64 = 0.5;
/// Input coefficient of restitution of the contact law: the measured mean e on the tablet (Table 1).
pub const INPUT_COR: f64 = 0.536;

/// How the normal force is treated where the dashpot would make it attractive.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NormalForce {
    /// Tensile force allowed until the overlap vanishes (LIGGGHTS default, `limitForce off`):
    /// a sphere rebounds with exactly the input e.
    Tensile,
    /// Clamped at zero as Eq. A.3 prints it: a sphere's e comes out higher (0.536 -> about 0.579).
    Clamped,
    /// Clamped at zero with the damping ratio remapped so a sphere gets the input e
    /// (the correction Thornton et al. 2013 derived; here solved exactly, see `hertz::alpha_clamped`).
    ClampedCorrected,
}

impl NormalForce {
    pub fn name(self) -> &'static str {
        match self {
            Self::Tensile => "tensile",
            Self::Clamped => "clamped",
            Self::ClampedCorrected => "clamped-corrected",
        }
    }
}

/// Which mass the contact's dashpot damps with (its coefficient scales as sqrt(k_n m)).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DampingMass {
    /// The whole body's mass, as LIGGGHTS damps a clump (the default).
    #[default]
    Body,
    /// The mass of a solid sphere of the contact radius R* (a clump's touching member sphere),
    /// at most the body's: each member damps as if it impacted alone, so a clump keeps more of its
    /// energy.
    Member,
}

impl DampingMass {
    pub fn name(self) -> &'static str {
        match self {
            Self::Body => "body",
            Self::Member => "member",
        }
    }

    /// The damping mass of a contact of radius `r_star` on a body of `body_mass` and `density`.
    pub fn mass(self, body_mass: f64, density: f64, r_star: f64) -> f64 {
        match self {
            Self::Body => body_mass,
            Self::Member => {
                (density * 4.0 / 3.0 * std::f64::consts::PI * r_star.powi(3)).min(body_mass)
            }
        }
    }
}

/// Everything the particle-wall contact law needs, in SI units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactMaterial {
    pub particle: Elastic,
    pub wall: Elastic,
    pub friction: f64,
    pub cor: f64,
    pub density: f64,
    pub normal_force: NormalForce,
    #[serde(default)]
    pub damping_mass: DampingMass,
}

impl Default for ContactMaterial {
    /// The paper's run: maltodextrin particle on a maltodextrin tablet.
    fn default() -> Self {
        Self {
            particle: MALTODEXTRIN,
            wall: MALTODEXTRIN,
            friction: FRICTION,
            cor: INPUT_COR,
            density: SOLID_DENSITY,
            normal_force: NormalForce::Tensile,
            damping_mass: DampingMass::Body,
        }
    }
}

impl ContactMaterial {
    /// E* = 1/((1-nu1^2)/E1 + (1-nu2^2)/E2).
    pub fn e_star(&self) -> f64 {
        let t = |m: Elastic| (1.0 - m.poisson * m.poisson) / m.youngs;
        1.0 / (t(self.particle) + t(self.wall))
    }

    /// G* = 1/(2(2-nu1)(1+nu1)/E1 + 2(2-nu2)(1+nu2)/E2) (LIGGGHTS' definition).
    pub fn g_star(&self) -> f64 {
        let t = |m: Elastic| 2.0 * (2.0 - m.poisson) * (1.0 + m.poisson) / m.youngs;
        1.0 / (t(self.particle) + t(self.wall))
    }

    /// The fastest impact the contact law describes (m/s): a tenth of the particle's bar sound
    /// speed sqrt(E / rho). Hertz's law is quasi-static: above this the contact time is no longer
    /// long against the time elastic waves take to cross the particle, and for the seed's soft
    /// material (E = 1e7 Pa) the elastic strain of such an impact passes any yield strain, so the
    /// model's e means nothing there.
    pub fn max_valid_speed(&self) -> f64 {
        0.1 * (self.particle.youngs / self.density).sqrt()
    }

    /// A clear message for parameters the law cannot use.
    pub fn validate(&self) -> Result<(), MaterialError> {
        let ok_elastic = |m: Elastic| {
            m.youngs > 0.0 && !m.youngs.is_nan() && m.poisson > -1.0 && m.poisson < 0.5
        };
        if !ok_elastic(self.particle) || !self.particle.youngs.is_finite() {
            return Err(MaterialError(format!(
                "invalid particle elasticity: Young's modulus {} Pa, Poisson ratio {} (need a \
                 finite modulus > 0 and a ratio in (-1, 0.5))",
                self.particle.youngs, self.particle.poisson
            )));
        }
        if !ok_elastic(self.wall) {
            return Err(MaterialError(format!(
                "invalid wall elasticity: Young's modulus {} Pa, Poisson ratio {} (need a \
                 modulus > 0 and a ratio in (-1, 0.5))",
                self.wall.youngs, self.wall.poisson
            )));
        }
        if !(self.friction >= 0.0 && self.friction.is_finite()) {
            return Err(MaterialError(format!(
                "friction must be >= 0, got {}",
                self.friction
            )));
        }
        if !(self.cor > 0.0 && self.cor <= 1.0) {
            return Err(MaterialError(format!(
                "input COR must lie in (0, 1], got {}",
                self.cor
            )));
        }
        if !(self.density > 0.0 && self.density.is_finite()) {
            return Err(MaterialError(format!(
                "density must be > 0, got {}",
                self.density
            )));
        }
        // The time step follows the contact time, which scales as (rho^2 / E^2)^(1/5): outside
        // these ranges (a gel to diamond, aerogel to osmium) it underflows or the contact is
        // never resolved.
        for (what, v, lo, hi) in [
            (
                "particle Young's modulus (Pa)",
                self.particle.youngs,
                1e3,
                1e13,
            ),
            (
                "wall Young's modulus (Pa)",
                self.wall.youngs,
                1e3,
                f64::INFINITY,
            ),
            ("density (kg/m^3)", self.density, 1.0, 1e5),
        ] {
            if !(lo..=hi).contains(&v) {
                return Err(MaterialError(format!(
                    "{what} {v:e} is outside the range the time-step rule resolves, {lo:e}..={hi:e}"
                )));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equivalent_properties_of_equal_and_rigid_partners() {
        let m = ContactMaterial::default();
        let nu = 0.21;
        assert!((m.e_star() - 1.0e7 / (2.0 * (1.0 - nu * nu))).abs() < 1e-6);
        assert!((m.g_star() - 1.0e7 / (4.0 * (2.0 - nu) * (1.0 + nu))).abs() < 1e-6);
        let rigid = ContactMaterial {
            wall: Elastic {
                youngs: f64::INFINITY,
                poisson: 0.3,
            },
            ..m
        };
        assert!((rigid.e_star() - 1.0e7 / (1.0 - nu * nu)).abs() < 1e-6);
        assert!(rigid.validate().is_ok());
        assert!(
            ContactMaterial { cor: 0.0, ..m }
                .validate()
                .unwrap_err()
                .to_string()
                .contains("COR")
        );
    }
}
