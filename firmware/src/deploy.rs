//! The deployment the board image runs and `analyse bench firmware` measures: one type, one
//! configuration, so the budget is the budget of what ships.

use rebound_shared::analyser::{Analyser, AnalyserConfig, AnalyserError};

use crate::analyser_producer::AnalyserProducer;
use crate::records::SLOT_LEN;
use crate::station::{FaultPolicy, Station, TooWide};

/// Row capacity: the paper's 384-pixel-wide sensor.
pub const WIDTH: usize = 384;
/// Open blobs in the front end and tracks in the tracker.
pub const BLOBS: usize = 64;
pub const TRACKS: usize = 64;
/// Records the link can hold while the serial line catches up (about one frame's worth at 50
/// particles in view: 50 track points, a frame record, the odd impact).
pub const LINK_SLOTS: usize = 64;

pub type BoardAnalyser = Analyser<WIDTH, BLOBS, TRACKS>;
pub type BoardProducer = AnalyserProducer<WIDTH, BLOBS, TRACKS>;
/// The whole firmware state (everything but the drivers).
pub type BoardStation = Station<BoardProducer, WIDTH, LINK_SLOTS, SLOT_LEN>;

/// Static RAM of the analyser alone and of the whole firmware state, on the target being built.
pub const ANALYSER_BYTES: usize = core::mem::size_of::<BoardAnalyser>();
pub const STATION_BYTES: usize = core::mem::size_of::<BoardStation>();

// The budget: the analyser for 384 px, 64 blobs and 64 tracks in at most 64 KiB.
const _: () = assert!(ANALYSER_BYTES <= 64 * 1024, "analyser state above 64 KiB");
// And the whole state in a quarter of the 512 KiB part, leaving the rest to stack and drivers.
const _: () = assert!(STATION_BYTES <= 128 * 1024, "firmware state above 128 KiB");

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DeployError {
    Analyser(AnalyserError),
    Station(TooWide),
}

/// The text names the part that refused and gives the inner error's text (so
/// [`core::error::Error::source`] is `None`: printing the chain would repeat it).
impl core::fmt::Display for DeployError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Analyser(e) => write!(f, "the analyser cannot be built: {e}"),
            Self::Station(e) => write!(f, "the station cannot be built: {e}"),
        }
    }
}

impl core::error::Error for DeployError {}

/// The paper's camera and analysis (`AnalyserConfig::jiang2019`) for frames of `width` x `height`.
pub fn board_config(width: u16, height: u16) -> AnalyserConfig {
    let mut cfg = AnalyserConfig::jiang2019();
    cfg.frontend.width = width;
    cfg.frontend.height = height;
    cfg
}

/// The station of the board deployment, truncating faulty frames.
pub fn board_station(width: u16, height: u16) -> Result<BoardStation, DeployError> {
    station_with(board_config(width, height), FaultPolicy::Truncate)
}

/// The station of the board deployment with another configuration.
pub fn station_with(cfg: AnalyserConfig, policy: FaultPolicy) -> Result<BoardStation, DeployError> {
    let producer = BoardProducer::new(cfg).map_err(DeployError::Analyser)?;
    Station::new(producer, cfg.frontend.width, cfg.frontend.height, policy)
        .map_err(DeployError::Station)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn board_station_builds_and_its_state_is_bounded() {
        let st = board_station(384, 384).unwrap();
        assert_eq!(st.link().queued(), 0);
        assert!(board_station(385, 384).is_err());
    }
}
