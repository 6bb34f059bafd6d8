//! Measured data through the shared analyser: recorded frames (`frames`), record streams from the
//! firmware (`record_stream`), decoded records as rows in SI and paper units (`rows`), the list of
//! every blob (`detections`), and the analysis folder both write (`output`).

pub mod detections;
pub mod frames;
pub mod output;
pub mod record_stream;
pub mod rows;
