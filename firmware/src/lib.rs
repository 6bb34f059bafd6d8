//! # rebound-firmware
//!
//! The deployment of the `rebound-shared` analyser beside the camera, written against
//! `embedded-hal` 1.x traits and a small line-stream trait of its own.
//!
//! - [`line`]: the camera's line stream ([`line::LineSource`]) and the checks for dropped and
//!   repeated lines; [`runs`]: the run stream of an FPGA front end ([`runs::RunSource`]) and its
//!   software model;
//! - [`link`]: the bounded, prioritised queue of encoded records drained into a non-blocking serial
//!   writer;
//! - [`feeder`]: the vibratory feeder's drive frequency;
//! - [`panel`]: trigger input and status LED;
//! - [`pattern`]: a synthetic camera for bring-up, tests and the budget; [`placeholder`]:
//!   stand-ins for the board-specific drivers;
//! - [`deploy`]: the deployment the board image runs (types, configuration, static RAM);
//! - [`producer`]: the seam to the analyser, [`records`]: the shared record format on it,
//!   [`analyser_producer`]: the shared analyser behind the seam; [`station`]: the main-loop step tying it together.
#![no_std]
#![forbid(unsafe_code)]

pub mod analyser_producer;
pub mod deploy;
pub mod feeder;
pub mod line;
pub mod link;
mod log;
pub mod panel;
pub mod pattern;
pub mod placeholder;
pub mod producer;
pub mod records;
pub mod runs;
pub mod station;

#[cfg(test)]
mod tests {
    use core::fmt::Write;

    use rebound_shared::ConfigError;
    use rebound_shared::analyser::AnalyserError;
    use rebound_shared::impact::ImpactConfigError;

    use crate::deploy::{DeployError, board_station};
    use crate::feeder::{FixedSetpoint, OutOfRange};
    use crate::station::TooWide;

    type Text = heapless::String<256>;

    fn texts(e: &dyn core::error::Error) -> (Text, Text) {
        let (mut text, mut debug) = (Text::new(), Text::new());
        write!(text, "{e}").unwrap();
        write!(debug, "{e:?}").unwrap();
        (text, debug)
    }

    /// Every variant of every public error type: a sentence, not its `Debug` form.
    #[test]
    fn every_error_displays_a_sentence() {
        let too_wide = TooWide {
            width: 385,
            capacity: 384,
        };
        let errors: [&dyn core::error::Error; 5] = [
            &too_wide,
            &OutOfRange(81_000),
            &DeployError::Station(too_wide),
            &DeployError::Analyser(AnalyserError::FrontEnd(ConfigError::Width)),
            &DeployError::Analyser(AnalyserError::Impact(ImpactConfigError::GuardZero)),
        ];
        for e in errors {
            let (text, debug) = texts(e);
            assert!(!text.trim().is_empty(), "{debug} displays nothing");
            assert_ne!(text, debug, "{debug} displays its Debug form");
        }
        let (text, _) = texts(&too_wide);
        assert!(text.contains("385") && text.contains("384"));
        let (text, _) = texts(&OutOfRange(81_000));
        assert!(text.contains("81000"));
        // The errors the constructors return are these.
        assert_eq!(FixedSetpoint::new(81_000), Err(OutOfRange(81_000)));
        assert_eq!(
            board_station(385, 384).err(),
            Some(DeployError::Analyser(AnalyserError::FrontEnd(
                ConfigError::Width
            )))
        );
    }
}
