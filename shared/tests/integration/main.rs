//! One integration-test binary per crate: each module was its own binary, and linking a dozen
//! copies of the host library cost minutes and gigabytes on CI.

mod bad_pixels;
mod features;
mod labelling;
mod reference;
mod threshold;
