//! One integration-test binary per crate: each module was its own binary, and linking a dozen
//! copies of the host library cost minutes and gigabytes on CI.

mod bad_input;
mod camera_lens;
mod camera_optics;
mod cli;
mod cluster;
mod dem_batch;
mod dem_verification;
mod diagnose_selfcheck;
mod effect_signatures;
mod feeder;
mod frames_capacity;
mod frames_cli;
mod fuzz;
mod layers;
mod provenance;
mod records_cli;
mod records_pipeline;
mod report_html;
mod shape;
mod shape_cli;
mod support;
mod vocabulary;
