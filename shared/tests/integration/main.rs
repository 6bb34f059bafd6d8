//! One integration-test binary per crate: each module was its own binary, and linking a dozen
//! copies of the host library cost minutes and gigabytes on CI.

mod bad_pixels;
mod features;
mod labelling;
mod reference;
mod threshold;

use proptest::test_runner::{Config as ProptestConfig, FileFailurePersistence};

/// `cases` cases per property. Failing cases are kept with the unit tests' in
/// `shared/proptest-regressions/`, here under `integration/<file>.txt` (proptest's default for an
/// integration-test binary would be `shared/tests/proptest-regressions/<file>.txt`).
fn proptest_config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: Some(Box::new(FileFailurePersistence::SourceParallel(
            "../proptest-regressions/integration",
        ))),
        ..ProptestConfig::default()
    }
}
