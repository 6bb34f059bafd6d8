//! # rebound-shared
//!
//! The exact integer reference model of the rebound on-line analyser: the same code runs beside the
//! camera (the `firmware` crate) and inside the host tool (`analyse frames`), so a number measured on
//! the bench and a number measured in CI come from the same lines.
//!
//! Rules this crate keeps: `no_std`, no `alloc`, capacities in the types (const generics), full
//! tables return errors or are counted, time is passed in, no floats per pixel.
//!
//! Tests. Unit tests sit at the bottom of the module they test, as an inline
//! `#[cfg(test)] mod tests { .. }`. Only the test build links `std`
//! (`#![cfg_attr(not(test), no_std)]`), so the tests may use `Vec`, `format!` and printing while
//! the library itself stays `no_std`; `cargo build --target thumbv7em-none-eabihf` is what checks
//! that claim (a host build links `std` anyway). Tests of the public API only live in
//! `shared/tests/integration/`. Failing proptest cases are kept in one place,
//! `shared/proptest-regressions/`: `<module>.txt` for the unit tests (proptest's default) and
//! `integration/<file>.txt` for the integration tests (set in `tests/integration/main.rs`).
//!
//! Floats. The few float operations (the equivalent ellipse once per blob, the impact angle once
//! per impact) use `libm`, not an approximate maths crate. micromath 2.1.0 was a dependency and was
//! dropped unused after a measurement against libm 0.2.16 on what this crate computes (a scratch
//! program outside the repository, 2026-12-18, micromath's `F32Ext` trait methods called
//! explicitly): on 61,200 rasterised ellipses with semi-axes 3-7 px (minor 1.5 px up to the major,
//! 0-177 deg in 3 deg steps, 4 sub-pixel centres) its `sqrt` is off by up to 6.1 % relative (2.0 %
//! mean over all positive f32), its `hypot` by up to 6.1 %, its `atan2` by up to 0.16 deg. Put into
//! [`Blob::features`] they change the output of 99.6 % of those blobs, by up to 0.45 px in an
//! axis (115 steps of 1/256 px), 0.082 deg in the orientation (82 millidegrees) and 0.29 in the
//! aspect; in the impact angle (`|vt|`, `|vn|` up to 20 px/frame) 99.3 % of values change, by up
//! to 0.16 deg. Every float result here is a reported number, so no use of it keeps the outputs
//! bit-identical, and libm's cost at blob rate is small even on a Cortex-M4F.
#![cfg_attr(not(test), no_std)]
#![forbid(unsafe_code)]

pub mod blob;
pub mod features;
pub mod feeder;
pub mod frontend;
pub mod impact;
mod labeller;
pub mod record;
mod runs;
pub mod signals;
pub mod threshold;
pub mod track;

pub use blob::{BBox, Blob, BlobFeatures, BlobFlags, RawMoments};
pub use features::CentralMoments;
pub use frontend::{
    ConfigError, FrameSummary, FrontEnd, FrontEndConfig, PixelRun, RowError, RunError,
};
pub use threshold::{InitialThreshold, Polarity, PolarityMode, iterative_threshold};
pub mod analyser;

#[cfg(test)]
mod tests {
    use crate::analyser::AnalyserError;
    use crate::feeder::FeederConfigError;
    use crate::impact::ImpactConfigError;
    use crate::impact::window::VelError;
    use crate::record::EncodeError;
    use crate::threshold::InvalidPolarity;
    use crate::{ConfigError, RowError};

    /// Every variant of every public error type: a sentence, not its `Debug` form.
    #[test]
    fn every_error_displays_a_sentence() {
        let config = [
            ConfigError::Width,
            ConfigError::Height,
            ConfigError::BitDepth,
            ConfigError::FirstThreshold,
            ConfigError::Capacity,
        ];
        let impact = [
            ImpactConfigError::WindowTooShort,
            ImpactConfigError::GuardZero,
            ImpactConfigError::WindowTooLong,
        ];
        let mut errors: Vec<Box<dyn core::error::Error>> = Vec::new();
        errors.extend(config.map(|e| Box::new(e) as Box<dyn core::error::Error>));
        errors.extend(impact.map(|e| Box::new(e) as Box<dyn core::error::Error>));
        errors.extend(config.map(|e| Box::new(AnalyserError::FrontEnd(e)) as _));
        errors.extend(impact.map(|e| Box::new(AnalyserError::Impact(e)) as _));
        errors.extend(
            [
                RowError::NoFrame,
                RowError::WrongWidth {
                    expected: 384,
                    got: 383,
                },
                RowError::TooManyRows,
            ]
            .map(|e| Box::new(e) as _),
        );
        errors.extend([VelError::Gap, VelError::Singular].map(|e| Box::new(e) as _));
        errors.push(Box::new(EncodeError::BufferTooSmall));
        errors.extend(
            [
                FeederConfigError::Range,
                FeederConfigError::Park,
                FeederConfigError::Delay,
                FeederConfigError::Filter,
                FeederConfigError::Gain,
                FeederConfigError::Timing,
            ]
            .map(|e| Box::new(e) as _),
        );
        errors.push(Box::new(InvalidPolarity(7)));
        let mut texts = Vec::new();
        for e in &errors {
            let (text, debug) = (format!("{e}"), format!("{e:?}"));
            assert!(!text.trim().is_empty(), "{debug} displays nothing");
            assert_ne!(text, debug, "{debug} displays its Debug form");
            texts.push(text);
        }
        // Distinct variants say distinct things, and the fields are in the text.
        let n = texts.len();
        texts.sort();
        texts.dedup();
        assert_eq!(texts.len(), n);
        let wrong = RowError::WrongWidth {
            expected: 384,
            got: 383,
        };
        assert!(format!("{wrong}").contains("383") && format!("{wrong}").contains("384"));
        assert!(format!("{}", InvalidPolarity(7)).contains('7'));
        let wrapped = AnalyserError::FrontEnd(ConfigError::Height).to_string();
        assert!(wrapped.contains(&ConfigError::Height.to_string()));
    }
}
