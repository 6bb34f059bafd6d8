//! The camera's optics from its inputs (Table 1: 60 mm lens at f/2.8, 28.4 px/mm), as a thin lens.
//!
//! - Magnification M = scale x pixel pitch (the calibrated px/mm times the sensor's mm/px). The
//!   paper does not state the pitch; 20 um is the pixel of the 1024 x 1024 high-speed CMOS
//!   sensors of its time (e.g. Photron SA1, sold by LaVision as HighSpeedStar), whose 384 x 384
//!   read-out at 5000 fps is a crop of the same pixels. Override with `camera.pixel_pitch_um`.
//! - Defocus blur: a point dz off the focal plane images to a circle of diameter
//!   c = M^2 dz / (N (1 + M)) on the sensor (entrance pupil f/N, image distance f (1 + M),
//!   longitudinal magnification M^2), i.e. `blur_px_per_mm` = M^2 / (N (1 + M) pitch) pixels per mm
//!   of defocus: 3.7 px/mm at Table 1's values (0.18 px at 0.05 mm, 1.65 px at 0.45 mm).
//! - Diffraction: the Airy disc's diameter 2.44 lambda N (1 + M) at 550 nm (halogen light's mean)
//!   is 5.9 um, 0.29 px. Added in quadrature to the one pixel of the edge ramp it widens an edge
//!   by 4 %, below the sensor noise's effect on a segmented outline, so it is reported, not
//!   rendered.
//! - Depth of field: where the blur circle stays within one pixel, 2 / blur_px_per_mm = 0.54 mm.
//!   The paper states "approximately 0.1 mm" beside the same optics, which would need a cone
//!   five times faster (1 px of blur at +-0.05 mm). `camera.depth_of_field_mm` overrides the
//!   derived figure (the blur is then 1 px at +-dof/2).
//!
//! Which one is the default is a decision by evidence (docs/validation/camera.md, "Optics"): with the stated
//! 0.1 mm almost no rebound keeps cv(area) < 10 % over its 25-frame window, while the seed
//! qualified 808 impacts on the tablet; the thin-lens figure qualifies a sizeable share and its
//! cv(area) filter still removes the impacts that drift out of plane.

use super::scenario::Camera;

/// Wavelength (m) for the diffraction figure: the middle of a halogen lamp's visible output.
pub const WAVELENGTH_M: f64 = 550e-9;

/// Optics that cannot form the image, naming the field.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum OpticsError {
    #[error("camera: {field} must be a finite number > 0, got {value}")]
    NotPositive { field: &'static str, value: f64 },
    #[error(
        "camera: magnification {magnification} (scale_px_per_mm x pixel_pitch_um) puts the focal \
         plane behind the lens: it must be finite and > 0"
    )]
    Magnification { magnification: f64 },
}

/// The thin-lens figures of a camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Optics {
    pub focal_length_mm: f64,
    pub f_number: f64,
    pub pixel_pitch_um: f64,
    /// Image over object size.
    pub magnification: f64,
    /// Lens to focal plane (mm): f (1 + 1/M).
    pub object_distance_mm: f64,
    /// Entrance pupil diameter (mm): f / N.
    pub aperture_mm: f64,
    /// Thin-lens blur circle diameter per mm of defocus (px/mm).
    pub thin_lens_blur_px_per_mm: f64,
    /// Airy disc diameter (px).
    pub airy_px: f64,
    /// Depth of field of the thin lens (mm): blur within one pixel.
    pub thin_lens_dof_mm: f64,
    /// The blur per mm of defocus the renderer uses: the thin lens's, or that of the
    /// `depth_of_field_mm` override.
    pub blur_px_per_mm: f64,
    /// The depth of field that goes with `blur_px_per_mm`.
    pub depth_of_field_mm: f64,
    /// Whether `depth_of_field_mm` overrides the thin lens.
    pub overridden: bool,
}

impl Optics {
    pub fn of(c: &Camera) -> Result<Self, OpticsError> {
        let positive = |field: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(value)
            } else {
                Err(OpticsError::NotPositive { field, value })
            }
        };
        let f = positive("focal_length_mm", c.focal_length_mm)?;
        let n = positive("f_number", c.f_number)?;
        let pitch = positive("pixel_pitch_um", c.pixel_pitch_um)?;
        let scale = positive("scale_px_per_mm", c.scale_px_per_mm)?;
        let m = scale * pitch * 1e-3;
        if !(m.is_finite() && m > 0.0) {
            return Err(OpticsError::Magnification { magnification: m });
        }
        let pitch_mm = pitch * 1e-3;
        let thin = m * m / (n * (1.0 + m) * pitch_mm);
        let airy_px = 2.44 * WAVELENGTH_M * 1e3 * n * (1.0 + m) / pitch_mm;
        let (blur, dof, overridden) = match c.depth_of_field_mm {
            Some(d) => {
                let d = positive("depth_of_field_mm", d)?;
                (2.0 / d, d, true)
            }
            None => (thin, 2.0 / thin, false),
        };
        Ok(Self {
            focal_length_mm: f,
            f_number: n,
            pixel_pitch_um: pitch,
            magnification: m,
            object_distance_mm: f * (1.0 + 1.0 / m),
            aperture_mm: f / n,
            thin_lens_blur_px_per_mm: thin,
            airy_px,
            thin_lens_dof_mm: 2.0 / thin,
            blur_px_per_mm: blur,
            depth_of_field_mm: dof,
            overridden,
        })
    }

    /// The figures as comment lines (`render --print-default`).
    pub fn describe(&self) -> String {
        format!(
            "# optics (thin lens): M = {:.3} (scale x pixel pitch {} um), focal plane {:.1} mm from \
             the lens, pupil {:.1} mm\n\
             # defocus blur {:.2} px per mm (0.05 mm: {:.2} px, 0.45 mm: {:.2} px); diffraction \
             (Airy, 550 nm) {:.2} px: below a pixel, not rendered\n\
             # depth of field (blur <= 1 px): {:.2} mm derived{}\n",
            self.magnification,
            self.pixel_pitch_um,
            self.object_distance_mm,
            self.aperture_mm,
            self.thin_lens_blur_px_per_mm,
            0.05 * self.thin_lens_blur_px_per_mm,
            0.45 * self.thin_lens_blur_px_per_mm,
            self.airy_px,
            self.thin_lens_dof_mm,
            if self.overridden {
                format!(
                    "; depth_of_field_mm = {} overrides it ({:.1} px per mm)",
                    self.depth_of_field_mm, self.blur_px_per_mm
                )
            } else {
                " (set camera.depth_of_field_mm to override, e.g. the paper's stated 0.1)".into()
            }
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table1_optics() {
        let o = Optics::of(&Camera::default()).unwrap();
        assert!((o.magnification - 0.568).abs() < 1e-9);
        assert!(!o.overridden);
        // The figures of the thin-lens formula, by hand: 0.568^2 / (2.8 * 1.568 * 0.02 mm).
        assert!(
            (o.blur_px_per_mm - 3.674).abs() < 0.01,
            "{}",
            o.blur_px_per_mm
        );
        assert!((0.45 * o.blur_px_per_mm - 1.65).abs() < 0.01);
        assert!((o.depth_of_field_mm - 0.544).abs() < 0.005);
        assert!((o.airy_px - 0.294).abs() < 0.005, "{}", o.airy_px);
        assert!((o.object_distance_mm - 165.6).abs() < 0.1);
        let text = o.describe();
        assert!(text.contains("0.54 mm derived") && text.lines().all(|l| l.starts_with('#')));
    }

    #[test]
    fn override_and_bad_optics() {
        let c = Camera {
            depth_of_field_mm: Some(0.1),
            ..Camera::default()
        };
        let o = Optics::of(&c).unwrap();
        assert!(o.overridden && (o.blur_px_per_mm - 20.0).abs() < 1e-9);
        for (field, cam) in [
            (
                "f_number",
                Camera {
                    f_number: 0.0,
                    ..Camera::default()
                },
            ),
            (
                "pixel_pitch_um",
                Camera {
                    pixel_pitch_um: -20.0,
                    ..Camera::default()
                },
            ),
            (
                "focal_length_mm",
                Camera {
                    focal_length_mm: f64::NAN,
                    ..Camera::default()
                },
            ),
            (
                "depth_of_field_mm",
                Camera {
                    depth_of_field_mm: Some(0.0),
                    ..Camera::default()
                },
            ),
        ] {
            let e = Optics::of(&cam).unwrap_err().to_string();
            assert!(e.contains(field), "{e}");
        }
        let tiny = Camera {
            scale_px_per_mm: 1e-300,
            pixel_pitch_um: 1e-300,
            ..Camera::default()
        };
        assert!(matches!(
            Optics::of(&tiny),
            Err(OpticsError::Magnification { .. })
        ));
    }
}
