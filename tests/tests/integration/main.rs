//! One integration-test binary per crate: each module was its own binary, and linking a dozen
//! copies of the host library cost minutes and gigabytes on CI.

mod camera_frames;
mod firmware_frames;
