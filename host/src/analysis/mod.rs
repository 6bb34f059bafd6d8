//! Measured data through the shared analyser: recorded frames (`frames`), record streams from the
//! firmware (`record_stream`), decoded records as rows in SI and paper units (`rows`), and the
//! analysis folder both write (`output`).

pub mod frames;
pub mod output;
pub mod record_stream;
pub mod rows;
