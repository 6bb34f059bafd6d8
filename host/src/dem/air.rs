//! Air forces on a flying particle: gravity, translational drag on the volume-equivalent sphere and
//! a simple rotational damping.
//!
//! Drag law (switchable): Schiller-Naumann, C_d = 24/Re (1 + 0.15 Re^0.687) for Re < 1000 and 0.44
//! above, Re = rho_air |v - u| d_v / mu, F = -1/2 rho_air C_d (pi d_v^2/4) |v - u| (v - u), where
//! d_v = (6 V / pi)^(1/3) is the diameter of the sphere of the body's (solid) volume and u the air
//! velocity (still air by default). `stokes` keeps only the 24/Re term; `none` switches drag off.
//! Rotational damping: the Stokes rotlet torque T = -pi mu d_v^3 omega on the equivalent sphere
//! (exact for a sphere at small rotational Reynolds number; a simple damping for the rest).
//! Air at 20 C: rho 1.204 kg/m^3, mu 1.81e-5 Pa s.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Air density at 20 C (kg/m^3).
pub const AIR_DENSITY: f64 = 1.204;
/// Dynamic viscosity of air at 20 C (Pa s).
pub const AIR_VISCOSITY: f64 = 1.81e-5;
/// Standard gravity (m/s^2).
pub const GRAVITY: f64 = 9.81;

/// Air the flights cannot use.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum AirError {
    #[error("air: {name} must be finite and >= 0, got {value}")]
    Negative { name: &'static str, value: f64 },
    #[error("air: drag needs a viscosity > 0")]
    NoViscosity,
    #[error("air: flow must be finite")]
    Flow,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DragLaw {
    None,
    Stokes,
    SchillerNaumann,
}

/// Gravity and air, in SI units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Air {
    pub gravity: f64,
    pub drag: DragLaw,
    pub density: f64,
    pub viscosity: f64,
    /// Air velocity (m/s, world frame): still air by default.
    pub flow: [f64; 3],
    pub rotational_damping: bool,
}

impl Default for Air {
    fn default() -> Self {
        Self {
            gravity: GRAVITY,
            drag: DragLaw::SchillerNaumann,
            density: AIR_DENSITY,
            viscosity: AIR_VISCOSITY,
            flow: [0.0; 3],
            rotational_damping: true,
        }
    }
}

impl Air {
    pub fn validate(&self) -> Result<(), AirError> {
        for (name, value) in [
            ("gravity", self.gravity),
            ("density", self.density),
            ("viscosity", self.viscosity),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(AirError::Negative { name, value });
            }
        }
        if self.drag != DragLaw::None && self.viscosity <= 0.0 {
            return Err(AirError::NoViscosity);
        }
        if !self.flow.iter().all(|v| v.is_finite()) {
            return Err(AirError::Flow);
        }
        Ok(())
    }

    /// Drag coefficient at Reynolds number `re` (> 0).
    pub fn drag_coefficient(&self, re: f64) -> f64 {
        match self.drag {
            DragLaw::None => 0.0,
            DragLaw::Stokes => 24.0 / re,
            DragLaw::SchillerNaumann if re < 1000.0 => 24.0 / re * (1.0 + 0.15 * re.powf(0.687)),
            DragLaw::SchillerNaumann => 0.44,
        }
    }

    /// Drag force (N) on the equivalent sphere of diameter `d` moving at `v`.
    pub fn drag_force(&self, d: f64, v: &Vector3<f64>) -> Vector3<f64> {
        let rel = v - Vector3::from(self.flow);
        let speed = rel.norm();
        if self.drag == DragLaw::None || speed == 0.0 {
            return Vector3::zeros();
        }
        let re = self.density * speed * d / self.viscosity;
        // 1/2 rho Cd A |u| u, written with Cd Re finite as Re -> 0.
        let cd_re = self.drag_coefficient(re) * re;
        -rel * (0.125 * std::f64::consts::PI * d * self.viscosity * cd_re)
    }

    /// Acceleration of a body of mass `m` and equivalent diameter `d` at velocity `v`.
    pub fn acceleration(&self, m: f64, d: f64, v: &Vector3<f64>) -> Vector3<f64> {
        self.drag_force(d, v) / m - Vector3::y() * self.gravity
    }

    /// Rotational damping coefficient c (N m s): torque = -c omega.
    pub fn rotational_damping_coefficient(&self, d: f64) -> f64 {
        if self.rotational_damping {
            std::f64::consts::PI * self.viscosity * d * d * d
        } else {
            0.0
        }
    }

    /// Terminal fall speed (m/s) in still air, by bisection (infinite without drag).
    pub fn terminal_velocity(&self, m: f64, d: f64) -> f64 {
        if self.drag == DragLaw::None || self.gravity == 0.0 {
            return f64::INFINITY;
        }
        let weight = m * self.gravity;
        let still = Self {
            flow: [0.0; 3],
            ..*self
        };
        let f = |s: f64| still.drag_force(d, &Vector3::new(0.0, -s, 0.0)).y - weight;
        let (mut lo, mut hi) = (0.0, 1.0);
        while f(hi) < 0.0 && hi < 1e6 {
            hi *= 2.0;
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if f(mid) < 0.0 { lo = mid } else { hi = mid }
        }
        0.5 * (lo + hi)
    }
}

/// Diameter of the sphere of volume `mass / density`.
pub fn equivalent_diameter(mass: f64, density: f64) -> f64 {
    (6.0 * mass / (density * std::f64::consts::PI)).cbrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stokes_limit_and_terminal_velocity() {
        let air = Air::default();
        // Tiny sphere: Re << 1, Schiller-Naumann -> Stokes 3 pi mu d v.
        let d: f64 = 5e-6;
        let f = air.drag_force(d, &Vector3::new(1e-3, 0.0, 0.0));
        let stokes = 3.0 * std::f64::consts::PI * AIR_VISCOSITY * d * 1e-3;
        assert!((f.x + stokes).abs() / stokes < 1e-3, "{} {}", f.x, stokes);
        // Terminal velocity balances the weight and matches the Stokes formula at small Re.
        let m = 1500.0 * std::f64::consts::PI / 6.0 * d.powi(3);
        let vt = Air {
            drag: DragLaw::Stokes,
            ..air
        }
        .terminal_velocity(m, d);
        let vs = 1500.0 * GRAVITY * d * d / (18.0 * AIR_VISCOSITY);
        assert!((vt - vs).abs() / vs < 1e-9);
    }

    #[test]
    fn schiller_naumann_at_re_10() {
        let air = Air::default();
        let cd = air.drag_coefficient(10.0);
        assert!((cd - 2.4 * (1.0 + 0.15 * 10f64.powf(0.687))).abs() < 1e-12);
        // A 150 um sphere of 1500 kg/m^3: between 0.5 and 0.7 m/s (Re ~ 6).
        let d: f64 = 150e-6;
        let m = 1500.0 * std::f64::consts::PI / 6.0 * d.powi(3);
        let vt = air.terminal_velocity(m, d);
        assert!(vt > 0.5 && vt < 0.7, "{vt}");
        let w = air.drag_force(d, &Vector3::new(0.0, -vt, 0.0)).y;
        assert!((w - m * GRAVITY).abs() / (m * GRAVITY) < 1e-9);
    }

    #[test]
    fn drag_off_and_flow() {
        let air = Air {
            drag: DragLaw::None,
            ..Air::default()
        };
        assert_eq!(air.drag_force(1e-4, &Vector3::x()), Vector3::zeros());
        let moving = Air {
            flow: [0.5, 0.0, 0.0],
            ..Air::default()
        };
        assert_eq!(
            moving.drag_force(1e-4, &Vector3::new(0.5, 0.0, 0.0)),
            Vector3::zeros()
        );
    }
}
